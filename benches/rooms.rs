//! Room segmentation on one core: the bundled ROS map (`worlds/apartment-map`), and the
//! room-segmentation benchmark's maps from `../shared/data/roomseg` (or `STAM_SHARED_DATA`)
//! when present: its largest map (office_g, 2050 × 2314 px), a furnished office (office_a) and
//! a laser scan (lab_ipa). `edt` is the exact distance transform of office_g alone, the floor
//! of any clearance-based method, and `no-wall-lines` the same map with `wall_gap` 0, both
//! measured in the same run; `cartesium-map17` is the largest real SLAM map of the ROSE²
//! evaluation (`roomseg-real`). The peers (scipy's EDT and
//! scikit-image's watershed) are timed by `benches/scripts/roomseg_peers.py`.
//!
//! Run: `cargo bench --bench rooms`.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, criterion_group, criterion_main};
use stam::segment::{Frame, Params};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn shared() -> PathBuf {
    std::env::var_os("STAM_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
}

fn bench(c: &mut Criterion) {
    // One core, as the target is stated.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
    let mut g = c.benchmark_group("segment");
    g.sample_size(20);
    let apartment = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/apartment-map/apartment.yaml");
    if let Ok(m) = stam::formats::rosmap::read(&apartment, stam::space::UnknownPolicy::Lethal) {
        g.bench_function("apartment-map", |b| {
            b.iter(|| pool.install(|| stam::segment::segment_grid(black_box(&m.grid), &Params::default())))
        });
    }
    let dir = shared().join("roomseg");
    let frame = Frame { origin: stam::geom::Point2::new(0.0, 0.0), resolution: 0.05, yaw: 0.0 };
    for name in ["office_g", "office_a_furnitures", "lab_ipa"] {
        let (map, furnished) = name.strip_suffix("_furnitures").map_or((name, false), |m| (m, true));
        let Ok(bm) = stam::segment::score::BenchmarkMap::read(&dir, map, furnished) else {
            eprintln!("skipping {name}: no {}", dir.display());
            continue;
        };
        let raster = bm.raster;
        g.bench_function(name, |b| {
            b.iter(|| pool.install(|| stam::segment::segment(black_box(&raster), frame, &Params::default())))
        });
        if name == "office_g" {
            // The same map without wall lines: the cost of reading the structure, measured in
            // the same run.
            let bare = Params { wall_gap: 0.0, ..Params::default() };
            g.bench_function("no-wall-lines/office_g", |b| {
                b.iter(|| pool.install(|| stam::segment::segment(black_box(&raster), frame, &bare)))
            });
            g.bench_function("edt/office_g", |b| {
                b.iter(|| {
                    pool.install(|| {
                        stam::space::edt::squared_distance_transform_u32(raster.width, raster.height, |a| {
                            !raster.free[a]
                        })
                    })
                })
            });
        }
    }
    // The largest real SLAM map of the ROSE² evaluation.
    let real = shared().join("roomseg-real").join("ubremen_partial");
    match stam::segment::score::RealMap::read(&real, "map17") {
        Ok(m) => {
            g.bench_function("cartesium-map17", |b| {
                b.iter(|| {
                    pool.install(|| {
                        stam::segment::segment(black_box(&m.raster), m.frame(), &Params::default())
                    })
                })
            });
        }
        Err(_) => eprintln!("skipping cartesium-map17: no {}", real.display()),
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
