//! The following experiment's parts, on the bundled apartment: one simulated demonstration,
//! one signature fit (k = 1..8 by BIC, 2 starts), one pose decision per test sample for each
//! signature (A_E over the 9 600-cell grid, gain map, top score), and one whole (n = 1, one run)
//! round of all three methods. The full 20-run experiment is 60 rounds of growing size; its
//! wall time is in docs/benchmarks.md.
//!
//! Run: `cargo bench --bench experiment`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::affordance::{BearingSector, DistanceBand, Learned};
use stam::experiment::{FollowingSetup, FollowingWorld, record_demonstrations, run_following};
use stam::learn::{FitOptions, Frame, PoseFeatures, feature_names, select_by_bic};
use stam::pipeline::{Config, Layer, Stam};
use stam::state::{Entity, EntityKind, Task, TaskKind, WorldState};
use std::hint::black_box;
use std::path::Path;

fn bench(c: &mut Criterion) {
    let world = stam::world::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/apartment.ron")))
        .expect("bundled world");
    let (fw, radius) = FollowingWorld::from_world(&world).expect("a grid");
    let mut setup = FollowingSetup::new(1, 1, 0);
    setup.sim.radius = radius;
    let demos = record_demonstrations(&fw, &setup).expect("demonstration");
    let rows = &demos[0];
    let mut g = c.benchmark_group("experiment");
    g.sample_size(10);
    g.bench_function("simulate-100s-10Hz", |b| {
        b.iter(|| black_box(record_demonstrations(&fw, &setup).expect("sim")))
    });

    let train = &rows[..665];
    let x: Vec<f64> = train.iter().flat_map(|r| Frame::Target.features(r.target, r.follower)).collect();
    let opts = FitOptions { n_init: 2, ..FitOptions::new(1) };
    g.bench_function("fit-target-frame-665x4-k1..8", |b| {
        b.iter(|| black_box(select_by_bic(&x, 4, 8, &opts).expect("fit").chosen_k))
    });

    let model = select_by_bic(&x, 4, 8, &opts).expect("fit").model;
    let learned = Learned {
        frame: Some(Frame::Target),
        columns: feature_names(Frame::Target),
        model,
        context: Vec::new(),
    };
    let band = DistanceBand::new(1.2, 2.0, 0.6).expect("band");
    let behind = BearingSector { use_motion: false, ..BearingSector::behind(0.6, 1.2).expect("sector") };
    let task = Task::new(TaskKind::Follow, "target");
    let tests = &rows[665..];
    for (name, layers) in [
        ("decide-designed", vec![Layer::new("distance", band), Layer::new("behind", behind)]),
        ("decide-learned-target-frame", vec![Layer::new("learned", learned)]),
    ] {
        let mut stam = Stam::new(Config::new(layers)).expect("config");
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = &tests[i % tests.len()];
                i += 1;
                let state = WorldState::new(
                    r.t,
                    vec![Entity::new("target", EntityKind::Robot, r.target)],
                    vec![task.clone()],
                )
                .expect("state");
                black_box(
                    stam.decide(&fw.grid, &fw.cost, &state, &task, r.target).expect("decide").goal.is_ok(),
                )
            })
        });
    }
    g.bench_function("round-n1-one-run-3-methods", |b| {
        b.iter(|| black_box(run_following(&fw, &setup, &demos, &|_, _| {}).expect("run").by_demos.len()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
