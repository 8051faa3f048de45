//! The learning side against scikit-learn 1.9.1 and gmr 2.0.3 (`../shared/reference`, see its
//! README). Tolerances: scoring with the stored parameters 1e-9 relative; fitted mean
//! log-likelihood no lower than scikit-learn's best of 5 starts minus 1e-3 (EM finds local
//! optima, so fits are compared on what they reach); gmr's conditionals 1e-10; the grid checksum
//! and spots 1e-9 relative.

use serde_json::Value;
use stam::learn::{FitOptions, Gmm, GridSpec, read_csv, select_by_bic};

fn reference(name: &str) -> Value {
    let p = crate::shared_reference().join(name);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).expect("reference JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn vec1(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(f).collect()
}

/// Flattens nested arrays of numbers.
fn flat(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(flat).collect(),
        other => vec![f(other)],
    }
}

fn gmm(v: &Value) -> Gmm {
    let weights = vec1(&v["weights"].clone().or_else_priors(v));
    let means = v["means"].as_array().expect("means").iter().map(vec1).collect();
    let covs = v["covariances"].as_array().expect("covariances").iter().map(flat).collect();
    Gmm::new(weights, means, covs).expect("valid reference mixture")
}

trait OrElse {
    fn or_else_priors(self, v: &Value) -> Value;
}
impl OrElse for Value {
    fn or_else_priors(self, v: &Value) -> Value {
        if self.is_null() { v["priors"].clone() } else { self }
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

fn dataset(name: &str) -> (Value, Vec<f64>, usize) {
    let r = reference("sklearn_gmm.json");
    let ds = r["datasets"]
        .as_array()
        .expect("datasets")
        .iter()
        .find(|d| d["name"] == name)
        .expect("dataset")
        .clone();
    let file = ds["file"].as_str().expect("file").to_string();
    let table = read_csv(&crate::shared_reference().join(file)).expect("csv");
    let d = table.columns.len();
    (ds, table.values, d)
}

#[test]
#[ignore = "reads ../shared/reference"]
fn scoring_with_stored_parameters_matches_sklearn() {
    for name in ["mix2d", "mix6d"] {
        let (ds, x, d) = dataset(name);
        let bm = &ds["best_model"];
        let g = gmm(bm);
        let first5 = &x[..5 * d];
        let ours = g.score_samples(first5).expect("score");
        for (a, b) in ours.iter().zip(vec1(&bm["score_samples_first5"])) {
            assert!(close(*a, b, 1e-9), "{name}: score_samples {a} vs {b}");
        }
        let p = g.predict_proba(first5).expect("proba");
        let want = flat(&bm["predict_proba_first5_sorted_components"]);
        for (a, b) in p.iter().zip(&want) {
            // Tiny responsibilities (1e-51) carry the relative error of a difference of logs.
            assert!(close(*a, *b, 1e-9) || (a - b).abs() < 1e-15, "{name}: predict_proba {a} vs {b}");
        }
    }
}

#[test]
#[ignore = "reads ../shared/reference"]
fn fits_reach_sklearn_best_of_five_and_pick_the_same_k() {
    for name in ["mix2d", "mix6d"] {
        let (ds, x, d) = dataset(name);
        let sel =
            select_by_bic(&x, d, 8, &FitOptions { seed: 7, tol: 1e-4, ..FitOptions::new(1) }).expect("fit");
        for (c, want) in sel.candidates.iter().zip(ds["per_k"].as_array().expect("per_k")) {
            let sk = f(&want["n_init5"]["mean_log_likelihood"]);
            assert!(
                c.mean_log_likelihood >= sk - 1e-3,
                "{name} k={}: mean log-likelihood {} < scikit-learn's {sk} − 1e-3",
                c.k,
                c.mean_log_likelihood
            );
        }
        assert_eq!(sel.chosen_k as u64, ds["bic_best_k_alt_n_init"].as_u64().expect("k"), "{name}: chosen k");
    }
}

#[test]
#[ignore = "reads ../shared/reference"]
fn gmr_small_conditionals_match() {
    let r = reference("sklearn_gmm.json");
    let g = &r["golden_small"];
    for case in ["cond_on_dim1_eq_1", "cond_on_dim0_eq_2", "gmr_predict_identity_covs"] {
        let c = &g[case];
        let joint = gmm(c);
        let inputs: Vec<usize> = c["in_idx"]
            .as_array()
            .expect("in_idx")
            .iter()
            .map(|v| v.as_u64().expect("index") as usize)
            .collect();
        let cond = joint.condition(&inputs, &vec1(&c["x_in"])).expect("condition");
        let check = |ours: &[f64], want: &[f64], what: &str| {
            for (a, b) in ours.iter().zip(want) {
                assert!((a - b).abs() <= 1e-10 * (1.0 + b.abs()), "{case} {what}: {a} vs {b}");
            }
        };
        if !c["component_weights"].is_null() {
            check(cond.weights(), &vec1(&c["component_weights"]), "weights");
            check(&cond.means().concat(), &flat(&c["component_means"]), "means");
            check(&cond.covariances().concat(), &flat(&c["component_covariances"]), "covariances");
        }
        check(&cond.mean(), &vec1(&c["mean"]), "mean");
        check(&cond.covariance(), &flat(&c["covariance"]), "covariance");
    }
    let pred = &g["gmr_predict_identity_covs"];
    let cond = gmm(pred).condition(&[0], &[0.0]).expect("condition");
    assert!((cond.mean()[0] - f(&pred["expected_from_gmr_tests"])).abs() < 1e-8);
    for (k, want) in g["n_free_params_full"]["d=6"].as_object().expect("counts") {
        let k: usize = k.parse().expect("k");
        let m =
            Gmm::new(vec![1.0 / k as f64; k], vec![vec![0.0; 6]; k], vec![identity(6); k]).expect("mixture");
        assert_eq!(m.n_parameters() as u64, want.as_u64().expect("count"));
    }
}

fn identity(d: usize) -> Vec<f64> {
    (0..d * d).map(|t| if t / d == t % d { 1.0 } else { 0.0 }).collect()
}

#[test]
#[ignore = "reads ../shared/reference"]
fn conditional_over_the_1000_by_1000_grid_matches_gmr() {
    let r = reference("gmr_grid_k8.json");
    let joint = gmm(&r["joint"]);
    let inputs: Vec<usize> = r["condition"]["input_indices"]
        .as_array()
        .expect("indices")
        .iter()
        .map(|v| v.as_u64().expect("i") as usize)
        .collect();
    let cond = joint.condition(&inputs, &vec1(&r["condition"]["input_value"])).expect("condition");
    let want = gmm(&r["conditional"]);
    for (a, b) in cond.weights().iter().zip(want.weights()) {
        assert!(close(*a, *b, 1e-9) || (a - b).abs() < 1e-300, "weight {a} vs {b}");
    }
    let g = &r["grid"];
    let side = g["side"].as_u64().expect("side") as usize;
    let spec = GridSpec {
        x_min: f(&g["x_min"]),
        y_min: f(&g["y_min"]),
        cell: f(&g["cell_size_m"]),
        cols: side,
        rows: side,
    };
    let mut out = vec![0.0; side * side];
    cond.density_grid(&spec, &mut out).expect("grid");
    let sum: f64 = out.iter().sum();
    assert!(close(sum, f(&r["checksum"]), 1e-9), "checksum {sum} vs {}", f(&r["checksum"]));
    for s in r["spots"].as_array().expect("spots") {
        let i = s["index"].as_u64().expect("index") as usize;
        assert!(close(out[i], f(&s["density"]), 1e-9), "spot {i}: {} vs {}", out[i], f(&s["density"]));
    }
}
