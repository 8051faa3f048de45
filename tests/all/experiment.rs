//! `stam simulate` and `stam experiment following` through the binary: the files they write,
//! the JSON fields, and bad arguments (exit code 2, a message, no panic).

use std::path::PathBuf;
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stam")).args(args).current_dir(root()).output().expect("runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("stam-exp-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn simulated_demonstrations_are_learnable() {
    let dir = scratch("sim");
    let csv = dir.join("demo.csv");
    let csv_s = csv.display().to_string();
    let out = stam(&["simulate", "worlds/office.ron", "--steps", "1500", "--seed", "3", "--out", &csv_s]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).expect("csv written");
    assert_eq!(text.lines().count(), 1501, "a header and one row per step");
    // The expert keeps following in the office's 1 m doors: its mean distance stays in a
    // following range (it used to wedge in door frames and fall 8 m behind).
    let said = String::from_utf8_lossy(&out.stdout);
    let mean: f64 = said
        .split("mean following distance ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .expect("mean distance reported");
    assert!((1.0..3.0).contains(&mean), "mean following distance {mean} m");
    let lib = dir.join("lib.ron").display().to_string();
    let out = stam(&["learn", "fit", &csv_s, "--frame", "target", "--k-max", "3", "--out", &lib]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

/// `stam simulate` writes the target's context features beside the poses, `stam learn fit
/// --features` fits a signature over them and names them in the library's RON, and a bad
/// name, a missing column or a constant feature exits 2 naming the file and the feature.
#[test]
fn context_features_are_fitted_by_name_and_bad_ones_are_refused() {
    let dir = scratch("features");
    let csv = dir.join("demo.csv");
    let csv_s = csv.display().to_string();
    let out = stam(&[
        "simulate",
        "worlds/apartment.ron",
        "--steps",
        "800",
        "--seed",
        "2",
        "--expert",
        "situational",
        "--out",
        &csv_s,
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).expect("csv written");
    let header = text.lines().next().unwrap_or_default();
    assert!(
        header.ends_with(
            ",speed,clearance,width,trail_2s,trail_4s,trail_6s,from_2s_x,from_2s_y,from_4s_x,from_4s_y"
        ),
        "{header}"
    );
    let lib = dir.join("lib.ron");
    let lib_s = lib.display().to_string();
    let fit = |data: &str, features: &str, frame: &str| {
        stam(&[
            "learn",
            "fit",
            data,
            "--frame",
            frame,
            "--features",
            features,
            "--k-max",
            "2",
            "--n-init",
            "1",
            "--out",
            &lib_s,
        ])
    };
    let out = fit(&csv_s, "speed,trail_4s", "polar");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ron: String = std::fs::read_to_string(&lib).expect("library written").split_whitespace().collect();
    assert!(ron.contains("frame:Some(Polar)") && ron.contains("context:[speed,trail_4s"), "{ron}");
    // A CSV without the column, and one where the feature never changes.
    let without = dir.join("poses.csv");
    let cut: String =
        text.lines().map(|l| l.split(',').take(7).collect::<Vec<_>>().join(",") + "\n").collect();
    std::fs::write(&without, cut).expect("write");
    let constant = dir.join("constant.csv");
    let mut lines = text.lines();
    let mut flat = format!(
        "{},speed\n",
        lines.next().unwrap_or_default().split(',').take(7).collect::<Vec<_>>().join(",")
    );
    for l in lines {
        flat += &format!("{},0.5\n", l.split(',').take(7).collect::<Vec<_>>().join(","));
    }
    std::fs::write(&constant, flat).expect("write");
    let (without_s, constant_s) = (without.display().to_string(), constant.display().to_string());
    for (data, features, frame, says) in [
        (&csv_s, "speed,depth", "polar", vec!["`depth`", "trail_6s"]),
        (&without_s, "speed", "polar", vec!["poses.csv", "'speed'"]),
        (&constant_s, "speed", "target", vec!["constant.csv", "`speed`", "zero variance"]),
        (&csv_s, "speed", "absolute", vec!["--frame target or --frame polar"]),
    ] {
        let out = fit(data, features, frame);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{features} on {data}: {err}");
        assert!(says.iter().all(|s| err.contains(s)) && !err.contains("panicked"), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_small_experiment_writes_its_table_figures_and_data() {
    let dir = scratch("small");
    let d = dir.display().to_string();
    let args =
        ["experiment", "following", "--runs", "2", "--demos", "2", "--steps", "700", "--max-test", "60"];
    let out = stam(&[&args[..], &["--json", "--out", &d]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let by = v["by_demos"].as_array().expect("by_demos");
    assert_eq!(by.len(), 2);
    for (i, b) in by.iter().enumerate() {
        assert_eq!(b["demos"], i + 1);
        for f in
            ["distance_error_mean", "distance_error_std", "orientation_error_mean", "orientation_error_std"]
        {
            let x = b[f].as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x >= 0.0, "{f} = {}", b[f]);
        }
        assert!(b["orientation_error_mean"].as_f64().is_some_and(|o| o < std::f64::consts::FRAC_PI_2));
        let methods: Vec<&str> =
            b["methods"].as_array().expect("methods").iter().filter_map(|m| m["method"].as_str()).collect();
        assert_eq!(
            methods,
            [
                "constant",
                "oracle_constant",
                "designed",
                "learned_target",
                "learned_context",
                "learned_absolute"
            ]
        );
    }
    for f in ["fig3-density.png", "fig4-errors.png", "results.json", "demo-1.csv", "demo-2.csv"] {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_default();
        assert!(bytes.len() > 100, "{f} written");
    }
    let saved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("results.json")).expect("results")).expect("json");
    assert_eq!(saved["by_demos"], v["by_demos"], "results.json holds what was printed");
    // The text table names every method.
    let out = stam(&args);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("learned, absolute (paper)") && text.contains("designed"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A small held-out experiment (2 demonstrations, 2 runs, JSON) with `more` arguments.
fn held_out<'a>(more: &[&'a str]) -> Vec<&'a str> {
    let base = ["experiment", "following", "--runs", "2", "--demos", "2", "--held-out", "--json"];
    [&base[..], more].concat()
}

/// `--seeds N` runs the experiment for N seeds and summarises them: per method, one mean and
/// one spread per n, and a count of the seeds whose error falls.
#[test]
fn several_seeds_are_summarised() {
    let out = stam(&held_out(&["--steps", "400", "--max-test", "40", "--seeds", "3"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["seeds"]["count"], 3);
    let methods = v["seeds"]["methods"].as_array().expect("methods");
    assert_eq!(methods.len(), 6);
    for m in methods {
        let means = m["distance_error_mean"].as_array().expect("means");
        assert_eq!(means.len(), 2);
        assert!(means.iter().all(|x| x.as_f64().is_some_and(|x| x.is_finite() && x >= 0.0)), "{m}");
        let falling = m["falling"].as_u64().expect("falling");
        assert!(falling <= 3, "{m}");
        assert!(m["distance_error_std"][0].as_f64().is_some_and(|s| s >= 0.0), "{m}");
    }
    // The first seed's table is the one printed beside the summary.
    assert_eq!(v["setup"]["seed"], 0);
    assert_eq!(v["by_demos"].as_array().map(Vec::len), Some(2));
}

#[test]
fn bad_experiment_arguments_exit_2() {
    for (args, says) in [
        (&["--runs", "0"][..], "runs must be at least 1"),
        (&["--demos", "0"][..], "demos must be at least 1"),
        (&["--d-min", "2.5", "--d-max", "2.0"][..], "d_max"),
        (&["--world", "worlds/hospital.ron"][..], "needs a world with a grid space"),
        (&["--world", "no/such/world.ron"][..], "no/such/world.ron"),
        (&["--lambda", "1.5"][..], "λ"),
        (&["--steps", "50"][..], "too few"),
        (&["--block-seconds=-1"][..], "block_seconds"),
        (&["--seeds", "0"][..], "--seeds"),
        (&["--features", "speed,depth"][..], "`depth`"),
        (&["--features", ""][..], "at least one context feature"),
        (&["--expert", "lazy"][..], "lazy"),
        (&["--k-max", "0"][..], "k_max must be at least 1"),
        (&["--k-max", "90"][..], "train 90 components"),
    ] {
        let out = stam(&[&["experiment", "following"][..], args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_held_out_demonstration_tests_every_n() {
    let out = stam(&held_out(&["--steps", "600", "--max-test", "50"]));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["setup"]["test"], "held-out demonstration 3");
    assert_eq!(v["demo_mean_distance"].as_array().map(Vec::len), Some(3));
    for b in v["by_demos"].as_array().expect("by_demos") {
        assert_eq!(b["test_samples"], 50);
    }
}
