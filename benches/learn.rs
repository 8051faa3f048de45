//! Learning: fitting k = 1..8 with 5 restarts on the 10 000 × 6 reference set, per-sample
//! scoring, a warm refit, and the learned affordance (a conditional 2-D mixture of 8 components)
//! over the 1000 × 1000 grid of `gmr_grid_k8.json`. Needs `../shared/reference` (or
//! `$STAM_SHARED_REFERENCE`); skips without it. The scikit-learn and numpy figures come from
//! `benches/scripts/sklearn_baseline.py`, run by hand in the same session.
//!
//! `fit-following-…` fits the same way a following data set of the same shape: the six raw
//! columns of 10 000 steps simulated by `stam simulate worlds/apartment.ron --steps 10000
//! --seed 1` (made here by the library, the same rows; the script reads the CSV that command
//! writes). It needs no shared data.
//!
//! Run: `cargo bench --bench learn`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::learn::{FitOptions, Gmm, GridSpec, read_csv, select_by_bic};
use std::hint::black_box;
use std::path::PathBuf;

fn reference() -> PathBuf {
    std::env::var_os("STAM_SHARED_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/reference"))
}

fn conditional() -> Option<Gmm> {
    let text = std::fs::read_to_string(reference().join("gmr_grid_k8.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let c = &v["conditional"];
    let nums = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array().into_iter().flatten().filter_map(|x| x.as_f64()).collect()
    };
    let weights = nums(&c["priors"]);
    let means = c["means"].as_array()?.iter().map(nums).collect();
    let covs = c["covariances"]
        .as_array()?
        .iter()
        .map(|m| m.as_array().into_iter().flatten().flat_map(nums).collect())
        .collect();
    Gmm::new(weights, means, covs).ok()
}

/// The six raw columns (target x, y, heading, follower x, y, heading) of 10 000 simulated
/// following steps in the bundled apartment, as `stam simulate … --steps 10000 --seed 1`.
fn following() -> Option<Vec<f64>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/apartment.ron");
    let w = stam::world::load(&path).ok()?;
    let (fw, radius) = stam::experiment::FollowingWorld::from_world(&w).ok()?;
    let cfg = stam::sim::SimConfig { steps: 10_000, seed: 1, radius, ..Default::default() };
    let rows = stam::sim::simulate(&fw.grid, fw.target, fw.follower, &cfg).ok()?;
    Some(
        rows.iter()
            .flat_map(|r| {
                [r.target.x, r.target.y, r.target.heading, r.follower.x, r.follower.y, r.follower.heading]
            })
            .collect(),
    )
}

fn bench(c: &mut Criterion) {
    if let Some(f) = following() {
        let mut g = c.benchmark_group("learn");
        g.sample_size(10);
        let sel = select_by_bic(&f, 6, 8, &FitOptions::new(1)).expect("fit");
        eprintln!(
            "following set: {} × 6, chosen k = {}, mean log-likelihood {:.4} per sample",
            f.len() / 6,
            sel.chosen_k,
            sel.model.score(&f).expect("score")
        );
        g.bench_function("fit-following-k1..8-n_init5-tol1e-3", |b| {
            b.iter(|| black_box(select_by_bic(&f, 6, 8, &FitOptions::new(1)).expect("fit").chosen_k))
        });
        g.finish();
    }
    let Ok(table) = read_csv(&reference().join("mix6d_n10000.csv")) else {
        eprintln!("skipping: no reference data at {}", reference().display());
        return;
    };
    let x = table.values;
    let mut g = c.benchmark_group("learn");
    g.sample_size(10);
    for tol in [1e-3, 1e-4] {
        g.bench_function(format!("fit-mix6d-k1..8-n_init5-tol{tol:e}"), |b| {
            b.iter(|| {
                black_box(
                    select_by_bic(&x, 6, 8, &FitOptions { tol, ..FitOptions::new(1) }).expect("fit").chosen_k,
                )
            })
        });
    }
    let (model, _) = Gmm::fit(&x, 6, &FitOptions::new(4)).expect("fit");
    g.bench_function("score_samples-mix6d-k4-10000", |b| {
        b.iter(|| black_box(model.score_samples(&x).expect("score")))
    });
    let half = &x[..x.len() / 2];
    let (old, _) = Gmm::fit(half, 6, &FitOptions::new(4)).expect("fit");
    g.bench_function("refit-warm-mix6d-k4", |b| {
        b.iter(|| black_box(old.refit(&x, &FitOptions::new(4)).expect("refit")))
    });
    g.bench_function("fit-cold-mix6d-k4-n_init5", |b| {
        b.iter(|| black_box(Gmm::fit(&x, 6, &FitOptions::new(4)).expect("fit")))
    });
    if let Some(cond) = conditional() {
        let spec = GridSpec { x_min: 0.0, y_min: 0.0, cell: 0.01, cols: 1000, rows: 1000 };
        let mut out = vec![0.0; 1_000_000];
        g.bench_function("gmr-grid-1000x1000-k8", |b| {
            b.iter(|| {
                cond.density_grid(&spec, &mut out).expect("grid");
                black_box(out[500_500])
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
