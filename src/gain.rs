//! The gain map m(cost, likelihood, λ) = λ(1 − cost) + (1 − λ)·likelihood (paper, Eq. 1).
//!
//! λ = 1 is a plain costmap (only navigability counts), λ = 0 only the affordance. An area the
//! robot cannot enter ([`is_lethal`] cost) has gain 0 whatever its
//! likelihood.

use crate::map::AreaMap;
use crate::space::is_lethal;

/// Errors of the gain map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    /// λ must be in [0, 1].
    #[error("λ (lambda) must be in [0, 1], got {0}")]
    BadLambda(f64),
    /// Cost and likelihood maps of different lengths.
    #[error("cost map has {cost} values, likelihood map {likelihood}")]
    LengthMismatch {
        /// Cost map length.
        cost: usize,
        /// Likelihood map length.
        likelihood: usize,
    },
}

/// Checks that λ is in [0, 1].
pub fn check_lambda(lambda: f64) -> Result<f64, GainError> {
    if (0.0..=1.0).contains(&lambda) { Ok(lambda) } else { Err(GainError::BadLambda(lambda)) }
}

/// m of one area, for a λ already checked: 0 where the cost is lethal, NaN likelihood counted
/// as 0.
#[inline]
pub fn gain_at(cost: f32, likelihood: f32, lambda: f32) -> f32 {
    if is_lethal(cost) {
        0.0
    } else {
        let l = if likelihood.is_nan() { 0.0 } else { likelihood };
        (lambda * (1.0 - cost) + (1.0 - lambda) * l).clamp(0.0, 1.0)
    }
}

/// m = λ(1 − cost) + (1 − λ)·likelihood, area by area; 0 on lethal areas; NaN likelihood
/// counts as 0.
pub fn gain_map(cost: &[f32], likelihood: &[f32], lambda: f64) -> Result<AreaMap, GainError> {
    let lambda = check_lambda(lambda)? as f32;
    if cost.len() != likelihood.len() {
        return Err(GainError::LengthMismatch { cost: cost.len(), likelihood: likelihood.len() });
    }
    Ok(AreaMap::from_vec(cost.iter().zip(likelihood).map(|(&c, &l)| gain_at(c, l, lambda)).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn formula_and_lethal() {
        let m = gain_map(&[0.0, 0.5, 1.0], &[1.0, 0.5, 1.0], 0.25).unwrap();
        assert_eq!(m[0], 1.0);
        assert!((m[1] - (0.25 * 0.5 + 0.75 * 0.5)).abs() < 1e-7);
        assert_eq!(m[2], 0.0);
        for bad in [1.5, -0.1, f64::NAN] {
            assert!(matches!(gain_map(&[0.0], &[0.0], bad), Err(GainError::BadLambda(_))));
        }
    }

    proptest! {
        #[test]
        fn gain_in_unit_interval(c in 0.0f32..=1.0, l in 0.0f32..=1.0, lambda in 0.0f64..=1.0) {
            let m = gain_map(&[c], &[l], lambda).unwrap();
            prop_assert!((0.0..=1.0).contains(&m[0]));
        }
    }
}
