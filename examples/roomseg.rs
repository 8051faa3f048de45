//! Scores the room segmentation on the benchmark of Bormann et al. (ICRA 2016):
//! `cargo run --release --example roomseg -- ../shared/data/roomseg [--json FILE] [--out DIR]`
//! (`--out`: each map's picture and 16-bit label image).
//!
//! For each of the 20 maps, without and with furniture: recall, precision, segments against
//! rooms, and the time to segment (one thread: run with `RAYON_NUM_THREADS=1` for the
//! one-core figure). The ground truth and the rules are those of `stam::segment::score`.

use stam::segment::{Params, score};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(
        args.first().ok_or("usage: roomseg DIR [--json FILE] [--out DIR] [--only MAP] [--set name=value]")?,
    );
    let json = args.iter().position(|a| a == "--json").and_then(|k| args.get(k + 1)).cloned();
    let png = args.iter().position(|a| a == "--out").and_then(|k| args.get(k + 1)).map(PathBuf::from);
    let only = args.iter().position(|a| a == "--only").and_then(|k| args.get(k + 1)).cloned();
    let mut params = Params::default();
    // `--set name=value`, for parameter studies.
    for k in args.iter().enumerate().filter(|(_, a)| *a == "--set").map(|(k, _)| k + 1) {
        let (name, value) = args.get(k).and_then(|s| s.split_once('=')).ok_or("--set name=value")?;
        let v: f64 = value.parse()?;
        if !params.set(name, v) {
            return Err(format!("unknown parameter {name}; known: {}", Params::NAMES.join(", ")).into());
        }
    }
    let mut rows = Vec::new();
    for variant in ["", "_furnitures"] {
        let (mut sr, mut sp, mut n) = (0.0, 0.0, 0.0);
        let mut times = Vec::new();
        println!(
            "{:<18} {:>7} {:>7} {:>5} {:>5} {:>8}",
            if variant.is_empty() { "map" } else { "map (furnished)" },
            "recall",
            "prec",
            "segs",
            "rooms",
            "ms"
        );
        for m in score::BENCHMARK_MAPS {
            if only.as_deref().is_some_and(|o| o != m) {
                continue;
            }
            let map = score::BenchmarkMap::read(&dir, m, !variant.is_empty())?;
            let raster = &map.raster;
            let t0 = Instant::now();
            let seg = stam::segment::segment(raster, map.frame(), &params)?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            let s = map.score(&seg.labels);
            println!(
                "{m:<18} {:>7.3} {:>7.3} {:>5} {:>5} {:>8.1}",
                s.recall, s.precision, s.segments, s.rooms, ms
            );
            sr += s.recall;
            sp += s.precision;
            n += 1.0;
            times.push(ms);
            if let Some(d) = &png {
                let shades: Vec<u8> = raster.free.iter().map(|&f| if f { 255 } else { 60 }).collect();
                stam::render::draw_rooms(&d.join(format!("{m}{variant}.png")), &seg, &shades)?;
                let labels = d.join(format!("{m}{variant}_labels.png"));
                stam::formats::labels::write_label_png(&labels, seg.width, seg.height, &seg.labels)?;
            }
            rows.push(serde_json::json!({"map": m, "furniture": !variant.is_empty(), "recall": s.recall,
                "precision": s.precision, "segments": s.segments, "rooms": s.rooms, "ms": ms}));
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{:<18} {:>7.3} {:>7.3}   median {:.1} ms, max {:.1} ms\n",
            "mean",
            sr / n,
            sp / n,
            times[times.len() / 2],
            times[times.len() - 1]
        );
    }
    if let Some(f) = json {
        std::fs::write(f, serde_json::to_string_pretty(&rows)?)?;
    }
    Ok(())
}
