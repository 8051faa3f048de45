//! Temporal models: the L-CAS door benchmark (shared data) and the `stam temporal` commands.

use crate::shared_data;
use stam::temporal::{HeldOut, Order, PeriodGrid, TemporalModel, evaluate, read_column, read_observations};
use std::process::Command;

/// Mean MSE over test weeks 1–9 measured by a float64 reference implementation of the protocol
/// (issue 11): static mean, 24-bin histogram, FreMEn orders 1..=5.
const REFERENCE: [(&str, f64); 7] = [
    ("static", 0.08251),
    ("histogram", 0.07249),
    ("order 1", 0.07505),
    ("order 2", 0.07167),
    ("order 3", 0.06883),
    ("order 4", 0.06812),
    ("order 5", 0.06818),
];

#[test]
#[ignore = "reads ../shared/data/temporal"]
fn door_benchmark_matches_the_reference_protocol() {
    let d = shared_data().join("temporal/greg_door_2016_min");
    let obs = read_observations(&d.join("training_data.txt")).expect("training data");
    let obs = &obs[stam::temporal::SINGLE_AREA];
    assert_eq!(obs.len(), 96_480);
    let model = TemporalModel::fit(PeriodGrid::default(), Order::Auto, obs).expect("fit");
    let sets: Vec<HeldOut> = (1..=9)
        .map(|k| HeldOut {
            name: format!("week {k}"),
            times: read_column(&d.join(format!("test_times_{k}.txt")), "time").expect("times"),
            states: read_column(&d.join(format!("test_data_{k}.txt")), "state").expect("states"),
        })
        .collect();
    let e = evaluate(&model, &sets);
    let ours = [
        e.static_mean.mse,
        e.histogram.mse,
        e.orders[1].mse,
        e.orders[2].mse,
        e.orders[3].mse,
        e.orders[4].mse,
        e.orders[5].mse,
    ];
    // The reference values are printed to 5 decimals: agree within half a unit of the last.
    for ((what, want), got) in REFERENCE.iter().zip(ours) {
        assert!((got - want).abs() <= 0.5e-5 + 1e-12, "{what}: {got} vs {want}");
    }
    let periods: Vec<f64> = e.strongest_periods_h.iter().map(|h| h.round()).collect();
    assert_eq!(periods, vec![24.0, 168.0, 6.0, 84.0, 21.0]);
    // Order 4 beats both baselines; the automatic choice (validation tail, no test data)
    // picks an order that does too.
    assert!(e.orders[4].mse < e.histogram.mse && e.orders[4].mse < e.static_mean.mse);
    assert!(e.fremen.mse < e.histogram.mse, "auto order {}: {}", e.order, e.fremen.mse);
    // Ranking: FreMEn orders states better than the histogram, which the MSE hides.
    assert!(e.orders[4].auc.expect("auc") > e.histogram.auc.expect("auc"));
}

fn stam(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stam")).args(args).output().expect("runs")
}

#[test]
fn temporal_commands_fit_predict_and_refuse_bad_files() {
    let dir = std::env::temp_dir().join(format!("stam-temporal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    // Open from 09:00 to 12:00 every day, for two weeks, one sample per 10 minutes.
    let mut text = String::new();
    for i in 0..(14 * 144) {
        let t = i * 600;
        let open = (9 * 3600..12 * 3600).contains(&(t % 86_400));
        text += &format!("{t},{}\n", u8::from(open));
    }
    let obs = dir.join("door.txt");
    std::fs::write(&obs, &text).expect("write");
    let model = dir.join("door.ron");
    let (o, m) = (obs.to_str().expect("utf8"), model.to_str().expect("utf8"));
    let out = stam(&["temporal", "fit", o, "--order", "3", "--out", m, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["models"][0]["order"], 3);
    assert!((v["models"][0]["strongest"][0]["period_h"].as_f64().expect("period") - 24.0).abs() < 1e-9);
    let out = stam(&["temporal", "predict", m, "--from", "0", "--to", "86400", "--step", "3600", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let p = |h: usize| rows[h]["p"]["state"].as_f64().expect("p");
    assert_eq!(rows.as_array().expect("rows").len(), 25);
    assert!(p(10) > 0.5 && p(3) < 0.2, "10:00 {} vs 03:00 {}", p(10), p(3));
    // Evaluate on the training fortnight itself, written as columns.
    let (times, states): (Vec<_>, Vec<_>) = text
        .lines()
        .map(|l| l.split_once(',').expect("two fields"))
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .unzip();
    std::fs::write(dir.join("t.txt"), times.join("\n")).expect("write");
    std::fs::write(dir.join("s.txt"), states.join("\n")).expect("write");
    let (tf, sf) = (dir.join("t.txt"), dir.join("s.txt"));
    let (tf, sf) = (tf.to_str().expect("utf8"), sf.to_str().expect("utf8"));
    let out = stam(&["temporal", "eval", m, "--times", tf, "--states", sf, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let e: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    for key in ["mse", "rmse", "auc"] {
        assert!(e["fremen"][key].is_number() && e["histogram"][key].is_number(), "{key}");
    }
    assert!(e["fremen"]["mse"].as_f64() < e["static_mean"]["mse"].as_f64());
    // Bad files exit 2 and name the file and line.
    for (name, body, needle) in [
        ("nonnumeric.txt", "0 0\n60 open\n", ":2:"),
        ("backwards.txt", "60 0\n0 1\n", ":2:"),
        ("range.txt", "0 0\n60 2\n", ":2:"),
        ("empty.txt", "\n", "no observation"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, body).expect("write");
        let out = stam(&["temporal", "fit", p.to_str().expect("utf8"), "--out", m]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Work without bounds and numbers no observation can use are refused at once.
    for (args, needle) in [
        (vec!["fit", o, "--periods", "0", "--out", m], "K in 1..=10080"),
        (vec!["fit", o, "--periods", "10000000", "--out", m], "K in 1..=10080"),
        (vec!["fit", o, "--period-max", "1e-320", "--out", m], "longest period must be in"),
        (vec!["fit", o, "--epoch", "1e308", "--out", m], "epoch must be within"),
        (vec!["predict", m, "--from", "0", "--to", "10", "--step", "1e-320"], "at most 10000000"),
        (vec!["predict", m, "--from", "0", "--to", "1e15", "--step", "1"], "within ±1e12 s"),
        (vec!["predict", m, "--at=-1e308"], "within ±1e12 s"),
    ] {
        let mut all = vec!["temporal"];
        all.extend_from_slice(&args);
        let t0 = std::time::Instant::now();
        let out = stam(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(t0.elapsed().as_secs() < 10, "{args:?} took {:?}", t0.elapsed());
    }
    let out = stam(&["temporal", "eval", m, "--times", tf, "--states", o]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[ignore = "reads ../shared/data/temporal"]
fn the_bundled_aruba_presence_models_are_fitted_from_the_casas_data() {
    let d = shared_data().join("temporal/aruba");
    let series = stam::temporal::read_locations(&d.join("location.min"), &d.join("location.names"), 60.0)
        .expect("aruba");
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let bundled = stam::temporal::ModelSet::load(&root.join("worlds/aruba/presence.ron")).expect("bundled");
    assert_eq!(bundled.models.len(), series.len());
    for (room, obs) in &series {
        let m = TemporalModel::fit(PeriodGrid::default(), Order::Auto, obs).expect("fit");
        let b = &bundled.models[room];
        assert_eq!((m.fremen.count, m.fremen.order), (b.fremen.count, b.fremen.order), "{room}");
        for h in 0..48 {
            let t = 112.0 * 86_400.0 + h as f64 * 1800.0;
            assert!((m.predict(t) - b.predict(t)).abs() < 1e-9, "{room} at {t}");
        }
    }
}
