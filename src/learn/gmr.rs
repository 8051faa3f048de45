//! Gaussian Mixture Regression: conditioning a joint mixture on some of its dimensions.
//!
//! For inputs x_I and outputs O, component i gives the Gaussian
//! μ_{O|I} = μ_O + Σ_{OI} Σ_{II}⁻¹ (x_I − μ_I), Σ_{O|I} = Σ_{OO} − Σ_{OI} Σ_{II}⁻¹ Σ_{IO},
//! with weight ∝ π_i N(x_I; μ_I, Σ_{II}) (computed in log space). The result is itself a
//! [`Gmm`] over the outputs, so its [`Gmm::mean`] and [`Gmm::covariance`] are the
//! moment-matched prediction and its [`Gmm::score_samples`] the conditional density.

use super::LearnError;
use super::gmm::{Gmm, log_sum_exp};
use nalgebra::{DMatrix, DVector};

impl Gmm {
    /// The conditional mixture p(x_O | x_I = `x_in`), O = the dimensions not in `inputs`, in
    /// increasing order.
    pub fn condition(&self, inputs: &[usize], x_in: &[f64]) -> Result<Gmm, LearnError> {
        let d = self.dim();
        if inputs.len() != x_in.len() || inputs.is_empty() || inputs.len() >= d {
            return Err(LearnError::BadParameter {
                what: "conditioning inputs".into(),
                expected: "as many values as input dimensions, at least one dimension left over",
                value: inputs.len() as f64,
            });
        }
        let mut seen = vec![false; d];
        for &i in inputs {
            if i >= d || std::mem::replace(&mut seen[i], true) {
                return Err(LearnError::BadParameter {
                    what: "conditioning input index".into(),
                    expected: "distinct and below the mixture's dimension",
                    value: i as f64,
                });
            }
        }
        if let Some(j) = x_in.iter().position(|v| !v.is_finite()) {
            return Err(LearnError::NotFinite { row: 0, col: j, value: x_in[j] });
        }
        let outputs: Vec<usize> = (0..d).filter(|i| !seen[*i]).collect();
        let (ni, no) = (inputs.len(), outputs.len());
        let mut log_w = Vec::with_capacity(self.k());
        let mut means = Vec::with_capacity(self.k());
        let mut covs = Vec::with_capacity(self.k());
        for c in 0..self.k() {
            let mu = &self.means()[c];
            let cov = &self.covariances()[c];
            let sub = |rows: &[usize], cols: &[usize]| {
                DMatrix::from_fn(rows.len(), cols.len(), |r, s| cov[rows[r] * d + cols[s]])
            };
            let s_ii = sub(inputs, inputs);
            let s_oi = sub(&outputs, inputs);
            let s_oo = sub(&outputs, &outputs);
            let chol =
                s_ii.cholesky().ok_or(LearnError::NotPositiveDefinite { component: c, reg_covar: 0.0 })?;
            let dx = DVector::from_fn(ni, |r, _| x_in[r] - mu[inputs[r]]);
            let sol = chol.solve(&dx); // Σ_II⁻¹ (x − μ_I)
            let l = chol.l();
            let log_det: f64 = 2.0 * (0..ni).map(|r| l[(r, r)].ln()).sum::<f64>();
            let maha = dx.dot(&sol);
            log_w.push(self.weights()[c].ln() - 0.5 * (ni as f64 * 1.8378770664093453 + log_det + maha));
            let m = DVector::from_fn(no, |r, _| mu[outputs[r]]) + &s_oi * sol;
            let gain = chol.solve(&s_oi.transpose()); // Σ_II⁻¹ Σ_IO
            let mut s = s_oo - &s_oi * gain;
            // Exact symmetry, as the subtraction can leave rounding asymmetry.
            s = (&s + s.transpose()) * 0.5;
            means.push(m.iter().copied().collect());
            covs.push((0..no * no).map(|t| s[(t / no, t % no)]).collect());
        }
        let l = log_sum_exp(&log_w);
        if !l.is_finite() {
            return Err(LearnError::BadModel("the input has zero density under every component".into()));
        }
        let weights = log_w.iter().map(|v| (v - l).exp()).collect();
        Gmm::new(weights, means, covs)
    }
}

impl Gmm {
    /// The marginal mixture over the dimensions `dims` (in that order).
    pub fn marginal(&self, dims: &[usize]) -> Result<Gmm, LearnError> {
        let d = self.dim();
        if dims.is_empty() || dims.iter().any(|&i| i >= d) {
            return Err(LearnError::BadParameter {
                what: "marginal dimensions".into(),
                expected: "at least one, each below the mixture's dimension",
                value: dims.len() as f64,
            });
        }
        let means = self.means().iter().map(|m| dims.iter().map(|&i| m[i]).collect()).collect();
        let covs = self
            .covariances()
            .iter()
            .map(|c| dims.iter().flat_map(|&r| dims.iter().map(move |&s| c[r * d + s])).collect())
            .collect();
        Gmm::new(self.weights().to_vec(), means, covs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gmr_reproduces_its_own_test_case() {
        // gmr's test: two components, condition on x1 = 1, component 0 gives mean 0, var 0.3.
        let g = Gmm::new(
            vec![0.5, 0.5],
            vec![vec![0.0, 1.0], vec![2.0, -1.0]],
            vec![vec![0.5, -1.0, -1.0, 5.0], vec![5.0, 1.0, 1.0, 0.5]],
        )
        .unwrap();
        let c = g.condition(&[1], &[1.0]).unwrap();
        assert!(c.means()[0][0].abs() < 1e-12);
        assert!((c.covariances()[0][0] - 0.3).abs() < 1e-12);
        assert!(g.condition(&[1, 1], &[1.0, 1.0]).is_err());
        assert!(g.condition(&[0, 1], &[1.0, 1.0]).is_err());
        assert!(g.condition(&[0], &[f64::NAN]).is_err());
    }
}
