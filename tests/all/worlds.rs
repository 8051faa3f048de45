//! The world files: every bundled world runs through the binary on every representation;
//! every file in `tests/bad-worlds/` exits with code 2, without a panic, with its expected place
//! and message. Each bad world's first line is `// expect: LINE: fragment`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn stam(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stam")).args(args).current_dir(dir).output().expect("runs")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn bundled_worlds_run_on_every_representation() {
    for (world, spaces) in [("apartment", 3), ("office", 2), ("hospital", 1)] {
        let file = format!("worlds/{world}.ron");
        let out = stam(&["check", &file], &root());
        assert!(out.status.success(), "{world}: {}", String::from_utf8_lossy(&out.stderr));
        let out = stam(&["compare", &file, "--json"], &root());
        assert!(out.status.success(), "{world}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let runs = v["runs"].as_array().expect("runs");
        assert!(runs.len() >= spaces, "{world}: {} runs", runs.len());
        for r in runs {
            let g = &r["goal"];
            assert!(g["x"].is_number(), "{world}/{}: no goal: {}", r["space"], g);
            assert!(r["path"]["length"].as_f64().is_some_and(|l| l > 0.0), "{world}/{}: no path", r["space"]);
            for a in r["affordances"].as_array().expect("affordances") {
                let (lo, hi) = (a["min"].as_f64().unwrap_or(-1.0), a["max"].as_f64().unwrap_or(2.0));
                assert!((0.0..=1.0).contains(&lo) && (0.0..=1.0).contains(&hi), "{world}: {a}");
            }
        }
        // The first task's goal is at a following distance from its target on the main space.
        let d = v["goal"]["distance_to_target"].as_f64().expect("distance");
        assert!((0.8..=3.2).contains(&d), "{world}: goal {d} m from the target");
    }
}

#[test]
fn aruba_meets_the_resident_where_they_are_likely_at_that_hour() {
    // Day 112 (after the 112 days the presence models were fitted on), at 03:00 and 19:00.
    let room_at = |hour: u32| {
        let t = (112 * 86_400 + hour * 3600).to_string();
        let out = stam(&["compare", "worlds/aruba.ron", "--time", &t, "--json"], &root());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let world = stam::world::load(&root().join("worlds/aruba.ron")).expect("world");
        let runs = v["runs"].as_array().expect("runs").clone();
        runs.iter()
            .enumerate()
            .map(|(i, r)| {
                let area = r["goal"]["area"].as_u64().expect("goal") as usize;
                world.spaces[i].1.space().label(area).expect("label").to_string()
            })
            .collect::<Vec<_>>()
    };
    // The same temporal signature on the grid (cells take their room's model) and on the rooms.
    assert_eq!(room_at(3), ["Master_Bedroom", "Master_Bedroom"]);
    assert_eq!(room_at(19), ["Living_Room", "Living_Room"]);
}

#[test]
fn run_writes_maps_for_nav2() {
    let dir = std::env::temp_dir().join(format!("stam-run-{}", std::process::id()));
    let out = stam(&["run", "worlds/apartment.ron", "--out", dir.to_str().expect("path")], &root());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let gain = stam::formats::rosmap::read(
        &dir.join("apartment-alice-grid-gain.yaml"),
        stam::space::UnknownPolicy::Lethal,
    )
    .expect("the exported gain map reads back as a map_server map");
    assert_eq!((gain.grid.width(), gain.grid.height()), (120, 80));
    // The cost map loads the right way round: every wall of the world is occupied, the open
    // floor free; A_E reads back as 1 − occupancy within 1/510 + 1/200.
    let w = stam::world::load(&root().join("worlds/apartment.ron")).expect("world");
    let stam::world::Built::Grid(g) = &w.spaces[0].1 else { panic!("a grid") };
    let read = |name: &str| {
        stam::formats::rosmap::read(
            &dir.join(format!("apartment-alice-grid-{name}.yaml")),
            stam::space::UnknownPolicy::Lethal,
        )
        .expect("reads")
        .grid
    };
    let cost = read("cost");
    use stam::space::{Occupancy, Space};
    for a in 0..g.len() {
        if !g.passable(a) {
            assert_eq!(cost.cells()[a], Occupancy::Occupied, "wall cell {a}");
        } else if w.spaces[0].2[a] == 0.0 {
            assert_eq!((cost.cells()[a], cost.static_cost(a)), (Occupancy::Free, 0.0), "floor cell {a}");
        }
    }
    let composed = read("composed");
    let o = w.tick(0).expect("tick");
    for a in 0..g.len() {
        let occ =
            if composed.cells()[a] == Occupancy::Occupied { 1.0 } else { composed.static_cost(a) as f64 };
        assert!(((1.0 - occ) - o.composed[a] as f64).abs() <= 1.0 / 510.0 + 1.0 / 200.0 + 1e-9, "cell {a}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn expectation(text: &str) -> (usize, String) {
    let first = text.lines().next().unwrap_or_default();
    let rest = first.strip_prefix("// expect: ").expect("first line is // expect: LINE: fragment");
    let (line, fragment) = rest.split_once(": ").expect("LINE: fragment");
    (line.parse().expect("line number"), fragment.to_string())
}

#[test]
fn bad_worlds_exit_2_with_the_place_and_the_reason() {
    let dir = root().join("tests/bad-worlds");
    let mut n = 0;
    let mut files: Vec<_> =
        std::fs::read_dir(&dir).expect("folder").filter_map(|e| e.ok()).map(|e| e.path()).collect();
    files.sort();
    for p in files.iter().filter(|p| p.extension().is_some_and(|e| e == "ron")) {
        let name = p.file_name().and_then(|n| n.to_str()).expect("name");
        let (line, fragment) = expectation(&std::fs::read_to_string(p).expect("read"));
        let out = stam(&["check", name], &dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(err.contains(&format!("{name}:{line}:")), "{name}: expected line {line} in '{err}'");
        assert!(err.contains(&fragment), "{name}: expected '{fragment}' in '{err}'");
        n += 1;
    }
    assert!(n >= 15, "only {n} bad worlds");
}

#[test]
#[ignore = "reads ../shared/data"]
fn namespaced_urdf_is_rejected_as_xacro() {
    // The bad world names the shared URDF relative to a checkout beside `shared/`; point it at
    // the shared data folder wherever that is ($STAM_SHARED_DATA).
    let text = std::fs::read_to_string(root().join("tests/bad-worlds/namespaced-urdf.ron")).expect("read");
    let urdf = crate::shared_data().join("urdf");
    let text = text.replace("../../../shared/data/urdf", &urdf.display().to_string());
    let dir = std::env::temp_dir().join(format!("stam-xacro-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    std::fs::write(dir.join("namespaced-urdf.ron"), text).expect("write");
    let out = stam(&["check", "namespaced-urdf.ron"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("unexpanded xacro") && err.contains("turtlebot3_burger_namespaced.urdf:"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pictures_render_on_every_representation() {
    let dir = std::env::temp_dir().join(format!("stam-png-{}", std::process::id()));
    for world in ["apartment", "hospital"] {
        let out =
            stam(&["compare", &format!("worlds/{world}.ron"), "--out", dir.to_str().expect("path")], &root());
        assert!(out.status.success(), "{world}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let mut pngs = 0;
    for e in std::fs::read_dir(&dir).expect("out dir").filter_map(|e| e.ok()) {
        if e.path().extension().is_some_and(|x| x == "png") {
            let bytes = std::fs::read(e.path()).expect("read");
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 10_000, "{:?}", e.path());
            pngs += 1;
        }
    }
    // apartment: grid, graph, rooms × (composed, gain) + one side by side;
    // hospital: the follow task × (composed, gain) + one side by side.
    assert_eq!(pngs, 10);
    std::fs::remove_dir_all(&dir).ok();
}

/// Husarion's ROSbot 2 carries Gazebo `<surface>` blocks in its collisions, which urdfdom
/// ignores: the footprint loads (it failed with "unknown variant '0'" before).
#[test]
#[ignore = "reads ../shared/data"]
fn rosbot_urdf_loads_as_urdfdom_reads_it() {
    let path = crate::shared_data().join("urdf/rosbot.urdf");
    let f = stam::formats::urdf::read_footprint(&path, None).expect("rosbot footprint");
    assert!(f.inscribed_radius > 0.05 && f.circumscribed_radius < 0.5, "{f:?}");
    for robot in ["husky.urdf", "turtlebot3_burger.urdf"] {
        assert!(
            stam::formats::urdf::read_footprint(&crate::shared_data().join("urdf").join(robot), None).is_ok()
        );
    }
}

/// A world names a learned signature by its file (what `stam learn fit --out` wrote) instead of
/// pasting it; a file that holds several needs the name, a missing one is an error at its place.
#[test]
fn a_world_names_a_signature_by_its_file() {
    let dir = std::env::temp_dir().join(format!("stam-sigfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let mut lib = stam::library::Library::default();
    let near = stam::library::Signature::DistanceBand(stam::affordance::DistanceBand {
        min: 1.2,
        max: 2.0,
        soft: 0.6,
    });
    lib.insert("near", near.clone());
    lib.save(&dir.join("one.ron")).expect("save");
    lib.insert(
        "far",
        stam::library::Signature::DistanceBand(stam::affordance::DistanceBand {
            min: 3.0,
            max: 4.0,
            soft: 0.5,
        }),
    );
    lib.save(&dir.join("two.ron")).expect("save");
    let path = root().join("worlds/apartment.ron");
    let text = std::fs::read_to_string(&path).expect("apartment");
    let with = |entry: &str| {
        let t = text.replace(r#""follow-distance": DistanceBand((min: 1.2, max: 2.0, soft: 0.6)),"#, entry);
        stam::world::parse(&t, &path)
    };
    let one = dir.join("one.ron").display().to_string();
    let two = dir.join("two.ron").display().to_string();
    let w = with(&format!(r#""follow-distance": File((path: "{one}")),"#)).expect("world");
    let base = stam::world::load(&path).expect("apartment");
    let (a, b) = (w.tick(0).expect("tick"), base.tick(0).expect("tick"));
    assert_eq!(a.goal.map(|g| g.area), b.goal.map(|g| g.area), "the same signature, from its file");
    let e = with(&format!(r#""follow-distance": File((path: "{two}")),"#)).err().expect("ambiguous");
    assert!(e.to_string().contains("name one with `signature`"), "{e}");
    assert!(with(&format!(r#""follow-distance": File((path: "{two}", signature: Some("near"))),"#)).is_ok());
    let e = with(r#""follow-distance": File((path: "no-such.ron")),"#).err().expect("missing");
    assert!(e.line > 0 && e.to_string().contains("no-such.ron"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
