//! A* over the 512×512 MovingAI maps, beside the `pathfinding` crate's A* on the same octile
//! grid (same neighbours, no corner cutting; integer costs in µm because it needs `Ord`).
//!
//! Each benchmark solves the same 100 problems spread evenly over the map's scenario file
//! (short to long). Needs `../shared/data/movingai` (or `$STAM_SHARED_DATA`); skips without it.
//!
//! Run: `cargo bench --bench planner`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::movingai::{Problem, cell, read_map, read_scenarios};
use stam::plan::{AStar, PlanRequest};
use stam::space::{GridSpace, Space, Step};
use std::hint::black_box;
use std::path::PathBuf;

const MAPS: [&str; 4] = ["8room_000", "maze512-1-0", "random512-10-0", "Berlin_0_512"];
const SAMPLE: usize = 100;

fn data() -> PathBuf {
    std::env::var_os("STAM_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join("movingai")
}

fn load(name: &str) -> Option<(GridSpace, Vec<Problem>)> {
    let dir = data();
    let map = read_map(&dir.join(format!("{name}.map"))).ok()?;
    let all = read_scenarios(&dir.join(format!("{name}.map.scen")), &map).ok()?;
    let step = (all.len() / SAMPLE).max(1);
    let sample = all.into_iter().step_by(step).take(SAMPLE).collect();
    Some((map, sample))
}

const UNIT: f64 = 1e6;

/// The pathfinding crate's A* over the same grid and moves.
fn pathfinding_length(map: &GridSpace, s: usize, t: usize, steps: &mut Vec<Step>) -> Option<u64> {
    let h = |a: usize| (map.heuristic(a, t) * UNIT).floor() as u64;
    // At most 8 moves: an array, so the baseline pays no allocation per expansion.
    let succ = |&a: &usize| {
        map.neighbours(a, steps);
        let mut out = [(0usize, 0u64); 8];
        for (o, s) in out.iter_mut().zip(steps.iter()) {
            *o = (s.to, (s.length * UNIT).round() as u64);
        }
        out.into_iter().take(steps.len())
    };
    pathfinding::directed::astar::astar(&s, succ, |&a| h(a), |&a| a == t).map(|(_, c)| c)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("movingai-100-problems");
    group.sample_size(10);
    for name in MAPS {
        let Some((map, problems)) = load(name) else {
            eprintln!("skipping {name}: no MovingAI data at {}", data().display());
            continue;
        };
        let queries: Vec<(usize, usize)> =
            problems.iter().map(|p| (cell(&map, p.start), cell(&map, p.goal))).collect();
        // Same answers first: both are optimal.
        let mut astar = AStar::new();
        let mut steps = Vec::new();
        for &(s, t) in &queries {
            let ours = astar.plan(&map, &PlanRequest::shortest(s, t)).ok().flatten().map(|p| p.length);
            let theirs = pathfinding_length(&map, s, t, &mut steps).map(|c| c as f64 / UNIT);
            match (ours, theirs) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-2, "{name}: {a} vs {b}"),
                (a, b) => assert_eq!(a.is_some(), b.is_some()),
            }
        }
        group.bench_function(format!("stam/{name}"), |b| {
            b.iter(|| {
                for &(s, t) in &queries {
                    black_box(
                        astar.plan(&map, &PlanRequest::shortest(s, t)).ok().flatten().map(|p| p.length),
                    );
                }
            })
        });
        group.bench_function(format!("pathfinding/{name}"), |b| {
            b.iter(|| {
                for &(s, t) in &queries {
                    black_box(pathfinding_length(&map, s, t, &mut steps));
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
