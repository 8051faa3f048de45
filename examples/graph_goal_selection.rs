//! Goal selection and routing on a topological graph: a hospital corridor of places with
//! labelled wards, a nurse to approach, and the four selection criteria side by side.
//!
//! Run: `cargo run --release --example graph_goal_selection`

use stam::prelude::*;
use stam::space::{Influence, Link, Place};

fn main() -> Result<(), stam::Error> {
    // A 30 m corridor of places every 2 m, with wards hanging off it.
    let mut g = TopoSpace::new();
    for i in 0..16 {
        let mut p = Place::new(format!("c{i}"), Pose2::new(2.0 * i as f64, 0.0, 0.0), 1.0);
        p.label = Some("corridor".into());
        g.add_place(p)?;
        if i > 0 {
            g.add_corridor(&format!("c{}", i - 1), &format!("c{i}"), Link::default())?;
        }
    }
    for (ward, at, label) in
        [("w1", 3, "ward"), ("w2", 7, "ward"), ("stairs", 11, "stairs"), ("w3", 14, "ward")]
    {
        let mut p = Place::new(ward, Pose2::new(2.0 * at as f64, 4.0, 0.0), 1.5);
        p.label = Some(label.into());
        p.influence = Influence::Radius(1.5);
        g.add_place(p)?;
        g.add_corridor(&format!("c{at}"), ward, Link { length: Some(4.0), ..Default::default() })?;
    }
    let nurse = Entity::new("nurse", EntityKind::Person, Pose2::new(18.0, 0.5, std::f64::consts::PI));
    let task = Task::new(TaskKind::Approach, "nurse");
    let state = WorldState::new(0.0, vec![nurse], vec![task.clone()])?;
    let robot = Pose2::new(0.0, 0.0, 0.0);
    let cost = costmap(&g, &Inflation::none());

    let semantic = SemanticLabels {
        likelihood: [("corridor".to_string(), 1.0), ("ward".to_string(), 0.6)].into(),
        keepout: vec!["stairs".into()],
        ..Default::default()
    };
    println!("{} places, {} directed edges; the nurse is at (18.0, 0.5)\n", g.len(), g.edge_count());
    println!(
        "{:<16} {:>6} {:>12} {:>6} {:>10} {:>8}  route",
        "criterion", "goal", "(x, y)", "gain", "path (m)", "to nurse"
    );
    for (name, criterion) in [
        ("top score", Criterion::TopScore),
        ("nearest", Criterion::Nearest),
        ("biggest region", Criterion::BiggestRegion),
        ("weighted mix", Criterion::Weighted { score: 1.0, nearness: 1.0, region: 0.5 }),
    ] {
        let mut c = Config::new(vec![
            Layer::new("near-nurse", DistanceBand { min: 0.0, max: 4.0, soft: 6.0 }),
            Layer::new("where", semantic.clone()).crop_below(0.1),
        ]);
        c.select = SelectParams { threshold: 0.3, criterion };
        let mut stam = Stam::new(c)?;
        let out = stam.tick(&g, &cost, &state, &task, robot)?;
        match (out.goal, out.path) {
            (Ok(goal), Some(path)) => {
                let route: Vec<&str> = path.areas.iter().map(|&a| g.place(a).name.as_str()).collect();
                println!(
                    "{:<16} {:>6} {:>12} {:>6.2} {:>10.1} {:>8.1}  {}",
                    name,
                    g.place(goal.area).name,
                    format!("({:.0}, {:.0})", goal.pose.x, goal.pose.y),
                    goal.gain,
                    path.length,
                    goal.pose.position().dist(Point2::new(18.0, 0.5)),
                    route.join(" → ")
                );
            }
            (Err(why), _) => println!("{name:<16} no goal: {why}"),
            (Ok(_), None) => println!("{name:<16} a goal but no path"),
        }
    }
    Ok(())
}
