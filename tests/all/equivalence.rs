//! One scene as a grid and as the graph derived from it chooses goals close to each other.
//!
//! The affordance is peaked (a distance band of zero width, a bearing sector of zero width, both
//! with soft edges), so the best pose is one point: 1.5 m straight behind the person. The grid
//! (5 cm cells) and the lattice graph (0.5 m spacing) must both put the goal within one lattice
//! spacing (0.5 m) of it, and within 0.5 m of each other.

use stam::prelude::*;
use stam::space::topo_from_grid;
use std::sync::Arc;

fn peaked() -> Config {
    let band = DistanceBand { min: 1.5, max: 1.5, soft: 1.5 };
    let behind =
        BearingSector { centre: std::f64::consts::PI, half_width: 0.0, soft: 1.5, use_motion: false };
    let mut c = Config::new(vec![Layer::new("distance", band), Layer::new("behind", behind)]);
    c.select = SelectParams { threshold: 0.2, criterion: Criterion::TopScore };
    c.lambda = 0.0;
    c
}

#[test]
fn grid_and_derived_graph_choose_nearby_goals() {
    let scene = stam::scenes::apartment(0.05).expect("scene");
    let alice = scene.state.entity("alice").expect("alice").pose;
    let ideal = alice.to_world(Point2::new(-1.5, 0.0));
    let inflation = Inflation::new(0.15, 0.5, 10.0).expect("inflation");
    let grid = Arc::new(scene.grid.clone());
    let gcost = costmap(&*grid, &inflation);
    let topo = topo_from_grid(grid.clone(), 0.5, Some(&gcost)).expect("graph");
    let tcost = costmap(&topo, &inflation);

    let mut on_grid = Stam::new(peaked()).expect("config");
    let g = on_grid.tick(&*grid, &gcost, &scene.state, &scene.task, scene.robot).expect("tick");
    let mut on_topo = Stam::new(peaked()).expect("config");
    let t = on_topo.tick(&topo, &tcost, &scene.state, &scene.task, scene.robot).expect("tick");
    let (g, t) = (g.goal.expect("grid goal"), t.goal.expect("graph goal"));
    let (gp, tp) = (g.pose.position(), t.pose.position());
    assert!(gp.dist(ideal) <= 0.5, "grid goal {gp:?} vs ideal {ideal:?}");
    assert!(tp.dist(ideal) <= 0.5, "graph goal {tp:?} vs ideal {ideal:?}");
    assert!(gp.dist(tp) <= 0.5, "grid {gp:?} vs graph {tp:?}");
    assert!(topo.len() * 50 < grid.len(), "the graph is much coarser");
}
