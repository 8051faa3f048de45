//! Rooms found in maps: `stam map rooms` on the bundled ROS map, its errors, the world spaces
//! built on it, and (ignored: reads `../shared/data`) the room-segmentation benchmark's
//! targets and the nav2 maps.

use stam::segment::{Params, score};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn stam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stam")).args(args).output().expect("runs")
}

fn repo(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p).display().to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stam-rooms-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

#[test]
fn map_rooms_finds_the_flat_and_writes_labels_picture_and_a_world_block() {
    let d = scratch("cli");
    let labels = d.join("labels.png");
    let out = stam(&[
        "map",
        "rooms",
        &repo("worlds/apartment-map/apartment.yaml"),
        "--json",
        "--out",
        d.to_str().expect("path"),
        "--labels-out",
        labels.to_str().expect("path"),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let rooms = v["rooms"].as_array().expect("rooms");
    assert_eq!(rooms.len(), 5, "{v}");
    assert_eq!(v["doors"].as_array().expect("doors").len(), 4, "{v}");
    let total: f64 = rooms.iter().map(|r| r["area_m2"].as_f64().expect("area")).sum();
    assert!((80.0..96.0).contains(&total), "floor {total} m² of a 12 m × 8 m flat");
    // The label image: 16 bits, the map image's size, each room's pixels holding its id.
    let img = image::open(&labels).expect("label image");
    assert_eq!(img.color(), image::ColorType::L16);
    assert_eq!((img.width(), img.height()), (240, 160));
    let g = img.to_luma16();
    let ids: std::collections::BTreeSet<u16> = g.pixels().map(|p| p.0[0]).collect();
    assert_eq!(ids.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3, 4, 5]);
    // Row 0 of the image is the map's top (y = 8 m): the bedroom, not the living room.
    let top = g.get_pixel(60, 20).0[0] as usize;
    let bottom = g.get_pixel(60, 140).0[0] as usize;
    let y = |id: usize| rooms[id - 1]["centroid"][1].as_f64().expect("y");
    assert!(y(top) > 5.0 && y(bottom) < 5.0, "top {top} bottom {bottom}");
    // The picture and the RON block, which parses as a world's space.
    assert!(d.join("rooms.png").is_file());
    let ron_text = std::fs::read_to_string(d.join("rooms.ron")).expect("rooms.ron");
    let spec: stam::world::schema::SpaceSpec = ron::from_str(&ron_text).expect("a Rooms space");
    assert_eq!(spec.name(), "rooms");
    std::fs::remove_dir_all(&d).expect("cleanup");
}

#[test]
fn map_rooms_reads_a_bare_image_and_rejects_bad_input_with_exit_2() {
    let d = scratch("bare");
    // A bare 8-bit PNG: two 3 m × 3 m rooms at 5 cm with a 0.9 m door.
    let (w, h) = (130u32, 64u32);
    let img = image::GrayImage::from_fn(w, h, |x, y| {
        let wall = x < 2 || y < 2 || x >= w - 2 || y >= h - 2 || (x == 64 && !(23..41).contains(&y));
        image::Luma([if wall { 0 } else { 254 }])
    });
    let png = d.join("two.png");
    img.save(&png).expect("png");
    let p = png.to_str().expect("path");
    let out = stam(&["map", "rooms", p, "--resolution", "0.05", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["rooms"].as_array().map(Vec::len), Some(2), "{v}");
    let door = &v["doors"][0];
    assert!((door["x"].as_f64().expect("x") - 3.225).abs() < 0.15, "{door}");
    // The same flat inside the unknown grey of a SLAM map (205), with an alpha channel: the
    // unknown space is never a room (map_server's alpha rule would call it free), as the
    // benchmark's harness reads a map.
    let (w2, h2) = (w + 40, h + 40);
    let slam = image::RgbaImage::from_fn(w2, h2, |x, y| {
        let inside = (20..w + 20).contains(&x) && (20..h + 20).contains(&y);
        let v = if inside { img.get_pixel(x - 20, y - 20).0[0] } else { 205 };
        image::Rgba([v, v, v, 255])
    });
    let png2 = d.join("slam.png");
    slam.save(&png2).expect("png");
    let out = stam(&["map", "rooms", png2.to_str().expect("path"), "--resolution", "0.05", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v2: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v2["rooms"].as_array().map(Vec::len), Some(2), "{v2}");
    let floor = |v: &serde_json::Value| {
        v["rooms"]
            .as_array()
            .expect("rooms")
            .iter()
            .map(|r| r["area_m2"].as_f64().unwrap_or(f64::NAN))
            .sum::<f64>()
    };
    assert!((floor(&v2) - floor(&v)).abs() < 1e-9, "{} m² against {} m²", floor(&v2), floor(&v));
    for (args, says) in [
        (vec!["map", "rooms", p], "needs --resolution"),
        (vec!["map", "rooms", p, "--resolution", "0"], "--resolution must be in [0.0001, 100]"),
        (vec!["map", "rooms", p, "--resolution", "-1"], "--resolution must be in [0.0001, 100]"),
        (vec!["map", "rooms", p, "--resolution", "1e308"], "--resolution must be in [0.0001, 100]"),
        (vec!["map", "rooms", p, "--resolution", "0.05", "--min-room-area=-2"], "min_room_area"),
        (vec!["map", "rooms", p, "--resolution", "0.05", "--wall-gap=-1"], "wall_gap"),
        (vec!["map", "rooms", p, "--resolution", "0.05", "--wall-gap", "nan"], "wall_gap"),
    ] {
        let out = stam(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let junk = d.join("junk.png");
    std::fs::write(&junk, b"not an image").expect("write");
    let out = stam(&["map", "rooms", junk.to_str().expect("path"), "--resolution", "0.05"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("junk.png") && err.contains("cannot read the map image"), "{err}");
    let out = stam(&["map", "rooms", &repo("worlds/apartment-map/apartment.yaml"), "--resolution", "0.1"]);
    assert_eq!(out.status.code(), Some(2));
    let out = stam(&["map", "rooms", d.join("missing.pgm").to_str().expect("path"), "--resolution", "0.1"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&d).expect("cleanup");
}

#[test]
fn the_found_rooms_and_room_graph_carry_the_labels_and_the_task() {
    let w = stam::world::load(Path::new(&repo("worlds/apartment-map.ron"))).expect("world loads");
    let rooms = w.spaces.iter().find(|(n, ..)| n == "rooms").expect("rooms").1.space();
    assert_eq!(rooms.len(), 5);
    let alice = stam::geom::Point2::new(4.5, 2.6);
    assert_eq!(rooms.locate(alice).and_then(|a| rooms.label(a)), Some("living"));
    let graph = w.spaces.iter().find(|(n, ..)| n == "room-graph").expect("graph").1.space();
    assert_eq!(graph.len(), 5 + 4, "a place per room and per door");
    let labelled: Vec<_> = (0..graph.len()).filter_map(|a| graph.label(a)).collect();
    for l in ["living", "kitchen", "bedroom", "bathroom", "hall", "door"] {
        assert!(labelled.contains(&l), "{l} in {labelled:?}");
    }
    // `stam compare` runs the task on all three.
    let out = stam(&["compare", &repo("worlds/apartment-map.ron"), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    for s in ["\"map\"", "\"rooms\"", "\"room-graph\""] {
        assert!(text.contains(s), "{s} in {text}");
    }
}

/// Mean recall and precision over the 20 maps, with or without furniture.
fn benchmark(variant: &str) -> (f64, f64) {
    use rayon::prelude::*;
    let dir = crate::shared_data().join("roomseg");
    let scores: Vec<score::Score> = score::BENCHMARK_MAPS
        .par_iter()
        .map(|m| {
            let map = score::BenchmarkMap::read(&dir, m, variant == "_furnitures").expect("benchmark map");
            let seg = stam::segment::segment(&map.raster, map.frame(), &Params::default()).expect("segments");
            map.score(&seg.labels)
        })
        .collect();
    let n = scores.len() as f64;
    (scores.iter().map(|s| s.recall).sum::<f64>() / n, scores.iter().map(|s| s.precision).sum::<f64>() / n)
}

#[test]
#[ignore = "reads ../shared/data"]
fn roomseg_benchmark_without_furniture_reaches_95_95() {
    let (r, p) = benchmark("");
    assert!(r >= 0.95 && p >= 0.95, "recall {r:.4}, precision {p:.4}");
}

#[test]
#[ignore = "reads ../shared/data"]
fn roomseg_benchmark_with_furniture_reaches_91_94_5() {
    let (r, p) = benchmark("_furnitures");
    assert!(r >= 0.91 && p >= 0.945, "recall {r:.4}, precision {p:.4}");
}

#[test]
#[ignore = "reads ../shared/data"]
fn nav2_maps_segment_into_their_open_halls() {
    // Each nav2 map is one open space (the warehouse's shelves and the depot's pillars are
    // furniture to the segmentation); the depot keeps a strip behind its south wall apart.
    for (name, rooms) in [("tb3_sandbox", 1), ("warehouse", 1), ("depot", 2)] {
        let yaml = crate::shared_data().join(format!("rosmaps/{name}.yaml"));
        let m = stam::formats::rosmap::read(&yaml, stam::space::UnknownPolicy::Lethal).expect("map");
        let seg = stam::segment::segment_grid(&m.grid, &Params::default()).expect("segments");
        assert_eq!(seg.rooms.len(), rooms, "{name}");
        let free = m.grid.cells().iter().filter(|&&c| c == stam::space::Occupancy::Free).count();
        let labelled = seg.labels.iter().filter(|&&l| l > 0).count();
        assert!(labelled as f64 > 0.95 * free as f64, "{name}: {labelled} of {free} free cells in rooms");
    }
}

/// The ROSE² protocol on the real SLAM maps of `../shared/data/roomseg-real`: scoring ROSE²'s
/// own outputs reproduces its published per-map recall and precision (the data's README, from
/// `average_evaluation.txt` of declutter-reconstruct; printed to 3 decimals in %, so within half
/// a unit of the last), and stam's means per set stay at what docs/rooms.md reports (a floor
/// 0.5 points below, against regressions); both are at or above ROSE²'s published means on
/// both sets, which is asserted too.
#[test]
#[ignore = "reads ../shared/data/roomseg-real"]
fn real_slam_maps_are_scored_by_the_rose2_protocol() {
    use stam::segment::score::{REAL_MIN_PIXELS, REAL_SETS, RealMap, colour_ids, score};
    const PUBLISHED: [(&str, &str, f64, f64); 15] = [
        ("freiburg079_partial", "map2", 98.241, 89.662),
        ("freiburg079_partial", "map4", 96.015, 90.582),
        ("freiburg079_partial", "map6", 93.016, 89.544),
        ("freiburg079_partial", "map8", 97.435, 86.127),
        ("freiburg079_partial", "map10", 96.843, 92.699),
        ("freiburg079_partial", "map12", 98.814, 92.537),
        ("freiburg079_partial", "map15", 96.994, 95.218),
        ("ubremen_partial", "map3", 94.549, 77.810),
        ("ubremen_partial", "map5", 93.976, 82.522),
        ("ubremen_partial", "map7", 97.991, 77.888),
        ("ubremen_partial", "map9", 94.704, 84.267),
        ("ubremen_partial", "map11", 90.489, 80.525),
        ("ubremen_partial", "map13", 89.278, 82.940),
        ("ubremen_partial", "map15", 95.290, 83.913),
        ("ubremen_partial", "map17", 91.537, 79.814),
    ];
    // stam's means (recall, precision) per set, as docs/rooms.md reports them.
    const STAM: [(f64, f64); 2] = [(97.010, 91.056), (94.814, 92.059)];
    let data = crate::shared_data().join("roomseg-real");
    let params = stam::segment::Params::default();
    for ((set, maps), (want_r, want_p)) in REAL_SETS.iter().zip(STAM) {
        let (mut r, mut p) = (0.0, 0.0);
        for m in maps.iter() {
            let dir = data.join(set);
            let map = RealMap::read(&dir, m).expect("map");
            let (_, _, rose) = colour_ids(&dir.join("rose2").join(format!("{m}.png"))).expect("rose2");
            let theirs = score(&rose, &map.truth, REAL_MIN_PIXELS);
            let &(_, _, pr, pp) = PUBLISHED.iter().find(|(s, n, ..)| s == set && n == m).expect("published");
            assert!(
                (100.0 * theirs.recall - pr).abs() <= 0.0005 + 1e-9,
                "{set} {m}: recall {}",
                theirs.recall
            );
            assert!(
                (100.0 * theirs.precision - pp).abs() <= 0.0005 + 1e-9,
                "{set} {m}: precision {}",
                theirs.precision
            );
            let seg = stam::segment::segment(&map.raster, map.frame(), &params).expect("segment");
            let ours = map.score(&seg.labels);
            r += ours.recall;
            p += ours.precision;
        }
        let n = maps.len() as f64;
        let (r, p) = (100.0 * r / n, 100.0 * p / n);
        assert!(r >= want_r - 0.5 && p >= want_p - 0.5, "{set}: stam {r:.3} / {p:.3}");
        // ROSE²'s published means over the same maps (the data's README).
        let (rose_r, rose_p) =
            if *set == "freiburg079_partial" { (96.765, 90.910) } else { (93.477, 81.210) };
        assert!(r >= rose_r && p >= rose_p, "{set}: stam {r:.3} / {p:.3} against ROSE² {rose_r} / {rose_p}");
    }
}
