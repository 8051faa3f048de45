//! Choosing the number of components by BIC (paper: "a set of candidate GMMs has been computed
//! with up to 8 components; the number of components has then been selected to minimize the
//! Bayesian Information Criterion").

use super::LearnError;
use super::columns::Columns;
use super::gmm::{FitOptions, FitReport, Gmm, check_data};
use rayon::prelude::*;
use serde::Serialize;

/// One candidate mixture's scores.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    /// Components.
    pub k: usize,
    /// BIC = −2 ln L + p ln n.
    pub bic: f64,
    /// AIC = −2 ln L + 2p.
    pub aic: f64,
    /// Mean ln p(x) per sample.
    pub mean_log_likelihood: f64,
    /// EM iterations of the kept start.
    pub iterations: usize,
    /// Whether the kept start converged.
    pub converged: bool,
}

/// Every candidate, the chosen k and its mixture.
#[derive(Debug, Clone)]
pub struct Selection {
    /// One per k, in increasing k.
    pub candidates: Vec<Candidate>,
    /// The k of lowest BIC.
    pub chosen_k: usize,
    /// The chosen mixture.
    pub model: Gmm,
}

/// Fits k = 1..=k_max (each with `base.n_init` restarts, `base.k` ignored) and picks the k of
/// lowest BIC. Every (k, restart) pair is fitted in parallel with its own seed, so the result
/// does not depend on the number of threads.
///
/// Two more starts per k, refined by EM, beside the k-means ones (the moves of split-and-merge
/// EM, Ueda et al. 2000):
/// - a split start for each k ≥ 2: the best (k−1)-component fit with its widest component cut
///   in two along its principal axis ([`split_largest`]), all k in parallel;
/// - a merge start for each k below k_max, from k_max − 1 down: the best (k+1)-component fit
///   with its two closest components merged (the pair of least Runnalls KL bound,
///   moment-preserving).
///
/// The k-means starts find the same basin again and again when the data has more clusters than
/// components; a split start adds a component where the fit below was stretched thinnest, and a
/// merge start keeps the clusters and gives up the pair that costs least. The kept fit per k is
/// the start with the best lower bound, as with restarts.
pub fn select_by_bic(x: &[f64], d: usize, k_max: usize, base: &FitOptions) -> Result<Selection, LearnError> {
    let n = check_data(x, d)?;
    if k_max == 0 {
        return Err(LearnError::BadParameter { what: "k_max".into(), expected: "at least 1", value: 0.0 });
    }
    if n < k_max {
        return Err(LearnError::TooFewSamples { n, k: k_max });
    }
    let starts = if base.warm_start.is_some() { 1 } else { base.n_init.max(1) };
    let cols = Columns::new(x, d);
    let jobs: Vec<(usize, usize)> = (1..=k_max).flat_map(|k| (0..starts).map(move |s| (k, s))).collect();
    let fits: Vec<Result<(usize, Gmm, FitReport), LearnError>> = jobs
        .par_iter()
        .map(|&(k, s)| {
            let opts = FitOptions {
                k,
                n_init: 1,
                seed: super::gmm::start_seed(base.seed, k, s as u64),
                warm_start: base.warm_start.clone().filter(|w| w.k() == k),
                ..base.clone()
            };
            Gmm::fit_columns(x, &cols, &opts).map(|(g, r)| (k, g, r))
        })
        .collect();
    let mut best: Vec<Option<(Gmm, FitReport)>> = vec![None; k_max + 1];
    for f in fits {
        let (k, g, r) = f?;
        keep_better(&mut best[k], g, r);
    }
    // Upward starts, every k at once: the best (k − 1)-component fit with one component split.
    let splits: Vec<(usize, Gmm)> = (2..=k_max)
        .filter_map(|k| best[k - 1].as_ref().and_then(|(g, _)| split_largest(g)).map(|g| (k, g)))
        .collect();
    let refined: Vec<Result<(usize, Gmm, FitReport), LearnError>> = splits
        .into_par_iter()
        .map(|(k, w)| {
            let opts = FitOptions { k, n_init: 1, warm_start: Some(w), ..base.clone() };
            Gmm::fit_columns(x, &cols, &opts).map(|(g, r)| (k, g, r))
        })
        .collect();
    for f in refined {
        let (k, g, r) = f?;
        keep_better(&mut best[k], g, r);
    }
    // Downward pass: k_max − 1 … 1, each seeded by merging the best fit of k + 1.
    for k in (1..k_max).rev() {
        let Some(merged) = best[k + 1].as_ref().and_then(|(g, _)| merge_closest(g)) else { continue };
        let opts = FitOptions { k, n_init: 1, warm_start: Some(merged), ..base.clone() };
        let (g, r) = Gmm::fit_columns(x, &cols, &opts)?;
        keep_better(&mut best[k], g, r);
    }
    let mut candidates = Vec::new();
    let mut chosen: Option<(f64, usize, Gmm)> = None;
    for (k, b) in best.into_iter().enumerate().skip(1) {
        let Some((g, r)) = b else { continue };
        let mean_log_likelihood = g.mean_log_likelihood(&cols);
        let (bic, aic) = g.criteria(mean_log_likelihood, n);
        let c =
            Candidate { k, bic, aic, mean_log_likelihood, iterations: r.iterations, converged: r.converged };
        if chosen.as_ref().is_none_or(|(b, _, _)| c.bic < *b) {
            chosen = Some((c.bic, k, g));
        }
        candidates.push(c);
    }
    let (_, chosen_k, model) = chosen.ok_or(LearnError::BadParameter {
        what: "k_max".into(),
        expected: "at least 1",
        value: 0.0,
    })?;
    Ok(Selection { candidates, chosen_k, model })
}

/// ln |Σ| of a d × d covariance (row-major) from its Cholesky factor; `None` if it does not
/// factorise.
fn log_det(cov: &[f64], d: usize) -> Option<f64> {
    let ch = nalgebra::DMatrix::from_row_slice(d, d, cov).cholesky()?;
    let l = ch.l();
    Some(2.0 * (0..d).map(|r| l[(r, r)].ln()).sum::<f64>())
}

/// Keeps the fit `(g, r)` in `slot` if its final lower bound beats the one kept there.
fn keep_better(slot: &mut Option<(Gmm, FitReport)>, g: Gmm, r: FitReport) {
    if slot.as_ref().is_none_or(|b| r.lower_bound > b.1.lower_bound) {
        *slot = Some((g, r));
    }
}

/// The mixture with its pair of components of least Runnalls bound
/// B(i, j) = ½[(w_i + w_j) ln|Σ_ij| − w_i ln|Σ_i| − w_j ln|Σ_j|] merged by moment matching
/// (Runnalls 2007); `None` for a single component.
fn merge_closest(g: &Gmm) -> Option<Gmm> {
    let (k, d) = (g.k(), g.dim());
    if k < 2 {
        return None;
    }
    let logdet = |c: &[f64]| log_det(c, d);
    let merge = |i: usize, j: usize| {
        let (wi, wj) = (g.weights()[i], g.weights()[j]);
        let w = wi + wj;
        let (mi, mj) = (&g.means()[i], &g.means()[j]);
        let mean: Vec<f64> = (0..d).map(|a| (wi * mi[a] + wj * mj[a]) / w).collect();
        let cov: Vec<f64> = (0..d * d)
            .map(|t| {
                let (a, b) = (t / d, t % d);
                (wi * (g.covariances()[i][t] + (mi[a] - mean[a]) * (mi[b] - mean[b]))
                    + wj * (g.covariances()[j][t] + (mj[a] - mean[a]) * (mj[b] - mean[b])))
                    / w
            })
            .collect();
        (w, mean, cov)
    };
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..k {
        for j in i + 1..k {
            let (w, _, cov) = merge(i, j);
            let (Some(lm), Some(li), Some(lj)) =
                (logdet(&cov), logdet(&g.covariances()[i]), logdet(&g.covariances()[j]))
            else {
                continue;
            };
            let b = 0.5 * (w * lm - g.weights()[i] * li - g.weights()[j] * lj);
            if best.is_none_or(|(bb, _, _)| b < bb) {
                best = Some((b, i, j));
            }
        }
    }
    let (_, i, j) = best?;
    let (w, mean, cov) = merge(i, j);
    let mut weights = Vec::new();
    let mut means = Vec::new();
    let mut covs = Vec::new();
    for c in (0..k).filter(|&c| c != i && c != j) {
        weights.push(g.weights()[c]);
        means.push(g.means()[c].clone());
        covs.push(g.covariances()[c].clone());
    }
    weights.push(w);
    means.push(mean);
    covs.push(cov);
    Gmm::new(weights, means, covs).ok()
}

/// The mixture with one more component: the component c of largest π_c·|Σ_c|^½ (the most
/// probability mass over the most volume, where one Gaussian most likely covers two clusters)
/// split in two along its principal axis v of eigenvalue λ: means μ_c ± ½√λ v, covariances
/// Σ_c − ¼λ v vᵀ, weights π_c / 2, so that the pair keeps the parent's mean and covariance.
/// `None` if no covariance factorises.
fn split_largest(g: &Gmm) -> Option<Gmm> {
    let (k, d) = (g.k(), g.dim());
    let mut pick: Option<(f64, usize)> = None;
    for c in 0..k {
        let Some(ld) = log_det(&g.covariances()[c], d) else { continue };
        let score = g.weights()[c].ln() + 0.5 * ld;
        if pick.is_none_or(|(b, _)| score > b) {
            pick = Some((score, c));
        }
    }
    let (_, c) = pick?;
    let sym = nalgebra::DMatrix::from_row_slice(d, d, &g.covariances()[c]);
    let eig = sym.symmetric_eigen();
    let top = (0..d).max_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]))?;
    let lambda = eig.eigenvalues[top].max(0.0);
    let v = eig.eigenvectors.column(top);
    let step = 0.5 * lambda.sqrt();
    let cov: Vec<f64> =
        (0..d * d).map(|t| g.covariances()[c][t] - 0.25 * lambda * v[t / d] * v[t % d]).collect();
    let mut weights = g.weights().to_vec();
    let mut means = g.means().to_vec();
    let mut covs = g.covariances().to_vec();
    weights[c] *= 0.5;
    weights.push(weights[c]);
    let mu = means[c].clone();
    means[c] = (0..d).map(|a| mu[a] + step * v[a]).collect();
    means.push((0..d).map(|a| mu[a] - step * v[a]).collect());
    covs[c] = cov.clone();
    covs.push(cov);
    Gmm::new(weights, means, covs).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_true_number_of_blobs() {
        let truth = Gmm::new(
            vec![0.3, 0.3, 0.4],
            vec![vec![0.0, 0.0], vec![8.0, 0.0], vec![0.0, 8.0]],
            vec![vec![1.0, 0.0, 0.0, 1.0]; 3],
        )
        .unwrap();
        let x = truth.sample(900, 5);
        let sel = select_by_bic(&x, 2, 5, &FitOptions { n_init: 2, ..FitOptions::new(1) }).unwrap();
        assert_eq!(sel.chosen_k, 3);
        assert_eq!(sel.candidates.len(), 5);
        assert!(sel.candidates.windows(2).all(|w| w[0].k + 1 == w[1].k));
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let truth = Gmm::new(
            vec![0.5, 0.5],
            vec![vec![0.0, 0.0], vec![5.0, 1.0]],
            vec![vec![1.0, 0.2, 0.2, 1.0], vec![0.5, 0.0, 0.0, 2.0]],
        )
        .unwrap();
        let x = truth.sample(300, 9);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| select_by_bic(&x, 2, 4, &FitOptions { seed: 3, ..FitOptions::new(1) }).unwrap())
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.candidates, two.candidates);
        assert_eq!(one.model, two.model);
    }

    #[test]
    fn splitting_keeps_the_moments_of_the_widest_component() {
        let g = Gmm::new(
            vec![0.5, 0.5],
            vec![vec![0.0, 0.0], vec![10.0, 0.0]],
            vec![vec![0.1, 0.0, 0.0, 0.1], vec![4.0, 1.0, 1.0, 1.0]],
        )
        .unwrap();
        let s = split_largest(&g).unwrap();
        assert_eq!(s.k(), 3);
        // The narrow component is untouched; the wide one became components 1 and 2.
        assert_eq!(s.means()[0], g.means()[0]);
        assert_eq!(s.covariances()[0], g.covariances()[0]);
        let (w1, w2) = (s.weights()[1], s.weights()[2]);
        assert!((w1 - 0.25).abs() < 1e-15 && (w2 - 0.25).abs() < 1e-15);
        let (m1, m2) = (&s.means()[1], &s.means()[2]);
        for a in 0..2 {
            assert!(((m1[a] + m2[a]) / 2.0 - g.means()[1][a]).abs() < 1e-12);
        }
        // The pair's covariance: the halves' own plus the spread of their means.
        for t in 0..4 {
            let (a, b) = (t / 2, t % 2);
            let mu = &g.means()[1];
            let pair = 0.5 * (s.covariances()[1][t] + (m1[a] - mu[a]) * (m1[b] - mu[b]))
                + 0.5 * (s.covariances()[2][t] + (m2[a] - mu[a]) * (m2[b] - mu[b]));
            assert!((pair - g.covariances()[1][t]).abs() < 1e-12, "entry {t}: {pair}");
        }
        // The cut runs along the principal axis, here mostly x.
        assert!((m1[0] - m2[0]).abs() > 3.0 * (m1[1] - m2[1]).abs());
    }

    #[test]
    fn merging_keeps_the_far_cluster() {
        let g = Gmm::new(
            vec![0.3, 0.3, 0.4],
            vec![vec![0.0], vec![1.0], vec![20.0]],
            vec![vec![0.5], vec![0.5], vec![0.5]],
        )
        .unwrap();
        let m = merge_closest(&g).unwrap();
        assert_eq!(m.k(), 2);
        assert!(m.means().iter().any(|mu| (mu[0] - 20.0).abs() < 1e-12));
        assert!(m.means().iter().any(|mu| (mu[0] - 0.5).abs() < 1e-12));
        assert!((m.weights().iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}
