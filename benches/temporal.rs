//! FreMEn speed: fitting the L-CAS door's 96 480 training observations over K = 84 periods, and
//! a temporal layer over a 10⁶-cell grid at one t beside the distance band on the same grid.
//!
//! The door data is read from `../shared/data/temporal` when it is there
//! (`$STAM_SHARED_DATA` overrides); otherwise a synthetic series of the same length and
//! sampling stands in. `benches/scripts/fremen_door.py` times the float64 NumPy reference of the
//! same fit. Run: `cargo bench --bench temporal`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::affordance::{Context, Temporal, TemporalScore, evaluate};
use stam::prelude::*;
use stam::space::Occupancy;
use stam::temporal::{Fremen, ModelSet, Order, PeriodGrid, TemporalModel};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;

fn door() -> Vec<(f64, f64)> {
    let data = std::env::var_os("STAM_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let file = data.join("temporal/greg_door_2016_min/training_data.txt");
    if let Ok(mut m) = stam::temporal::read_observations(&file) {
        eprintln!("door: {}", file.display());
        return m.remove(stam::temporal::SINGLE_AREA).unwrap_or_default();
    }
    eprintln!("door: synthetic (no {})", file.display());
    (0..96_480)
        .map(|i| {
            let t = 1_451_865_600.0 + i as f64 * 60.0;
            let h = (t % 86_400.0) / 3600.0;
            (t, f64::from(u8::from((9.0..11.0).contains(&h) && (i * 7919) % 5 != 0)))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let obs = door();
    let mut g = c.benchmark_group("fremen");
    g.bench_function("fit-door-96480-k84", |b| {
        b.iter(|| black_box(Fremen::fit(PeriodGrid::default(), 4, black_box(&obs)).expect("fit")))
    });
    g.bench_function("fit-door-auto-order", |b| {
        b.iter(|| {
            black_box(TemporalModel::fit(PeriodGrid::default(), Order::Auto, black_box(&obs)).expect("fit"))
        })
    });
    g.finish();

    // A 1000 × 1000 grid (5 cm cells) cut into 3 × 3 labelled rooms, one model each.
    let n = 1000;
    let mut grid =
        GridSpace::new(n, n, 0.05, Point2::default(), vec![Occupancy::Free; n * n], Default::default())
            .expect("grid");
    let mut models = std::collections::BTreeMap::new();
    let model = TemporalModel::fit(PeriodGrid::default(), Order::Fixed(4), &obs).expect("fit");
    for r in 0..9 {
        let (x, y) = ((r % 3) as f64 * 50.0 / 3.0, (r / 3) as f64 * 50.0 / 3.0);
        let s = 50.0 / 3.0;
        let poly =
            [Point2::new(x, y), Point2::new(x + s, y), Point2::new(x + s, y + s), Point2::new(x, y + s)];
        let name = format!("room-{r}");
        grid.label_polygon(&poly, &name).expect("label");
        models.insert(name, model.clone());
    }
    let temporal = Temporal::new(Arc::new(ModelSet::new("bench", models)), TemporalScore::Likely);
    let band = DistanceBand { min: 1.2, max: 2.0, soft: 0.6 };
    let task = Task::new(TaskKind::Approach, "resident");
    let people = vec![Entity::new("resident", EntityKind::Person, Pose2::new(25.3, 25.3, 0.4))];
    let state = WorldState::new(1_458_000_000.0, people, vec![task.clone()]).expect("state");
    let ctx = Context { space: &grid, state: &state, task: &task };
    let mut g = c.benchmark_group("layer-1000x1000");
    g.bench_function("temporal", |b| {
        b.iter(|| black_box(evaluate(&temporal, black_box(&ctx)).expect("eval")))
    });
    g.bench_function("distance-band", |b| {
        b.iter(|| black_box(evaluate(&band, black_box(&ctx)).expect("eval")))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
