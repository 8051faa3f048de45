//! The `stam` binary: exit codes, messages that name the place, JSON fields.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn stam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stam")).args(args).output().expect("runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stam-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn write(dir: &Path, file: &str, text: &str) -> String {
    let p = dir.join(file);
    std::fs::write(&p, text).expect("write");
    p.display().to_string()
}

/// 400 rows drawn from a known two-component mixture (a, b), plus a noise column c.
fn csv() -> String {
    let truth = stam::learn::Gmm::new(
        vec![0.5, 0.5],
        vec![vec![0.0, 0.0, 0.0], vec![6.0, 2.0, 0.0]],
        vec![
            vec![0.5, 0.1, 0.0, 0.1, 0.4, 0.0, 0.0, 0.0, 1.0],
            vec![0.6, -0.1, 0.0, -0.1, 0.3, 0.0, 0.0, 0.0, 1.0],
        ],
    )
    .expect("mixture");
    let x = truth.sample(400, 1);
    let mut s = String::from("a,b,c\n");
    for r in x.chunks(3) {
        s += &format!("{},{},{}\n", r[0], r[1], r[2]);
    }
    s
}

#[test]
fn learn_fit_and_query_round_trip() {
    let dir = scratch("fit");
    let data = write(&dir, "d.csv", &csv());
    let model = dir.join("m.ron").display().to_string();
    let out = stam(&["learn", "fit", &data, "--columns", "a,b", "--k-max", "4", "--out", &model, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["chosen_k"], 2);
    let c = &v["candidates"][0];
    for key in ["k", "bic", "aic", "mean_log_likelihood", "iterations", "converged"] {
        assert!(!c[key].is_null(), "candidate lacks {key}");
    }
    let out = stam(&["learn", "query", &model, "--given", "a=6.0", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let q: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let mean = q["mean"][0].as_f64().expect("mean");
    assert!((mean - 2.0).abs() < 0.5, "b given a = 6 is near 2: {mean}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_learning_input_exits_2_and_names_the_place() {
    let dir = scratch("bad");
    let cases = [
        ("bad-number.csv", "a,b\n1,2\n3,x\n", vec![], "bad-number.csv:3:2"),
        ("short-row.csv", "a,b\n1,2\n3\n", vec![], "short-row.csv:3:"),
        ("nan.csv", "a,b\n1,2\n3,nan\n", vec![], "nan.csv:3:2"),
        ("empty.csv", "", vec![], "empty.csv:1:1"),
        ("columns.csv", "a,b\n1,2\n3,4\n", vec!["--columns", "a,zz"], "no column 'zz'"),
        ("few.csv", "a,b\n1,2\n3,4\n", vec!["--k-max", "8"], "too few"),
    ];
    for (file, text, extra, want) in cases {
        let p = write(&dir, file, text);
        let mut args = vec!["learn", "fit", p.as_str()];
        args.extend(extra);
        let out = stam(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(want), "{file}: '{err}' lacks '{want}'");
        assert!(!err.contains("panicked"), "{file}: {err}");
    }
    let out = stam(&["learn", "fit", "/nonexistent/d.csv"]);
    assert_eq!(out.status.code(), Some(2));
    let out = stam(&["learn", "fit", "x.csv", "--k-max", "many"]);
    assert_eq!(out.status.code(), Some(2), "clap rejects bad numbers with 2");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn movingai_errors_name_the_line() {
    let dir = scratch("mai");
    let map = write(&dir, "m.map", "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n");
    let out = stam(&["movingai", &map, &map]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("m.map:6:"));
    let map = write(&dir, "ok.map", "type octile\nheight 1\nwidth 3\nmap\n...\n");
    let scen = write(&dir, "ok.scen", "version 1\n0\tok.map\t3\t1\t0\t0\t2\t0\t2\n");
    let out = stam(&["movingai", &map, &scen, "--repeat", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--repeat must be at least 1"));
    let out = stam(&["movingai", &map, &scen, "--repeat", "3", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((report["matched"].as_u64(), report["repeats"].as_u64()), (Some(1), Some(3)));
    std::fs::remove_dir_all(&dir).ok();
}

/// The JSON lines `stam ARGS` prints, on `threads` rayon threads.
fn json_lines(args: &[&str], threads: &str) -> Vec<serde_json::Value> {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).expect("json")).collect()
}

/// `stam play` on the bundled world with time from t = 58 to 62 s at 5 Hz, on `threads` rayon
/// threads: its JSON lines, and the same lines without the timings.
fn play_lines(extra: &[&str], threads: &str) -> (Vec<serde_json::Value>, Vec<serde_json::Value>) {
    let mut args =
        vec!["play", "worlds/office-day.ron", "--from", "58", "--to", "62", "--rate", "5", "--json"];
    args.extend_from_slice(extra);
    let mut lines = json_lines(&args, threads);
    let summary = lines.pop().expect("a summary line");
    assert!(summary["summary"]["ticks"].is_number(), "{summary}");
    let stripped = lines
        .iter()
        .map(|v| {
            let mut v = v.clone();
            for k in ["ms", "stages_ms", "areas_evaluated", "areas_recomposed", "expanded"] {
                v.as_object_mut().expect("object").remove(k);
            }
            v
        })
        .collect();
    (lines, stripped)
}

/// A line per tick, the task switching at its window, and the same lines when every map is
/// recomputed at every tick and on one thread or two.
#[test]
fn play_gives_a_line_per_tick_the_same_with_full_recomputes_and_on_any_thread_count() {
    let (lines, inc) = play_lines(&[], "2");
    assert_eq!(lines.len(), 21);
    assert_eq!(lines[0]["task"]["target"], "bob");
    assert_eq!(lines[20]["task"]["target"], "alice");
    assert!(lines.iter().all(|l| l["goal"]["x"].is_number()), "a goal at every tick");
    assert!(lines[1..].iter().any(|l| l["replanned"] == false), "paths are kept between ticks");
    assert_eq!(inc, play_lines(&["--full"], "2").1, "incremental and full recomputes differ");
    assert_eq!(inc, play_lines(&[], "1").1, "one thread and two differ");
}

/// A world with no track: every tick alike.
#[test]
fn play_on_a_still_world_gives_equal_ticks() {
    let mut lines =
        json_lines(&["play", "worlds/apartment.ron", "--to", "1", "--robot", "fixed", "--json"], "2");
    let summary = lines.pop().expect("a summary line");
    assert_eq!(summary["summary"]["goal_switches"], 0);
    assert_eq!(lines.len(), 11);
    for l in &lines[1..] {
        assert_eq!(l["goal"], lines[0]["goal"]);
        assert_eq!(l["goal_changed"], false);
        assert_eq!(l["replanned"], false);
        assert_eq!(l["areas_evaluated"], 0, "nothing moved, nothing evaluated");
    }
}

/// On the bundled office floor, following bob as he walks: β chosen for the default horizon
/// changes less than half as often as β for the present (at the same δ), every β admissible,
/// and the robot (1 m/s, fast enough to follow) no farther from the band.
#[test]
fn goals_chosen_ahead_halve_the_switches_on_the_office_floor() {
    let summary = |extra: &[&str]| {
        let mut args = vec!["play", "worlds/office-day.ron", "--speed", "1", "--json"];
        args.extend_from_slice(extra);
        json_lines(&args, "2").pop().expect("a summary line")["summary"].clone()
    };
    let (ahead, now) = (summary(&[]), summary(&["--horizon", "0"]));
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    assert!(f(&now, "goal_switches") > 20.0, "{now}");
    assert!(
        f(&ahead, "switches_per_minute") <= 0.5 * f(&now, "switches_per_minute"),
        "{ahead} against {now}"
    );
    assert!(f(&ahead, "robot_band_error_m") <= f(&now, "robot_band_error_m"), "{ahead} against {now}");
    assert!(f(&ahead, "lowest_goal_likelihood") >= 0.4, "{ahead}");
    assert_eq!(ahead["band"], serde_json::json!([1.2, 2.0]));
    assert!(f(&ahead, "mean_goal_lifetime_s") > 2.0 * f(&now, "mean_goal_lifetime_s") * 0.9);
    let out = stam(&["play", "worlds/office-day.ron", "--horizon", "31"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--horizon"));
}

#[test]
fn play_refuses_bad_arguments_with_exit_2() {
    for (args, want) in [
        (vec!["--rate", "0"], "--rate"),
        (vec!["--from", "20", "--to", "10"], "comes before"),
        (vec!["--speed=-1"], "speed"),
        (vec!["--margin", "2"], "switch_margin"),
        // Negative numbers reach their own check, which says what is allowed.
        (vec!["--rate", "-1"], "--rate must be in [0.001, 1000]"),
        (vec!["--speed", "-1"], "speed"),
        (vec!["--rate", "1e9", "--to", "11"], "--rate must be in"),
        (vec!["--rate", "1e-320"], "--rate must be in"),
        // Work without bounds is refused before anything is allocated.
        (vec!["--to", "1e9"], "at most 1000000"),
        (vec!["--from=-1e308"], "within ±1e12"),
    ] {
        let mut all = vec!["play", "worlds/office-day.ron"];
        all.extend_from_slice(&args);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_stam")).args(&all).output().expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// An output folder that cannot be one is refused before any work, with its path, exit 2.
#[test]
fn out_paths_are_checked_before_the_work() {
    let dir = scratch("outpath");
    let file = write(&dir, "taken", "a file");
    for args in [
        vec!["run", "worlds/apartment.ron", "--out", file.as_str()],
        vec!["play", "worlds/apartment.ron", "--to", "1", "--out", file.as_str()],
        vec!["run", "worlds/apartment.ron", "--out", "/proc/stam-no-such/x"],
    ] {
        let out = stam(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(args[args.len() - 1]), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}: results printed before the error");
    }
}

/// A reader that closes the pipe early (`stam play --json | head -1`) ends the program quietly.
#[test]
fn a_closed_pipe_ends_play_quietly() {
    use std::io::Read as _;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_stam"))
        .args(["play", "worlds/office-day.ron", "--json", "--rate", "20"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    let mut first = [0u8; 64];
    let mut stdout = child.stdout.take().expect("stdout");
    stdout.read_exact(&mut first).expect("a first line");
    drop(stdout);
    let out = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status.code());
    assert!(!err.contains("error"), "{err}");
}

#[test]
fn robot_info_prints_the_footprint_and_refuses_meshes_only() {
    let dir = scratch("robot");
    let urdf = write(
        &dir,
        "r.urdf",
        r#"<robot name="r"><link name="base_link"><collision><geometry><box size="0.8 0.5 0.3"/></geometry></collision></link></robot>"#,
    );
    let out = stam(&["robot", "info", &urdf, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["footprint"].as_array().map(Vec::len), Some(4));
    assert!((v["inscribed_radius"].as_f64().expect("r") - 0.25).abs() < 1e-12);
    assert!((v["circumscribed_radius"].as_f64().expect("r") - 0.4f64.hypot(0.25)).abs() < 1e-12);
    assert_eq!(v["links"][0], "base_link");
    let mesh = write(
        &dir,
        "m.urdf",
        r#"<robot name="m"><link name="base_link"><collision><geometry><mesh filename="package://m/base.dae"/></geometry></collision></link></robot>"#,
    );
    let out = stam(&["robot", "info", &mesh]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("m.urdf") && err.contains("package://m/base.dae") && err.contains("base_link"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `stam run --bag` writes an MCAP file as rosbag2 records it; read back with the mcap crate,
/// its composed A_E decodes to the run's own map (0–100).
#[test]
fn run_writes_a_ros2_bag_that_reads_back() {
    let dir = scratch("bag");
    let bag = dir.join("office.mcap");
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let world = root.join("worlds/office.ron");
    let out = stam(&["run", world.to_str().expect("utf8"), "--bag", bag.to_str().expect("utf8")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&bag).expect("bag");
    let grids = stam::formats::bag::read_grids(&bytes, "/stam/follow_visitor/composed").expect("decodes");
    assert_eq!(grids.len(), 1);
    let g = &grids[0];
    let w = stam::world::load(&world).expect("world");
    let o = w.tick(0).expect("tick");
    assert_eq!((g.info.width, g.info.height), (100, 60));
    assert_eq!(g.header.frame_id, "map");
    assert_eq!(g.data.len(), o.composed.len());
    for (d, v) in g.data.iter().zip(o.composed.iter()) {
        assert_eq!(*d, (v.clamp(0.0, 1.0) * 100.0).round() as i8);
    }
    // The profile and encodings rosbag2 uses.
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("a summary");
    let topics: Vec<_> =
        summary.channels.values().map(|c| (c.topic.clone(), c.message_encoding.clone())).collect();
    assert!(topics.iter().all(|(_, e)| e == "cdr"));
    assert!(topics.iter().any(|(t, _)| t == "/stam/follow_visitor/path"));
    assert!(summary.schemas.values().all(|s| s.encoding == "ros2msg"));
    // A world whose first space is not a grid is refused, and no file is left behind.
    let hospital = root.join("worlds/hospital.ron");
    let refused = dir.join("h.mcap");
    let out = stam(&["run", hospital.to_str().expect("utf8"), "--bag", refused.to_str().expect("utf8")]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!refused.exists());
    std::fs::remove_dir_all(&dir).ok();
}
