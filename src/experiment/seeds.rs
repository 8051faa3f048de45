//! The following experiment over several seeds: does the error fall from 1 to n
//! demonstrations in most of them, and by how much on average.

use super::following::{Method, Report};
use super::stats::mean_std;
use serde::Serialize;

/// One method's distance errors over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeedSummary {
    /// The method.
    pub method: Method,
    /// Per n = 1..=demos: the mean over the seeds of each seed's mean distance error, metres.
    pub distance_error_mean: Vec<f64>,
    /// Per n: the sample standard deviation over the seeds, metres.
    pub distance_error_std: Vec<f64>,
    /// Per n: the same for the orientation error, radians.
    pub orientation_error_mean: Vec<f64>,
    /// Seeds whose distance error at the largest n is below the one at n = 1 by more than
    /// rounding (a relative 1e-9: a method that does not learn, on a test set that does not
    /// change, is never counted).
    pub falling: usize,
    /// Seeds.
    pub seeds: usize,
}

/// The summary of `reports` (one per seed, of the same setup), one entry per method in the
/// first report's order. A method missing from a report counts as not falling there.
pub fn summarise_seeds(reports: &[Report]) -> Vec<SeedSummary> {
    let Some(first) = reports.first() else { return Vec::new() };
    let methods: Vec<Method> =
        first.by_demos.first().map(|b| b.methods.iter().map(|m| m.method).collect()).unwrap_or_default();
    let demos = first.by_demos.len();
    methods
        .into_iter()
        .map(|method| {
            let at = |r: &Report, n: usize| {
                r.by_demos.get(n).and_then(|b| b.methods.iter().find(|m| m.method == method)).cloned()
            };
            let per_n = |f: fn(&super::following::MethodResult) -> f64| -> Vec<(f64, f64)> {
                (0..demos)
                    .map(|n| {
                        mean_std(&reports.iter().filter_map(|r| at(r, n)).map(|m| f(&m)).collect::<Vec<_>>())
                    })
                    .collect()
            };
            let d = per_n(|m| m.distance_error_mean);
            let o = per_n(|m| m.orientation_error_mean);
            let falling = reports
                .iter()
                .filter(|r| match (at(r, 0), at(r, demos.saturating_sub(1))) {
                    (Some(a), Some(b)) => {
                        demos > 1 && b.distance_error_mean < a.distance_error_mean * (1.0 - 1e-9)
                    }
                    _ => false,
                })
                .count();
            SeedSummary {
                method,
                distance_error_mean: d.iter().map(|v| v.0).collect(),
                distance_error_std: d.iter().map(|v| v.1).collect(),
                orientation_error_mean: o.iter().map(|v| v.0).collect(),
                falling,
                seeds: reports.len(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::following::{ByDemos, MethodResult};
    use super::*;

    fn report(errors: &[f64]) -> Report {
        let by_demos = errors
            .iter()
            .enumerate()
            .map(|(i, &e)| ByDemos {
                demos: i + 1,
                train_samples: 10,
                test_samples: 5,
                methods: vec![MethodResult {
                    method: Method::Constant,
                    distance_error_mean: e,
                    distance_error_std: 0.0,
                    orientation_error_mean: 0.1,
                    orientation_error_std: 0.0,
                    distance_error_sample_std: 0.0,
                    orientation_error_sample_std: 0.0,
                    components_mean: None,
                    no_goal: 0,
                }],
            })
            .collect();
        Report { by_demos, target_frame_models: Vec::new(), demo_mean_distance: Vec::new() }
    }

    #[test]
    fn seeds_count_where_the_error_falls() {
        // The last seed's error is the same at n = 3 as at n = 1 but for rounding.
        let s = summarise_seeds(&[
            report(&[0.6, 0.5, 0.4]),
            report(&[0.5, 0.6, 0.55]),
            report(&[0.7, 0.7, 0.6]),
            report(&[0.3, 0.3, 0.3 - 1e-15]),
        ]);
        assert_eq!(s.len(), 1);
        assert_eq!((s[0].falling, s[0].seeds), (2, 4));
        assert!((s[0].distance_error_mean[0] - 0.525).abs() < 1e-12);
        assert!(summarise_seeds(&[]).is_empty());
    }
}
