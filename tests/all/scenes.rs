//! The same STA functions, φ, gain and selection over the three representations of one scene.

use stam::prelude::*;
use stam::space::{is_lethal, rooms_from_grid, topo_from_grid};
use std::sync::Arc;

fn following_on(space: &dyn Space, cost: &[f32], scene: &stam::scenes::Scene) -> stam::pipeline::Outcome {
    let mut stam = Stam::new(stam::tasks::following_config()).expect("config");
    stam.tick(space, cost, &scene.state, &scene.task, scene.robot).expect("tick")
}

#[test]
fn following_on_the_grid_goes_behind_alice_without_crossing_walls() {
    let scene = stam::scenes::apartment(0.05).expect("scene");
    let cost = costmap(&scene.grid, &Inflation::new(0.15, 0.6, 8.0).expect("inflation"));
    let out = following_on(&scene.grid, &cost, &scene);
    let goal = out.goal.as_ref().expect("a goal");
    let alice = scene.state.entity("alice").expect("alice").pose.position();
    let d = goal.pose.position().dist(alice);
    assert!((1.0..=2.4).contains(&d), "distance {d}");
    assert!(goal.pose.x < alice.x, "behind alice, who walks towards +x: {goal:?}");
    assert_eq!(scene.grid.label(goal.area), Some("living"));
    let path = out.path.as_ref().expect("a path from the hall");
    for &a in &path.areas[1..] {
        assert!(!is_lethal(cost[a]) && !out.blocked[a], "path enters a blocked cell");
    }
    // Every map is a likelihood.
    for (_, m) in &out.layers {
        assert!(m.iter().all(|v| (0.0..=1.0).contains(v)));
    }
    assert!(out.gain.iter().all(|v| (0.0..=1.0).contains(v)));
}

#[test]
fn derived_graph_and_rooms_run_the_same_code() {
    let scene = stam::scenes::apartment(0.05).expect("scene");
    let inflation = Inflation::new(0.15, 0.6, 8.0).expect("inflation");
    let grid = Arc::new(scene.grid.clone());
    let gcost = costmap(&*grid, &inflation);
    let topo = topo_from_grid(grid, 0.4, Some(&gcost)).expect("graph");
    let tcost = costmap(&topo, &inflation);
    let out = following_on(&topo, &tcost, &scene);
    let goal = out.goal.expect("graph goal");
    assert_eq!(topo.label(goal.area), Some("living"));
    assert!(out.path.is_some());

    let rooms = rooms_from_grid(&scene.grid, &scene.rooms, 0.6).expect("rooms");
    let rcost = costmap(&rooms, &inflation);
    // Rooms are ~20 m² areas: a following band at room scale (the same room or the next).
    let band = DistanceBand { min: 0.0, max: 3.0, soft: 3.0 };
    let mut c = Config::new(vec![
        Layer::new("near", band),
        Layer::new("visible", Visibility { max_range: 10.0, soft: 0.0 }),
    ]);
    c.select.threshold = 0.1;
    let mut stam = Stam::new(c).expect("config");
    let out = stam.tick(&rooms, &rcost, &scene.state, &scene.task, scene.robot).expect("tick");
    let goal = out.goal.expect("room goal");
    assert_eq!(rooms.rooms()[goal.area].name, "living");
    let path = out.path.expect("room path");
    let names: Vec<&str> = path.areas.iter().map(|&a| rooms.rooms()[a].name.as_str()).collect();
    assert_eq!(names, vec!["hall", "kitchen", "living"]);
}

/// The planner closes each area once, so every backend's heuristic must be consistent:
/// h(a) ≤ step length + h(next) for every step, towards any goal.
#[test]
fn heuristics_are_consistent_on_every_backend() {
    let scene = stam::scenes::apartment(0.1).expect("scene");
    let grid = Arc::new(scene.grid.clone());
    let topo = topo_from_grid(grid.clone(), 0.5, None).expect("graph");
    let rooms = rooms_from_grid(&scene.grid, &scene.rooms, 0.6).expect("rooms");
    let spaces: [&dyn Space; 3] = [&*grid, &topo, &rooms];
    let mut steps = Vec::new();
    for space in spaces {
        let goals: Vec<usize> = (0..space.len()).step_by((space.len() / 7).max(1)).collect();
        for a in 0..space.len() {
            space.neighbours(a, &mut steps);
            for s in &steps {
                for &b in &goals {
                    let (ha, hc) = (space.heuristic(a, b), space.heuristic(s.to, b));
                    assert!(
                        ha <= s.length + hc + 1e-9,
                        "{}: h({a})={ha} > {} + h({})={hc}",
                        space.kind(),
                        s.length,
                        s.to
                    );
                }
            }
        }
    }
}

/// A learned signature runs through φ, the gain map and selection like a designed one, on the
/// grid and on the graph derived from it, and both put the follower behind alice.
#[test]
fn learned_following_on_grid_and_graph() {
    use stam::affordance::Learned;
    use stam::learn::{FitOptions, Frame, Gmm, PoseFeatures};
    // Demonstrations: 1.6 m behind the target (± a little), facing the same way.
    let mut rows = Vec::new();
    for i in 0..300 {
        let t = i as f64;
        let target = Pose2::new(2.0 + (t * 0.31).sin(), 2.0 + (t * 0.17).cos(), (t * 0.23).sin() * 3.0);
        let p = target.to_world(Point2::new(-1.6 + 0.15 * (t * 1.9).sin(), 0.2 * (t * 2.9).cos()));
        rows.extend(Frame::Target.features(target, Pose2::new(p.x, p.y, target.heading)));
    }
    let (model, _) = Gmm::fit(&rows, 4, &FitOptions::new(2)).expect("fit");
    let learned = Learned {
        frame: Some(Frame::Target),
        columns: vec!["x".into(), "y".into(), "c".into(), "s".into()],
        model,
        context: Vec::new(),
    };
    let scene = stam::scenes::apartment(0.05).expect("scene");
    let alice = scene.state.entity("alice").expect("alice").pose;
    let inflation = Inflation::new(0.15, 0.6, 8.0).expect("inflation");
    let grid = Arc::new(scene.grid.clone());
    let gcost = costmap(&*grid, &inflation);
    let topo = topo_from_grid(grid.clone(), 0.4, Some(&gcost)).expect("graph");
    let tcost = costmap(&topo, &inflation);
    let spaces: [(&dyn Space, &[f32]); 2] = [(&*grid, &gcost), (&topo, &tcost)];
    for (space, cost) in spaces {
        let mut c = Config::new(vec![Layer::new("learned", learned.clone())]);
        c.select.threshold = 0.3;
        let out = Stam::new(c)
            .expect("config")
            .tick(space, cost, &scene.state, &scene.task, scene.robot)
            .expect("tick");
        let goal = out.goal.expect("goal");
        let local = alice.to_local(goal.pose.position());
        assert!(
            (local.x + 1.6).abs() < 0.45 && local.y.abs() < 0.45,
            "{}: goal at {local:?} in alice's frame",
            space.kind()
        );
        assert!(out.path.is_some());
    }
}
