//! One scene, three representations of E: the apartment as an occupancy grid, as the
//! topological graph derived from that grid, and as semantic rooms laid over it. The same
//! following task runs through the same STA functions, φ, gain map, selection and planner on
//! each; the table shows what each representation makes of it.
//!
//! Run: `cargo run --release --example compare_representations`

use stam::pipeline::Outcome;
use stam::prelude::*;
use stam::space::{rooms_from_grid, topo_from_grid};
use std::sync::Arc;
use std::time::Instant;

fn main() -> Result<(), stam::Error> {
    let scene = stam::scenes::apartment(0.05)?;
    let alice = scene.state.entity("alice").map(|e| e.pose.position()).unwrap_or_default();
    let inflation = Inflation::new(0.15, 0.6, 8.0)?;

    let grid = Arc::new(scene.grid.clone());
    let grid_cost = costmap(&*grid, &inflation);
    let topo = topo_from_grid(grid.clone(), 0.4, Some(&grid_cost))?;
    let topo_cost = costmap(&topo, &inflation);
    let rooms = rooms_from_grid(&scene.grid, &scene.rooms, 0.6)?;
    let rooms_cost = costmap(&rooms, &inflation);

    // Rooms are ~20 m² areas: a 1.2–2.0 m band can't tell them apart, so the rooms run uses the
    // same kinds of affordance at room scale (near the person: the same room or the next).
    let mut room_config = Config::new(vec![
        Layer::new("near", DistanceBand { min: 0.0, max: 3.0, soft: 3.0 }),
        Layer::new("visible", Visibility { max_range: 10.0, soft: 0.0 }),
    ]);
    room_config.select.threshold = 0.1;

    let runs: Vec<(&str, &dyn Space, &[f32], Config)> = vec![
        ("grid 5 cm", &*grid, &grid_cost, stam::tasks::following_config()),
        ("graph 0.4 m", &topo, &topo_cost, stam::tasks::following_config()),
        ("rooms", &rooms, &rooms_cost, room_config),
    ];

    println!(
        "Following alice at ({:.2}, {:.2}) from the robot at ({:.2}, {:.2})\n",
        alice.x, alice.y, scene.robot.x, scene.robot.y
    );
    println!(
        "{:<12} {:>7} {:>16} {:>9} {:>8} {:>10} {:>9} {:>10}",
        "space", "areas", "goal (x, y) m", "to alice", "room", "path (m)", "mean gain", "time (ms)"
    );
    for (name, space, cost, config) in runs {
        let mut stam = Stam::new(config)?;
        let t0 = Instant::now();
        let out: Outcome = stam.tick(space, cost, &scene.state, &scene.task, scene.robot)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        match (&out.goal, &out.path) {
            (Ok(goal), Some(path)) => {
                let room =
                    scene.grid.locate(goal.pose.position()).and_then(|c| scene.grid.label(c)).unwrap_or("-");
                println!(
                    "{:<12} {:>7} {:>16} {:>9.2} {:>8} {:>10.2} {:>9.3} {:>10.2}",
                    name,
                    space.len(),
                    format!("({:.2}, {:.2})", goal.pose.x, goal.pose.y),
                    goal.pose.position().dist(alice),
                    room,
                    path.length,
                    path.mean_gain(&out.gain),
                    ms
                );
            }
            (Err(why), _) => println!("{name:<12} {:>7}  no goal: {why}", space.len()),
            (Ok(_), None) => println!("{name:<12} {:>7}  a goal but no path", space.len()),
        }
    }
    println!(
        "\ngoal: the chosen pose β (top gain among areas with A_E ≥ 0.5, reachable, outside anyone's personal space);"
    );
    println!(
        "path: gain-maximising A* from the robot; time: one tick (all affordances, φ, gain, selection, path)."
    );
    Ok(())
}
