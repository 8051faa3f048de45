//! Scores the room segmentation on real SLAM maps with the protocol of the ROSE² evaluation
//! (Luperto et al., RA-L 2022): the two sets of `../shared/data/roomseg-real` (partial maps of
//! Freiburg building 079 and of the Bremen Cartesium), every ground-truth colour a room,
//! regions of 200 px or less dropped on both sides, nothing masked (`stam::segment::score`).
//!
//! `cargo run --release --example roomseg_real [-- DATA] [--json FILE] [--out DIR] [--set name=value]`
//!
//! For each map: stam's recall and precision (mean over rooms and over segments, and pooled
//! over pixels) beside ROSE²'s own output scored the same way, and the time to segment (run
//! with `RAYON_NUM_THREADS=1` for the one-core figure). The same parameters serve every map.

use stam::segment::score::{REAL_SETS, RealMap, colour_ids, score};
use stam::segment::{Params, segment};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let data = match args.first().filter(|a| !a.starts_with("--")) {
        Some(d) => PathBuf::from(d),
        None => std::env::var_os("STAM_SHARED_DATA")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
            .join("roomseg-real"),
    };
    let json = args.iter().position(|a| a == "--json").and_then(|k| args.get(k + 1)).cloned();
    let out = args.iter().position(|a| a == "--out").and_then(|k| args.get(k + 1)).map(PathBuf::from);
    let mut params = Params::default();
    // `--set name=value`, for parameter studies.
    for k in args.iter().enumerate().filter(|(_, a)| *a == "--set").map(|(k, _)| k + 1) {
        let (name, value) = args.get(k).and_then(|s| s.split_once('=')).ok_or("--set name=value")?;
        if !params.set(name, value.parse()?) {
            return Err(format!("unknown parameter {name}; known: {}", Params::NAMES.join(", ")).into());
        }
    }
    let mut rows = Vec::new();
    for (set, maps) in REAL_SETS {
        let dir = data.join(set);
        println!("{set}");
        println!(
            "{:<6} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}",
            "map", "rooms", "stam R", "stam P", "R pooled", "P pooled", "ROSE² R", "ROSE² P", "ms"
        );
        let (mut sums, mut n) = ([0.0f64; 6], 0.0);
        for &m in maps {
            let map = RealMap::read(&dir, m)?;
            let t0 = Instant::now();
            let seg = segment(&map.raster, map.frame(), &params)?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            let ours = map.score(&seg.labels);
            let (_, _, rose) = colour_ids(&dir.join("rose2").join(format!("{m}.png")))?;
            let theirs = score(&rose, &map.truth, stam::segment::score::REAL_MIN_PIXELS);
            println!(
                "{m:<6} {:>5} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {ms:>8.1}",
                ours.rooms,
                100.0 * ours.recall,
                100.0 * ours.precision,
                100.0 * ours.recall_pooled,
                100.0 * ours.precision_pooled,
                100.0 * theirs.recall,
                100.0 * theirs.precision
            );
            for (s, v) in sums.iter_mut().zip([
                ours.recall,
                ours.precision,
                ours.recall_pooled,
                ours.precision_pooled,
                theirs.recall,
                theirs.precision,
            ]) {
                *s += v;
            }
            n += 1.0;
            if let Some(dir) = &out {
                std::fs::create_dir_all(dir)?;
                let shades: Vec<u8> = map.raster.free.iter().map(|&f| if f { 255 } else { 60 }).collect();
                stam::render::draw_rooms(&dir.join(format!("{set}-{m}.png")), &seg, &shades)?;
            }
            rows.push(serde_json::json!({
                "set": set, "map": m, "rooms": ours.rooms, "segments": ours.segments, "ms": ms,
                "stam": ours, "rose2": theirs,
            }));
        }
        let mean: Vec<f64> = sums.iter().map(|s| 100.0 * s / n).collect();
        println!(
            "{:<6} {:>5} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3}",
            "mean", "", mean[0], mean[1], mean[2], mean[3], mean[4], mean[5]
        );
        println!();
    }
    if let Some(path) = json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)?;
    }
    Ok(())
}
