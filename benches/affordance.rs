//! Per-area evaluation of each built-in affordance on a 1000 × 1000 grid (5 cm cells, 50 m ×
//! 50 m, scattered obstacles), and φ over four such maps.
//!
//! `full/*` scores every one of the 10⁶ cells (the per-area cost); `windowed/*` is what a tick
//! pays with the affordance's bounded support. Run: `cargo bench --bench affordance`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::affordance::{Affordance, Context, evaluate};
use stam::compose::Phi;
use stam::prelude::*;
use stam::space::Occupancy;
use std::hint::black_box;

fn scene() -> (GridSpace, WorldState, Task) {
    let n = 1000;
    let mut cells = vec![Occupancy::Free; n * n];
    // Deterministic pillars: a 4 × 4-cell obstacle every 50 cells.
    for j in 0..n {
        for i in 0..n {
            if (i % 50) < 4 && (j % 50) < 4 && i > 10 && j > 10 {
                cells[j * n + i] = Occupancy::Occupied;
            }
        }
    }
    let grid = GridSpace::new(n, n, 0.05, Point2::default(), cells, Default::default()).expect("grid");
    let task = Task::new(TaskKind::Follow, "alice");
    let people = vec![
        Entity::new("alice", EntityKind::Person, Pose2::new(25.3, 25.3, 0.4)).moving(Point2::new(0.8, 0.3)),
        Entity::new("bob", EntityKind::Person, Pose2::new(28.0, 22.0, 2.0)),
        Entity::new("carol", EntityKind::Person, Pose2::new(20.0, 27.5, -1.0)).moving(Point2::new(-0.5, 0.0)),
    ];
    let state = WorldState::new(0.0, people, vec![task.clone()]).expect("state");
    (grid, state, task)
}

fn affordances() -> Vec<(&'static str, Box<dyn Affordance>)> {
    let mut grid_labels = SemanticLabels::default();
    grid_labels.likelihood.insert("kitchen".into(), 0.9);
    vec![
        ("distance_band", Box::new(DistanceBand { min: 1.2, max: 2.0, soft: 0.6 })),
        (
            "bearing_sector",
            Box::new(BearingSector {
                centre: std::f64::consts::PI,
                half_width: 0.6,
                soft: 1.2,
                use_motion: true,
            }),
        ),
        ("personal_space", Box::new(PersonalSpace::default())),
        ("visibility_8m", Box::new(Visibility { max_range: 8.0, soft: 1.0 })),
        ("semantic", Box::new(grid_labels)),
    ]
}

fn bench(c: &mut Criterion) {
    let (grid, state, task) = scene();
    let ctx = Context { space: &grid, state: &state, task: &task };
    let mut full = c.benchmark_group("full-1000x1000");
    full.sample_size(10);
    for (name, aff) in affordances() {
        full.bench_function(name, |b| {
            b.iter(|| {
                let ev = aff.prepare(&ctx).expect("prepare");
                let mut out = vec![0.0f32; grid.len()];
                for (a, o) in out.iter_mut().enumerate() {
                    *o = ev.value(a, grid.centre(a));
                }
                black_box(out)
            })
        });
    }
    full.finish();
    let mut win = c.benchmark_group("windowed-1000x1000");
    win.sample_size(10);
    for (name, aff) in affordances() {
        win.bench_function(name, |b| b.iter(|| black_box(evaluate(&*aff, &ctx).expect("evaluate"))));
    }
    win.finish();

    let maps: Vec<Vec<f32>> = affordances()
        .iter()
        .take(4)
        .map(|(_, a)| evaluate(&**a, &ctx).expect("evaluate").into_vec())
        .collect();
    let refs: Vec<&[f32]> = maps.iter().map(|m| m.as_slice()).collect();
    let mut phi = c.benchmark_group("phi-4-maps-1000x1000");
    phi.sample_size(20);
    for (name, f) in [
        ("product", Phi::Product),
        ("min", Phi::Min),
        ("max", Phi::Max),
        ("weighted_sum", Phi::WeightedSum(vec![1.0, 0.5, 1.0, 1.0])),
        ("weighted_geometric_mean", Phi::WeightedGeometricMean(vec![1.0, 0.5, 1.0, 1.0])),
    ] {
        phi.bench_function(name, |b| b.iter(|| black_box(f.compose(&refs, 0.0).expect("compose"))));
    }
    phi.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
