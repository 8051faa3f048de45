//! The warehouse tick of the live loop: nav2's warehouse map (1006 × 1674 cells at 3 cm, from
//! `../shared/data`, or `STAM_SHARED_DATA`), a TurtleBot3, two people, four layers, φ = product,
//! `Nearest` (`benches/worlds/warehouse.ron`).
//!
//! - `full`: every map recomputed over every area (a first tick);
//! - `moved-0.1m`: the incremental tick after the people moved 0.1 m;
//! - `first-tick` and `first-tick-horizon-2.5s`: a fresh `Live` and its first tick (β without
//!   and with the horizon of `stam play`); the median of each stage over 15 such ticks is
//!   printed first;
//! - `costmap`: the inflated cost map of the whole map (exact distance transform and
//!   costmap_2d's curve), against scipy in `benches/scripts/warehouse_peers.py`;
//! - `fov` and `rays`: visibility from the target over the map within 10 m, by the field of
//!   view and by a line of sight per cell (the baseline it replaces).
//!
//! Run: `cargo bench --bench live`.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::geom::Pose2;
use stam::live::{Horizon, Live, LiveParams};
use stam::space::{FieldOfView, Space};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/worlds/warehouse.ron");
    let world = match stam::world::load(&path) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("skipping the live benchmarks: {e}");
            return;
        }
    };
    let (_, built, cost) = &world.spaces[0];
    let space = built.space();
    let mut g = c.benchmark_group("warehouse-tick");
    g.sample_size(20);
    let state = world.state.clone();
    let moved = |k: usize| {
        let mut s = state.clone();
        let d = if k.is_multiple_of(2) { 0.1 } else { 0.0 };
        for id in ["alice", "bob"] {
            if let Some(e) = state.entity(id) {
                let p = Pose2::new(e.pose.x, e.pose.y + d, e.pose.heading);
                s.update(state.time(), id, p, e.velocity).expect("update");
            }
        }
        s
    };
    let full = LiveParams { full: true, ..LiveParams::default() };
    let mut live = Live::new(space, cost, world.config.clone(), full).expect("live");
    g.bench_function("full", |b| b.iter(|| black_box(live.tick(&state, world.robot).expect("tick"))));
    let mut live = Live::new(space, cost, world.config.clone(), LiveParams::default()).expect("live");
    live.tick(&state, world.robot).expect("tick");
    let mut k = 0;
    g.bench_function("moved-0.1m", |b| {
        b.iter(|| {
            k += 1;
            black_box(live.tick(&moved(k), world.robot).expect("tick"))
        })
    });
    g.finish();
    let mut cold = c.benchmark_group("warehouse-first-tick");
    cold.sample_size(20);
    for (name, horizon) in [("first-tick", 0.0), ("first-tick-horizon-2.5s", 2.5)] {
        let params = LiveParams { horizon: Horizon::ahead(horizon), ..LiveParams::default() };
        let first = || {
            let mut live = Live::new(space, cost, world.config.clone(), params).expect("live");
            live.tick(&state, world.robot).expect("tick")
        };
        let mut stages: Vec<[f64; 4]> = (0..15)
            .map(|_| {
                let t = first();
                [t.times.maps, t.times.select, t.times.plan, t.times.total]
            })
            .collect();
        let median = |k: usize, stages: &mut Vec<[f64; 4]>| {
            stages.sort_by(|a, b| a[k].total_cmp(&b[k]));
            stages[stages.len() / 2][k]
        };
        let [maps, select, plan, total] = [0, 1, 2, 3].map(|k| median(k, &mut stages));
        let t = first();
        eprintln!(
            "{name}: median of 15 ticks: maps {maps:.1} ms, select {select:.1} ms, plan {plan:.1} ms, total {total:.1} ms; β area {:?}, path of {} areas",
            t.goal.as_ref().map(|g| g.area).ok(),
            t.path.as_ref().map_or(0, |p| p.areas.len())
        );
        cold.bench_function(name, |b| b.iter(|| black_box(first())));
    }
    cold.finish();
    let Some(grid) = space.as_grid() else { return };
    let mut inf = c.benchmark_group("warehouse-inflation");
    inf.sample_size(20);
    inf.bench_function("costmap", |b| b.iter(|| black_box(stam::costmap::costmap(grid, &world.inflation))));
    inf.bench_function("distance-transform", |b| b.iter(|| black_box(grid.squared_distance_transform())));
    inf.finish();
    let target = state.entity("alice").map(|e| e.pose.position()).unwrap_or_default();
    let mut v = c.benchmark_group("warehouse-visibility-10m");
    v.sample_size(20);
    let mut fov = FieldOfView::new();
    v.bench_function("fov", |b| b.iter(|| grid.field_of_view(black_box(target), 10.0, &mut fov)));
    let mut cells = Vec::new();
    grid.areas_within(target, 10.0, &mut cells);
    v.bench_function("rays", |b| {
        b.iter(|| cells.iter().filter(|&&a| grid.line_of_sight(grid.centre(a), target)).count())
    });
    v.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
