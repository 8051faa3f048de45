//! A Gaussian mixture with full covariances, fitted by EM in log space.
//!
//! Each component keeps the inverse W of the lower Cholesky factor C of its covariance
//! (Σ = C Cᵀ, W = C⁻¹), so log N(x; μ, Σ) = −½ d ln 2π − Σ ln C_ii − ½ ‖W (x − μ)‖²; scikit-learn's
//! `precisions_cholesky_` is Wᵀ ([`Gmm::precision_cholesky`]). EM follows scikit-learn's
//! `GaussianMixture`: k-means labels give the first responsibilities, the M-step adds
//! `reg_covar` to every covariance's diagonal and 10·ε to every component's weight, and EM stops
//! when the mean log-likelihood per sample changes by less than `tol`.
//!
//! The E- and M-steps run on the samples by columns, in AVX2 where the CPU has it (chosen at run
//! time). Every sum keeps one order on every instruction set, so a seed gives the same mixture,
//! bit for bit, whichever version runs.

use super::LearnError;
use super::columns::Columns;
use super::kmeans::kmeans_labels;
use super::vexp;
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The serialised form of a mixture: θ = ⟨π_i, μ_i, Σ_i⟩.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GmmParams {
    /// Weights π_i, summing to 1.
    pub weights: Vec<f64>,
    /// Means μ_i.
    pub means: Vec<Vec<f64>>,
    /// Covariances Σ_i, row-major d × d.
    pub covariances: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq)]
struct Component {
    /// W = C⁻¹, row-major d × d (lower triangular).
    inv_chol: Vec<f64>,
    /// ln π − ½ d ln 2π − Σ ln C_ii.
    log_norm: f64,
    /// C, row-major (lower), for sampling.
    chol: Vec<f64>,
}

/// A fitted (or given) Gaussian mixture in d dimensions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GmmParams", into = "GmmParams")]
pub struct Gmm {
    d: usize,
    params: GmmParams,
    comps: Vec<Component>,
}

impl From<Gmm> for GmmParams {
    fn from(g: Gmm) -> Self {
        g.params
    }
}

impl TryFrom<GmmParams> for Gmm {
    type Error = LearnError;
    fn try_from(p: GmmParams) -> Result<Self, LearnError> {
        Gmm::new(p.weights, p.means, p.covariances)
    }
}

/// How each EM start is initialised (scikit-learn's `init_params`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Init {
    /// k-means++ seeding, then Lloyd iterations; the labels give the first responsibilities
    /// (`"kmeans"`, the default).
    #[default]
    KMeans,
    /// k-means++ seeding only: each sample goes to its nearest seed (`"k-means++"`).
    KMeansPlusPlus,
}

/// How to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Components.
    pub k: usize,
    /// Added to every covariance's diagonal (scikit-learn default 1e-6).
    pub reg_covar: f64,
    /// Convergence threshold on the change of the mean log-likelihood per sample (1e-3).
    pub tol: f64,
    /// Most EM iterations per start (100).
    pub max_iter: usize,
    /// Restarts; the start with the best final lower bound is kept (5).
    pub n_init: usize,
    /// Seed of the k-means initialisation.
    pub seed: u64,
    /// Initialisation of each start.
    pub init: Init,
    /// Start from this mixture instead of k-means (one start), as for updating θ.
    pub warm_start: Option<Gmm>,
}

impl FitOptions {
    /// scikit-learn's defaults with `n_init = 5`, for `k` components.
    pub fn new(k: usize) -> Self {
        Self {
            k,
            reg_covar: 1e-6,
            tol: 1e-3,
            max_iter: 100,
            n_init: 5,
            seed: 0,
            init: Init::KMeans,
            warm_start: None,
        }
    }
    fn validate(&self) -> Result<(), LearnError> {
        let bad = |what: &str, expected, value| {
            Err(LearnError::BadParameter { what: what.into(), expected, value })
        };
        if self.k == 0 {
            return bad("k (components)", "at least 1", 0.0);
        }
        if !(self.reg_covar.is_finite() && self.reg_covar >= 0.0) {
            return bad("reg_covar", "finite and ≥ 0", self.reg_covar);
        }
        if !(self.tol.is_finite() && self.tol >= 0.0) {
            return bad("tol", "finite and ≥ 0", self.tol);
        }
        if self.max_iter == 0 {
            return bad("max_iter", "at least 1", 0.0);
        }
        if self.n_init == 0 {
            return bad("n_init", "at least 1", 0.0);
        }
        Ok(())
    }
}

/// How a fit went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitReport {
    /// Whether EM met `tol` before `max_iter` (in the kept start).
    pub converged: bool,
    /// EM iterations of the kept start.
    pub iterations: usize,
    /// Final lower bound (mean log-likelihood of the last E-step) of the kept start.
    pub lower_bound: f64,
}

const LN_2PI: f64 = 1.8378770664093453;

impl Gmm {
    /// A mixture from its parameters, checked: equal lengths, finite values, weights ≥ 0
    /// summing to 1 (within 1e-6; renormalised), symmetric positive definite covariances.
    pub fn new(
        weights: Vec<f64>,
        means: Vec<Vec<f64>>,
        covariances: Vec<Vec<f64>>,
    ) -> Result<Self, LearnError> {
        let k = weights.len();
        if k == 0 || means.len() != k || covariances.len() != k {
            return Err(LearnError::BadModel(format!(
                "{} weights, {} means and {} covariances: need the same number, at least 1",
                k,
                means.len(),
                covariances.len()
            )));
        }
        let d = means[0].len();
        if d == 0 {
            return Err(LearnError::BadModel("means have dimension 0".into()));
        }
        for (i, (m, c)) in means.iter().zip(&covariances).enumerate() {
            if m.len() != d || c.len() != d * d {
                return Err(LearnError::BadModel(format!(
                    "component {i}: mean of {} and covariance of {} values for d = {d}",
                    m.len(),
                    c.len()
                )));
            }
            if m.iter().chain(c).any(|v| !v.is_finite()) {
                return Err(LearnError::BadModel(format!("component {i} has a non-finite parameter")));
            }
            for r in 0..d {
                for s in 0..r {
                    let (a, b) = (c[r * d + s], c[s * d + r]);
                    if (a - b).abs() > 1e-9 * (1.0 + a.abs().max(b.abs())) {
                        return Err(LearnError::BadModel(format!("covariance {i} is not symmetric")));
                    }
                }
            }
        }
        let sum: f64 = weights.iter().sum();
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || (sum - 1.0).abs() > 1e-6 {
            return Err(LearnError::BadModel(format!(
                "weights must be ≥ 0 and sum to 1 (they sum to {sum})"
            )));
        }
        let weights = weights.iter().map(|w| w / sum).collect();
        let mut g = Self { d, params: GmmParams { weights, means, covariances }, comps: Vec::new() };
        g.refresh(0.0)?;
        Ok(g)
    }

    /// Recomputes the Cholesky factors; `reg` names the regularisation in errors.
    fn refresh(&mut self, reg: f64) -> Result<(), LearnError> {
        let d = self.d;
        self.comps.clear();
        for (i, (w, cov)) in self.params.weights.iter().zip(&self.params.covariances).enumerate() {
            let m = DMatrix::from_row_slice(d, d, cov);
            let chol =
                m.cholesky().ok_or(LearnError::NotPositiveDefinite { component: i, reg_covar: reg })?;
            let l = chol.l();
            let inv = l
                .solve_lower_triangular(&DMatrix::identity(d, d))
                .ok_or(LearnError::NotPositiveDefinite { component: i, reg_covar: reg })?;
            let log_det_half: f64 = (0..d).map(|r| l[(r, r)].ln()).sum();
            let row_major = |m: &DMatrix<f64>| (0..d * d).map(|t| m[(t / d, t % d)]).collect::<Vec<_>>();
            self.comps.push(Component {
                inv_chol: row_major(&inv),
                log_norm: w.ln() - 0.5 * d as f64 * LN_2PI - log_det_half,
                chol: row_major(&l),
            });
        }
        Ok(())
    }

    /// Dimension d.
    pub fn dim(&self) -> usize {
        self.d
    }
    /// Components k.
    pub fn k(&self) -> usize {
        self.params.weights.len()
    }
    /// Weights π.
    pub fn weights(&self) -> &[f64] {
        &self.params.weights
    }
    /// Means μ.
    pub fn means(&self) -> &[Vec<f64>] {
        &self.params.means
    }
    /// Covariances Σ, row-major.
    pub fn covariances(&self) -> &[Vec<f64>] {
        &self.params.covariances
    }
    /// The parameters θ.
    pub fn params(&self) -> &GmmParams {
        &self.params
    }
    /// scikit-learn's `precisions_cholesky_[i]`: Wᵀ, upper triangular, row-major.
    pub fn precision_cholesky(&self, i: usize) -> Vec<f64> {
        let d = self.d;
        (0..d * d).map(|t| self.comps[i].inv_chol[(t % d) * d + t / d]).collect()
    }

    /// Free parameters, as scikit-learn counts them for full covariances:
    /// k·d(d+1)/2 + k·d + k − 1.
    pub fn n_parameters(&self) -> usize {
        let (k, d) = (self.k(), self.d);
        k * d * (d + 1) / 2 + k * d + k - 1
    }

    /// ln π_i + ln N(x; μ_i, Σ_i) for every component, into `out`.
    #[inline]
    fn log_weighted(&self, x: &[f64], out: &mut [f64], diff: &mut [f64]) {
        let d = self.d;
        for (i, c) in self.comps.iter().enumerate() {
            let mu = &self.params.means[i];
            for j in 0..d {
                diff[j] = x[j] - mu[j];
            }
            let mut q = 0.0;
            for r in 0..d {
                let w = &c.inv_chol[r * d..r * d + r + 1];
                let mut z = 0.0;
                for (s, ws) in w.iter().enumerate() {
                    z += ws * diff[s];
                }
                q += z * z;
            }
            out[i] = c.log_norm - 0.5 * q;
        }
    }

    fn check_data(&self, x: &[f64]) -> Result<usize, LearnError> {
        check_data(x, self.d)
    }

    /// ln p(x) of every sample (scikit-learn's `score_samples`).
    pub fn score_samples(&self, x: &[f64]) -> Result<Vec<f64>, LearnError> {
        let n = self.check_data(x)?;
        let (mut lw, mut diff) = (vec![0.0; self.k()], vec![0.0; self.d]);
        Ok((0..n)
            .map(|i| {
                self.log_weighted(&x[i * self.d..(i + 1) * self.d], &mut lw, &mut diff);
                log_sum_exp(&lw)
            })
            .collect())
    }

    /// Mean ln p(x) per sample (scikit-learn's `score`).
    pub fn score(&self, x: &[f64]) -> Result<f64, LearnError> {
        self.check_data(x)?;
        Ok(self.mean_log_likelihood(&Columns::new(x, self.d)))
    }

    /// Mean ln p(x) per sample of data by columns: the E-step's sums, so the same value, bit
    /// for bit, as [`Gmm::score_samples`] averaged in sample order.
    pub(crate) fn mean_log_likelihood(&self, cols: &Columns) -> f64 {
        let mut resp = vec![0.0; self.k() * cols.n()];
        e_step(self, cols, &mut resp)
    }

    /// (BIC, AIC) from the mean log-likelihood per sample on n samples.
    pub(crate) fn criteria(&self, mean_log_likelihood: f64, n: usize) -> (f64, f64) {
        let (n, p) = (n as f64, self.n_parameters() as f64);
        (-2.0 * mean_log_likelihood * n + p * n.ln(), -2.0 * mean_log_likelihood * n + 2.0 * p)
    }

    /// Responsibilities p(i | x) of every sample, row-major n × k (`predict_proba`).
    pub fn predict_proba(&self, x: &[f64]) -> Result<Vec<f64>, LearnError> {
        let n = self.check_data(x)?;
        let k = self.k();
        let mut out = vec![0.0; n * k];
        let mut diff = vec![0.0; self.d];
        for (i, row) in out.chunks_exact_mut(k).enumerate() {
            self.log_weighted(&x[i * self.d..(i + 1) * self.d], row, &mut diff);
            let l = log_sum_exp(row);
            row.iter_mut().for_each(|v| *v = (*v - l).exp());
        }
        Ok(out)
    }

    /// The most responsible component of every sample (`predict`).
    pub fn predict(&self, x: &[f64]) -> Result<Vec<usize>, LearnError> {
        let k = self.k();
        let p = self.predict_proba(x)?;
        Ok(p.chunks_exact(k).map(|r| (0..k).max_by(|&a, &b| r[a].total_cmp(&r[b])).unwrap_or(0)).collect())
    }

    /// BIC = −2 ln L + p ln n on data `x`.
    pub fn bic(&self, x: &[f64]) -> Result<f64, LearnError> {
        let n = self.check_data(x)?;
        Ok(self.criteria(self.score(x)?, n).0)
    }

    /// AIC = −2 ln L + 2p on data `x`.
    pub fn aic(&self, x: &[f64]) -> Result<f64, LearnError> {
        let n = self.check_data(x)?;
        Ok(self.criteria(self.score(x)?, n).1)
    }

    /// `n` samples drawn from the mixture (row-major), reproducible for a seed.
    pub fn sample(&self, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = self.d;
        let mut out = Vec::with_capacity(n * d);
        let mut z = vec![0.0; d];
        for _ in 0..n {
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let mut c = self.k() - 1;
            for (i, w) in self.params.weights.iter().enumerate() {
                acc += w;
                if u < acc {
                    c = i;
                    break;
                }
            }
            for zj in z.iter_mut() {
                *zj = standard_normal(&mut rng);
            }
            let l = &self.comps[c].chol;
            for r in 0..d {
                let v: f64 = (0..=r).map(|s| l[r * d + s] * z[s]).sum();
                out.push(self.params.means[c][r] + v);
            }
        }
        out
    }

    /// The mixture's mean Σ π_i μ_i.
    pub fn mean(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.d];
        for (w, mu) in self.params.weights.iter().zip(&self.params.means) {
            for (a, b) in m.iter_mut().zip(mu) {
                *a += w * b;
            }
        }
        m
    }

    /// The mixture's covariance Σ π_i (Σ_i + μ_i μ_iᵀ) − μ μᵀ (moment matching), row-major.
    pub fn covariance(&self) -> Vec<f64> {
        let d = self.d;
        let m = self.mean();
        let mut c = vec![0.0; d * d];
        for ((w, mu), cov) in self.params.weights.iter().zip(&self.params.means).zip(&self.params.covariances)
        {
            for r in 0..d {
                for s in 0..d {
                    c[r * d + s] += w * (cov[r * d + s] + (mu[r] - m[r]) * (mu[s] - m[s]));
                }
            }
        }
        c
    }

    /// Fits a mixture of `opts.k` components to `x` (n × d, row-major) by EM, keeping the best
    /// of `opts.n_init` k-means starts (or one warm start).
    pub fn fit(x: &[f64], d: usize, opts: &FitOptions) -> Result<(Gmm, FitReport), LearnError> {
        check_data(x, d)?;
        Gmm::fit_columns(x, &Columns::new(x, d), opts)
    }

    /// [`Gmm::fit`] of data already checked by [`check_data`] and also given by columns.
    pub(crate) fn fit_columns(
        x: &[f64],
        cols: &Columns,
        opts: &FitOptions,
    ) -> Result<(Gmm, FitReport), LearnError> {
        opts.validate()?;
        if cols.n() < opts.k {
            return Err(LearnError::TooFewSamples { n: cols.n(), k: opts.k });
        }
        let starts = if opts.warm_start.is_some() { 1 } else { opts.n_init };
        let mut best: Option<(Gmm, FitReport)> = None;
        for start in 0..starts {
            let fitted = fit_once(x, cols, opts, start as u64)?;
            if best.as_ref().is_none_or(|b| fitted.1.lower_bound > b.1.lower_bound) {
                best = Some(fitted);
            }
        }
        best.ok_or(LearnError::BadParameter { what: "n_init".into(), expected: "at least 1", value: 0.0 })
    }
}

impl Gmm {
    /// Updates θ after demonstrations were appended ("updated", paper Definition 2): one EM run
    /// on all of `x`, started from this mixture. It saves the k-means initialisation and the
    /// restarts (one EM run instead of `n_init`), and EM usually converges in fewer iterations
    /// because the old θ is close to the new optimum. `opts.k` is ignored.
    pub fn refit(&self, x: &[f64], opts: &FitOptions) -> Result<(Gmm, FitReport), LearnError> {
        Gmm::fit(x, self.d, &FitOptions { k: self.k(), warm_start: Some(self.clone()), ..opts.clone() })
    }
}

/// Checks that `x` holds whole finite samples of dimension `d`; returns n.
pub(crate) fn check_data(x: &[f64], d: usize) -> Result<usize, LearnError> {
    if d == 0 || x.is_empty() || !x.len().is_multiple_of(d) {
        return Err(LearnError::BadShape { len: x.len(), d });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(LearnError::NotFinite { row: i / d, col: i % d, value: x[i] });
    }
    Ok(x.len() / d)
}

/// ln Σ exp(v), stable, with the E-step's `exp`.
pub(crate) fn log_sum_exp(v: &[f64]) -> f64 {
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return m;
    }
    m + v.iter().map(|&x| vexp::exp(x - m)).sum::<f64>().ln()
}

fn standard_normal(rng: &mut impl Rng) -> f64 {
    // Box–Muller.
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// The seed of one start: independent of which thread runs it.
pub(crate) fn start_seed(seed: u64, k: usize, start: u64) -> u64 {
    seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ start.wrapping_mul(0xD1B5_4A32_D192_ED03)
}

/// Samples per block of the EM's loops: a block's columns stay in the L1 cache.
const BLOCK: usize = 256;

/// M-step: weights, means and covariances from responsibilities `resp` (k × n, one row per
/// component), as scikit-learn computes them: nk = Σ r + 10 ε, μ = Σ r x / nk,
/// Σ = Σ r (x − μ)(x − μ)ᵀ / nk + reg · I (a packed lower triangle, by blocks of samples).
fn m_step(x: &Columns, resp: &[f64], k: usize, reg: f64) -> Result<Gmm, LearnError> {
    struct Op<'a>(&'a Columns, &'a [f64], usize, f64);
    impl pulp::WithSimd for Op<'_> {
        type Output = Result<Gmm, LearnError>;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
            m_step_kernel(simd, self.0, self.1, self.2, self.3)
        }
    }
    pulp::Arch::new().dispatch(Op(x, resp, k, reg))
}

/// [`m_step`]'s body, inlined into each instruction set's version.
#[inline(always)]
fn m_step_kernel<S: pulp::Simd>(
    simd: S,
    x: &Columns,
    resp: &[f64],
    k: usize,
    reg: f64,
) -> Result<Gmm, LearnError> {
    let (d, n) = (x.d(), x.n());
    let mut weights = Vec::with_capacity(k);
    let mut means = Vec::with_capacity(k);
    let mut covs = Vec::with_capacity(k);
    let mut diff = vec![0.0; d * BLOCK];
    let mut rdiff = vec![0.0; d * BLOCK];
    let mut packed = vec![0.0; d * (d + 1) / 2];
    for c in 0..k {
        let r = &resp[c * n..(c + 1) * n];
        let nk = 10.0 * f64::EPSILON + r.iter().sum::<f64>();
        let mut mean = vec![0.0; d];
        dot_each(simd, r, d, |a| x.col(a), &mut mean);
        for m in mean.iter_mut() {
            *m /= nk;
        }
        packed.fill(0.0);
        for s0 in (0..n).step_by(BLOCK) {
            let len = BLOCK.min(n - s0);
            let rb = &r[s0..s0 + len];
            for (a, &m) in mean.iter().enumerate() {
                let col = &x.col(a)[s0..s0 + len];
                let (da, ra) =
                    (&mut diff[a * BLOCK..a * BLOCK + len], &mut rdiff[a * BLOCK..a * BLOCK + len]);
                for (((dv, rv), &v), &w) in da.iter_mut().zip(ra.iter_mut()).zip(col).zip(rb) {
                    *dv = v - m;
                    *rv = w * *dv;
                }
            }
            let mut t = 0;
            for a in 0..d {
                let ra = &rdiff[a * BLOCK..a * BLOCK + len];
                let mut row = [0.0; MAX_PAIRS];
                let row = &mut row[..(a + 1).min(MAX_PAIRS)];
                if a < MAX_PAIRS {
                    dot_each(simd, ra, a + 1, |b| &diff[b * BLOCK..b * BLOCK + len], row);
                    for (p, v) in packed[t..t + a + 1].iter_mut().zip(row.iter()) {
                        *p += v;
                    }
                } else {
                    for b in 0..=a {
                        packed[t + b] += dot(simd, ra, &diff[b * BLOCK..b * BLOCK + len]);
                    }
                }
                t += a + 1;
            }
        }
        let mut cov = vec![0.0; d * d];
        let mut t = 0;
        for a in 0..d {
            for b in 0..=a {
                let v = packed[t] / nk;
                cov[a * d + b] = v;
                cov[b * d + a] = v;
                t += 1;
            }
            cov[a * d + a] += reg;
        }
        weights.push(nk);
        means.push(mean);
        covs.push(cov);
    }
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    let mut g = Gmm { d, params: GmmParams { weights, means, covariances: covs }, comps: Vec::new() };
    g.refresh(reg)?;
    Ok(g)
}

/// Σ a·b in four interleaved sums: lane l adds the products of the indices ≡ l (mod 4), then
/// (l₀ + l₁) + (l₂ + l₃) + the tail. With four-lane vectors (AVX2) the lanes are one register;
/// otherwise the same sums run in scalars, so every instruction set gives the same bits.
#[inline(always)]
fn dot<S: pulp::Simd>(simd: S, a: &[f64], b: &[f64]) -> f64 {
    let b = &b[..a.len()];
    if S::F64_LANES == 4 {
        let ((va, ta), (vb, tb)) = (S::as_simd_f64s(a), S::as_simd_f64s(b));
        let mut acc = simd.splat_f64s(0.0);
        for (&x, &y) in va.iter().zip(vb) {
            acc = simd.add_f64s(acc, simd.mul_f64s(x, y));
        }
        let l: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(&acc));
        let tail: f64 = ta.iter().zip(tb).map(|(x, y)| x * y).sum();
        return (l[0] + l[1]) + (l[2] + l[3]) + tail;
    }
    let mut acc = [0.0f64; 4];
    let ((ca, ra), (cb, rb)) = (a.as_chunks::<4>(), b.as_chunks::<4>());
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    for (x, y) in ca.iter().zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// [`dot`] of `a` with each of `M` slices at once, every sum in the same order as [`dot`].
#[inline(always)]
fn dots<S: pulp::Simd, const M: usize>(simd: S, a: &[f64], bs: [&[f64]; M]) -> [f64; M] {
    let n = a.len();
    let mut out = [0.0; M];
    if S::F64_LANES == 4 {
        let (va, ta) = S::as_simd_f64s(a);
        let vb = bs.map(|b| S::as_simd_f64s(&b[..n]));
        let mut acc = [simd.splat_f64s(0.0); M];
        for (i, &x) in va.iter().enumerate() {
            for m in 0..M {
                acc[m] = simd.add_f64s(acc[m], simd.mul_f64s(x, vb[m].0[i]));
            }
        }
        for m in 0..M {
            let l: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(&acc[m]));
            let tail: f64 = ta.iter().zip(vb[m].1).map(|(x, y)| x * y).sum();
            out[m] = (l[0] + l[1]) + (l[2] + l[3]) + tail;
        }
        return out;
    }
    for m in 0..M {
        out[m] = dot(simd, a, bs[m]);
    }
    out
}

/// Rows of the covariance up to this long get their sums from [`dot_each`] on the stack.
const MAX_PAIRS: usize = 32;

/// `out[i]` = [`dot`]`(a, b(i))` for i < `m`, four at a time: independent chains hide
/// the adds' latency, and each sum keeps [`dot`]'s order. `b` must be a plain slicing closure
/// (it is inlined into the vectorised caller).
#[inline(always)]
fn dot_each<'b, S: pulp::Simd>(
    simd: S,
    a: &[f64],
    m: usize,
    b: impl Fn(usize) -> &'b [f64],
    out: &mut [f64],
) {
    let mut i = 0;
    while i + 4 <= m {
        out[i..i + 4].copy_from_slice(&dots(simd, a, [b(i), b(i + 1), b(i + 2), b(i + 3)]));
        i += 4;
    }
    if i + 2 <= m {
        out[i..i + 2].copy_from_slice(&dots(simd, a, [b(i), b(i + 1)]));
        i += 2;
    }
    if i < m {
        out[i] = dot(simd, a, b(i));
    }
}

/// Samples whose quadratic forms are computed together, in registers.
const LANES: usize = 16;

/// ‖W (x_s − μ)‖² for the `L` samples from `s` of a block: `diff` holds x − μ by columns
/// (stride [`BLOCK`]), `w` is W row-major. Row r of W·(x − μ) is summed over t = 0..=r and
/// squared into `q`, the same sums in the same order for every `L`.
#[inline(always)]
fn quad_forms<const L: usize>(w: &[f64], d: usize, diff: &[f64], s: usize, q: &mut [f64]) {
    let mut qv = [0.0f64; L];
    for r in 0..d {
        let mut z = [0.0f64; L];
        for (t, &wt) in w[r * d..r * d + r + 1].iter().enumerate() {
            let dv = &diff[t * BLOCK + s..t * BLOCK + s + L];
            for l in 0..L {
                z[l] += wt * dv[l];
            }
        }
        for l in 0..L {
            qv[l] += z[l] * z[l];
        }
    }
    q.copy_from_slice(&qv);
}

/// E-step: responsibilities into `resp` (k × n); returns the mean log-likelihood per sample.
/// By blocks of samples: each component's ln π_i + ln N(x; μ_i, Σ_i) over the block (the
/// triangular solve as column operations), then the log-sum-exp over components, one `exp`
/// per sample and component (its terms are the unnormalised responsibilities).
fn e_step(g: &Gmm, x: &Columns, resp: &mut [f64]) -> f64 {
    struct Op<'a>(&'a Gmm, &'a Columns, &'a mut [f64]);
    impl pulp::WithSimd for Op<'_> {
        type Output = f64;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> f64 {
            e_step_kernel(self.0, self.1, self.2)
        }
    }
    pulp::Arch::new().dispatch(Op(g, x, resp))
}

/// [`e_step`]'s body, inlined into each instruction set's version.
#[inline(always)]
fn e_step_kernel(g: &Gmm, x: &Columns, resp: &mut [f64]) -> f64 {
    let (d, k, n) = (g.d, g.k(), x.n());
    let mut diff = vec![0.0; d * BLOCK];
    let (mut z, mut q) = (vec![0.0; BLOCK], vec![0.0; BLOCK]);
    let mut total = 0.0;
    for s0 in (0..n).step_by(BLOCK) {
        let len = BLOCK.min(n - s0);
        for (c, comp) in g.comps.iter().enumerate() {
            let mu = &g.params.means[c];
            for (a, &m) in mu.iter().enumerate() {
                let col = &x.col(a)[s0..s0 + len];
                for (t, &v) in diff[a * BLOCK..a * BLOCK + len].iter_mut().zip(col) {
                    *t = v - m;
                }
            }
            let lanes = len - len % LANES;
            for s in (0..lanes).step_by(LANES) {
                quad_forms::<LANES>(&comp.inv_chol, d, &diff, s, &mut q[s..s + LANES]);
            }
            for s in lanes..len {
                quad_forms::<1>(&comp.inv_chol, d, &diff, s, &mut q[s..s + 1]);
            }
            for (o, &qq) in resp[c * n + s0..c * n + s0 + len].iter_mut().zip(&q[..len]) {
                *o = comp.log_norm - 0.5 * qq;
            }
        }
        // Per sample: m = max over components, then exp(v − m), their sum, and normalising.
        let (m, sum) = (&mut z, &mut q);
        m[..len].fill(f64::NEG_INFINITY);
        for c in 0..k {
            for (mm, &v) in m[..len].iter_mut().zip(&resp[c * n + s0..c * n + s0 + len]) {
                *mm = mm.max(v);
            }
        }
        sum[..len].fill(0.0);
        for c in 0..k {
            let row = &mut resp[c * n + s0..c * n + s0 + len];
            for ((v, &mm), ss) in row.iter_mut().zip(&m[..len]).zip(sum[..len].iter_mut()) {
                *v = vexp::exp(*v - mm);
                *ss += *v;
            }
        }
        for (&mm, &ss) in m[..len].iter().zip(&sum[..len]) {
            total += mm + ss.ln();
        }
        for ss in sum[..len].iter_mut() {
            *ss = 1.0 / *ss;
        }
        for c in 0..k {
            for (v, &inv) in resp[c * n + s0..c * n + s0 + len].iter_mut().zip(&sum[..len]) {
                *v *= inv;
            }
        }
    }
    total / n as f64
}

fn fit_once(
    x: &[f64],
    cols: &Columns,
    opts: &FitOptions,
    start: u64,
) -> Result<(Gmm, FitReport), LearnError> {
    let (d, n) = (cols.d(), cols.n());
    let k = opts.k;
    let mut resp = vec![0.0; n * k];
    let mut g = match &opts.warm_start {
        Some(w) if w.k() == k && w.dim() == d => w.clone(),
        Some(w) => {
            return Err(LearnError::BadModel(format!(
                "warm start has k = {}, d = {}; the fit asks for k = {k}, d = {d}",
                w.k(),
                w.dim()
            )));
        }
        None => {
            let mut rng = ChaCha8Rng::seed_from_u64(start_seed(opts.seed, k, start));
            let lloyd = if opts.init == Init::KMeans { 300 } else { 0 };
            let labels = kmeans_labels(x, d, k, &mut rng, lloyd, 1e-4);
            for (i, &l) in labels.iter().enumerate() {
                resp[l * n + i] = 1.0;
            }
            m_step(cols, &resp, k, opts.reg_covar)?
        }
    };
    let mut lower = f64::NEG_INFINITY;
    let mut converged = false;
    let mut iterations = 0;
    for it in 1..=opts.max_iter {
        let prev = lower;
        lower = e_step(&g, cols, &mut resp);
        g = m_step(cols, &resp, k, opts.reg_covar)?;
        iterations = it;
        if (lower - prev).abs() < opts.tol {
            converged = true;
            break;
        }
    }
    Ok((g, FitReport { converged, iterations, lower_bound: lower }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn two_blobs() -> Vec<f64> {
        let g = Gmm::new(
            vec![0.4, 0.6],
            vec![vec![0.0, 0.0], vec![6.0, 3.0]],
            vec![vec![1.0, 0.3, 0.3, 0.5], vec![0.7, -0.2, -0.2, 1.2]],
        )
        .unwrap();
        g.sample(600, 11)
    }

    #[test]
    fn density_of_a_standard_normal() {
        let g = Gmm::new(vec![1.0], vec![vec![0.0, 0.0]], vec![vec![1.0, 0.0, 0.0, 1.0]]).unwrap();
        let s = g.score_samples(&[0.0, 0.0, 1.0, 0.0]).unwrap();
        assert!((s[0] + LN_2PI).abs() < 1e-12);
        assert!((s[1] + LN_2PI + 0.5).abs() < 1e-12);
        assert_eq!(g.n_parameters(), 5);
    }

    #[test]
    fn em_recovers_two_blobs_and_is_deterministic() {
        let x = two_blobs();
        let (g, rep) = Gmm::fit(&x, 2, &FitOptions::new(2)).unwrap();
        assert!(rep.converged);
        let mut w = g.weights().to_vec();
        w.sort_by(f64::total_cmp);
        assert!((w[0] - 0.4).abs() < 0.06, "{w:?}");
        let (g2, _) = Gmm::fit(&x, 2, &FitOptions::new(2)).unwrap();
        assert_eq!(g, g2);
        let p = g.predict_proba(&x[..20]).unwrap();
        for r in p.chunks(2) {
            assert!((r[0] + r[1] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let x = two_blobs();
        assert!(matches!(
            Gmm::fit(&x[..6], 2, &FitOptions::new(4)),
            Err(LearnError::TooFewSamples { n: 3, k: 4 })
        ));
        let mut bad = x.clone();
        bad[7] = f64::NAN;
        assert!(matches!(
            Gmm::fit(&bad, 2, &FitOptions::new(1)),
            Err(LearnError::NotFinite { row: 3, col: 1, .. })
        ));
        assert!(matches!(Gmm::fit(&x[..5], 2, &FitOptions::new(1)), Err(LearnError::BadShape { .. })));
        // Duplicated rows and a constant column: reg_covar keeps it well defined.
        let dup: Vec<f64> = (0..40).flat_map(|i| [1.0, (i % 2) as f64]).collect();
        let (g, _) = Gmm::fit(&dup, 2, &FitOptions::new(2)).unwrap();
        assert!(g.score(&dup).unwrap().is_finite());
        // Without it, a constant column is a Cholesky failure that names reg_covar.
        let opts = FitOptions { reg_covar: 0.0, ..FitOptions::new(1) };
        let e = Gmm::fit(&dup, 2, &opts).unwrap_err();
        assert!(e.to_string().contains("reg_covar"), "{e}");
    }

    #[test]
    fn serialises_and_validates() {
        let g = Gmm::new(vec![1.0], vec![vec![1.0]], vec![vec![2.0]]).unwrap();
        let json = serde_json::to_string(&g).unwrap();
        let back: Gmm = serde_json::from_str(&json).unwrap();
        assert_eq!(g, back);
        assert!(
            serde_json::from_str::<Gmm>(r#"{"weights":[1.0],"means":[[0.0]],"covariances":[[-1.0]]}"#)
                .is_err()
        );
        assert!(Gmm::new(vec![0.5], vec![vec![0.0]], vec![vec![1.0]]).is_err());
    }

    #[test]
    fn score_is_score_samples_averaged_bit_for_bit() {
        // The E-step (by blocks, in vector registers) and score_samples (sample by sample) share
        // their sums' order and their exp. Overlapping components, so that every sample's sum
        // has terms of one size; 613 samples: two whole blocks and a ragged one.
        let truth = Gmm::new(
            vec![0.2, 0.5, 0.3],
            vec![vec![0.0, 0.0, 0.1], vec![0.3, -0.2, 0.0], vec![-0.1, 0.2, 0.4]],
            vec![
                vec![1.0, 0.3, 0.0, 0.3, 2.0, 0.1, 0.0, 0.1, 0.5],
                vec![0.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5],
                vec![3.0, -1.0, 0.2, -1.0, 1.0, 0.0, 0.2, 0.0, 1.5],
            ],
        )
        .unwrap();
        let x = truth.sample(613, 4);
        let per_sample = truth.score_samples(&x).unwrap();
        let mut sum = 0.0;
        for v in &per_sample {
            sum += v;
        }
        assert_eq!(truth.score(&x).unwrap().to_bits(), (sum / 613.0).to_bits());
        // One sample at a time, where no sum over samples can hide a last bit.
        let differ =
            (0..613).filter(|&i| truth.score(&x[i * 3..i * 3 + 3]).unwrap() != per_sample[i]).count();
        assert_eq!(differ, 0, "{differ} of 613 samples differ");
    }

    #[test]
    fn warm_refit_after_appending_data_matches_a_cold_fit() {
        let x = two_blobs();
        let half = &x[..x.len() / 2];
        let (old, _) = Gmm::fit(half, 2, &FitOptions::new(2)).unwrap();
        let (cold, _) = Gmm::fit(&x, 2, &FitOptions { tol: 1e-6, ..FitOptions::new(2) }).unwrap();
        let (warm, rep) = old.refit(&x, &FitOptions { tol: 1e-6, ..FitOptions::new(2) }).unwrap();
        assert!(rep.converged);
        assert!((warm.score(&x).unwrap() - cold.score(&x).unwrap()).abs() < 1e-4);
        let wrong = Gmm::fit(&x, 2, &FitOptions { warm_start: Some(old), ..FitOptions::new(3) });
        assert!(matches!(wrong, Err(LearnError::BadModel(_))));
    }

    /// [`dot`] as it was written before the vector versions: four scalar sums.
    fn dot_reference(a: &[f64], b: &[f64]) -> f64 {
        let mut acc = [0.0f64; 4];
        let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
        let tail: f64 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
        for (x, y) in ca.zip(cb) {
            for l in 0..4 {
                acc[l] += x[l] * y[l];
            }
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    }

    fn check_dots<S: pulp::Simd>(simd: S, v: &[f64]) {
        for len in 0..v.len() / 6 {
            let b = |m: usize| &v[(m + 1) * len..(m + 2) * len];
            let a = &v[..len];
            let want: Vec<f64> = (0..5).map(|m| dot_reference(a, b(m))).collect();
            assert_eq!(dot(simd, a, b(0)).to_bits(), want[0].to_bits(), "len {len}");
            let mut out = [0.0; 5];
            dot_each(simd, a, 5, b, &mut out);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&out), bits(&want), "len {len}");
        }
    }

    #[test]
    fn every_instruction_set_sums_in_the_same_order() {
        let v = Gmm::new(vec![1.0], vec![vec![0.3]], vec![vec![2.0]]).unwrap().sample(300, 5);
        check_dots(pulp::Scalar::new(), &v);
        if let Some(v3) = pulp::x86::V3::try_new() {
            check_dots(v3, &v);
        }
        // The M-step in scalars and in the dispatched version give the same mixture, bit for bit.
        let x = two_blobs();
        let cols = Columns::new(&x, 2);
        let n = x.len() / 2;
        let resp: Vec<f64> = (0..3 * n).map(|i| ((i * 7919) % 101) as f64 / 100.0 + 0.01).collect();
        let scalar = m_step_kernel(pulp::Scalar::new(), &cols, &resp, 3, 1e-6).unwrap();
        assert_eq!(scalar, m_step(&cols, &resp, 3, 1e-6).unwrap());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        #[test]
        fn em_never_lowers_the_likelihood(seed in 0u64..1000, k in 1usize..4) {
            let x = two_blobs();
            let n = x.len() / 2;
            let mut resp = vec![0.0; n * k];
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let labels = kmeans_labels(&x, 2, k, &mut rng, 300, 1e-4);
            for (i, &l) in labels.iter().enumerate() { resp[l * n + i] = 1.0; }
            let cols = Columns::new(&x, 2);
            let mut g = m_step(&cols, &resp, k, 1e-6).unwrap();
            let mut prev = f64::NEG_INFINITY;
            for _ in 0..15 {
                let l = e_step(&g, &cols, &mut resp);
                prop_assert!(l >= prev - 1e-9, "{} < {}", l, prev);
                prev = l;
                // Every sample's responsibilities sum to one.
                for s in 0..n {
                    let t: f64 = (0..k).map(|c| resp[c * n + s]).sum();
                    prop_assert!((t - 1.0).abs() < 1e-12);
                }
                g = m_step(&cols, &resp, k, 1e-6).unwrap();
            }
        }

        #[test]
        fn responsibilities_sum_to_one(pts in proptest::collection::vec(-50.0f64..50.0, 2..40)) {
            let x = two_blobs();
            let (g, _) = Gmm::fit(&x, 2, &FitOptions { n_init: 1, ..FitOptions::new(3) }).unwrap();
            let pts = &pts[..pts.len() / 2 * 2];
            let p = g.predict_proba(pts).unwrap();
            for r in p.chunks(3) {
                prop_assert!(r.iter().all(|v| v.is_finite() && *v >= 0.0));
                prop_assert!((r.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
            prop_assert!(g.score_samples(pts).unwrap().iter().all(|v| !v.is_nan()));
        }

        #[test]
        fn bic_formula(k in 1usize..4) {
            let x = two_blobs();
            let (g, _) = Gmm::fit(&x, 2, &FitOptions { n_init: 1, ..FitOptions::new(k) }).unwrap();
            let n = (x.len() / 2) as f64;
            let ll = g.score(&x).unwrap() * n;
            let p = (k * 3 + k * 2 + k - 1) as f64;
            prop_assert!((g.bic(&x).unwrap() - (-2.0 * ll + p * n.ln())).abs() < 1e-6);
            prop_assert!((g.aic(&x).unwrap() - (-2.0 * ll + 2.0 * p)).abs() < 1e-6);
        }
    }
}
