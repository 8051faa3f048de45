//! φ: combining the affordance maps A_E^1 … A_E^a into A_E.
//!
//! Every φ here is monotone non-decreasing in each input and maps [0, 1]^a into [0, 1].
//!
//! **Unknown areas.** An input value that is NaN means "this affordance cannot say" (e.g. a
//! learned model queried outside its data). φ leaves it out: a product or a min/max runs over
//! the known inputs, a weighted mean renormalises its weights over them. An area where no
//! input is known gets [`Phi::compose`]'s `unknown` value (0 by default: unknown affords
//! nothing).

use crate::map::AreaMap;
use serde::{Deserialize, Serialize};

/// A composition function φ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum Phi {
    /// Π A_E^i: every affordance must hold (the default).
    #[default]
    Product,
    /// Σ w_i A_E^i / Σ w_i.
    WeightedSum(Vec<f64>),
    /// min_i A_E^i: the weakest affordance decides.
    Min,
    /// max_i A_E^i: any affordance suffices.
    Max,
    /// Π (A_E^i)^(w_i / Σ w_i): a soft "and".
    WeightedGeometricMean(Vec<f64>),
}

/// Errors of composition.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComposeError {
    /// Nothing to compose.
    #[error("φ needs at least one affordance map")]
    NoInput,
    /// Maps of different lengths.
    #[error("affordance map {index} has {got} values, map 0 has {expected}")]
    LengthMismatch {
        /// Which map.
        index: usize,
        /// Length of map 0.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// As many weights as maps are needed.
    #[error("φ has {weights} weights for {maps} maps")]
    WeightCount {
        /// Weights given.
        weights: usize,
        /// Maps given.
        maps: usize,
    },
    /// Weights must be finite, ≥ 0, and not all 0.
    #[error("φ weight {index} is {value}: weights must be finite and ≥ 0, and not all 0")]
    BadWeight {
        /// Which weight.
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl Phi {
    /// Checks the weights against `maps` inputs.
    pub fn validate(&self, maps: usize) -> Result<(), ComposeError> {
        if let Phi::WeightedSum(w) | Phi::WeightedGeometricMean(w) = self {
            if w.len() != maps {
                return Err(ComposeError::WeightCount { weights: w.len(), maps });
            }
            for (index, &value) in w.iter().enumerate() {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(ComposeError::BadWeight { index, value });
                }
            }
            if !w.is_empty() && w.iter().all(|&v| v == 0.0) {
                return Err(ComposeError::BadWeight { index: 0, value: 0.0 });
            }
        }
        Ok(())
    }

    /// The same φ with these weights (one per input) where it is weighted; the others as they
    /// are.
    pub fn reweighted(&self, weights: Vec<f64>) -> Phi {
        match self {
            Phi::WeightedSum(_) => Phi::WeightedSum(weights),
            Phi::WeightedGeometricMean(_) => Phi::WeightedGeometricMean(weights),
            other => other.clone(),
        }
    }

    /// The weight of input `i`: its own for a weighted φ (`None` past the list), 1 for the
    /// others.
    pub fn weight(&self, i: usize) -> Option<f64> {
        match self {
            Phi::WeightedSum(w) | Phi::WeightedGeometricMean(w) => w.get(i).copied(),
            _ => Some(1.0),
        }
    }

    /// Whether a known 0 from input `i` makes φ 0 whatever the other inputs are (a product, a
    /// minimum, a geometric mean in which the input has weight): then areas outside that
    /// input's zero-outside support need no other input.
    pub fn absorbs_zero(&self, i: usize) -> bool {
        match self {
            Phi::Product | Phi::Min => true,
            Phi::WeightedGeometricMean(w) => w.get(i).is_some_and(|&w| w > 0.0),
            Phi::WeightedSum(_) | Phi::Max => false,
        }
    }

    /// φ of one area's inputs; `unknown` where none is known.
    pub fn combine(&self, values: &[f32], unknown: f32) -> f32 {
        let known = || values.iter().copied().enumerate().filter(|(_, v)| !v.is_nan());
        let mut any = false;
        let r = match self {
            Phi::Product => known().fold(1.0f64, |p, (_, v)| {
                any = true;
                p * v as f64
            }),
            Phi::Min => known().fold(f64::INFINITY, |m, (_, v)| {
                any = true;
                m.min(v as f64)
            }),
            Phi::Max => known().fold(f64::NEG_INFINITY, |m, (_, v)| {
                any = true;
                m.max(v as f64)
            }),
            Phi::WeightedSum(w) => {
                let (mut s, mut ws) = (0.0, 0.0);
                for (i, v) in known() {
                    s += w[i] * v as f64;
                    ws += w[i];
                }
                any = ws > 0.0;
                if any { s / ws } else { 0.0 }
            }
            Phi::WeightedGeometricMean(w) => {
                let (mut s, mut ws) = (0.0, 0.0);
                let mut zero = false;
                for (i, v) in known() {
                    if w[i] > 0.0 {
                        zero |= v <= 0.0;
                        s += w[i] * (v.max(f32::MIN_POSITIVE) as f64).ln();
                        ws += w[i];
                    }
                }
                any = ws > 0.0;
                if !any || zero { 0.0 } else { (s / ws).exp() }
            }
        };
        if any { (r as f32).clamp(0.0, 1.0) } else { unknown }
    }

    /// A_E = φ(A_E^1 … A_E^a), area by area.
    pub fn compose(&self, maps: &[&[f32]], unknown: f32) -> Result<AreaMap, ComposeError> {
        let first = maps.first().ok_or(ComposeError::NoInput)?;
        self.validate(maps.len())?;
        for (index, m) in maps.iter().enumerate() {
            if m.len() != first.len() {
                return Err(ComposeError::LengthMismatch { index, expected: first.len(), got: m.len() });
            }
        }
        let n = first.len();
        let mut out = vec![0.0f32; n];
        match self {
            // The common cases without NaN run as straight loops.
            // In f64, as `combine`, so that both give the same bits.
            Phi::Product if maps.iter().all(|m| m.iter().all(|v| !v.is_nan())) => {
                let mut acc: Vec<f64> = first.iter().map(|&v| v as f64).collect();
                for m in &maps[1..] {
                    for (o, &v) in acc.iter_mut().zip(m.iter()) {
                        *o *= v as f64;
                    }
                }
                for (o, a) in out.iter_mut().zip(acc) {
                    *o = (a as f32).clamp(0.0, 1.0);
                }
            }
            _ => {
                let mut buf = vec![0.0f32; maps.len()];
                for (a, o) in out.iter_mut().enumerate() {
                    for (b, m) in buf.iter_mut().zip(maps) {
                        *b = m[a];
                    }
                    *o = self.combine(&buf, unknown);
                }
            }
        }
        Ok(AreaMap::from_vec(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn all() -> Vec<Phi> {
        vec![
            Phi::Product,
            Phi::Min,
            Phi::Max,
            Phi::WeightedSum(vec![1.0, 2.0, 0.5]),
            Phi::WeightedGeometricMean(vec![1.0, 2.0, 0.5]),
        ]
    }

    #[test]
    fn known_values() {
        let v = [0.5, 0.8, 1.0];
        assert!((Phi::Product.combine(&v, 0.0) - 0.4).abs() < 1e-6);
        assert_eq!(Phi::Min.combine(&v, 0.0), 0.5);
        assert_eq!(Phi::Max.combine(&v, 0.0), 1.0);
        let ws = Phi::WeightedSum(vec![1.0, 1.0, 2.0]).combine(&v, 0.0);
        assert!((ws - (0.5 + 0.8 + 2.0) / 4.0).abs() < 1e-6);
        let g = Phi::WeightedGeometricMean(vec![1.0, 1.0, 0.0]).combine(&v, 0.0);
        assert!((g - (0.4f32).sqrt()).abs() < 1e-6);
    }

    #[test]
    fn unknown_inputs_are_left_out() {
        let v = [f32::NAN, 0.5, f32::NAN];
        for phi in all() {
            assert!((phi.combine(&v, 0.0) - 0.5).abs() < 1e-6, "{phi:?}");
            assert_eq!(phi.combine(&[f32::NAN; 3], 0.25), 0.25, "{phi:?}");
        }
    }

    #[test]
    fn bad_weights_and_lengths() {
        let a = [0.0f32; 3];
        let b = [0.0f32; 2];
        assert!(matches!(Phi::Product.compose(&[&a, &b], 0.0), Err(ComposeError::LengthMismatch { .. })));
        assert!(matches!(Phi::Product.compose(&[], 0.0), Err(ComposeError::NoInput)));
        let w = Phi::WeightedSum(vec![1.0, f64::NAN]);
        assert!(matches!(w.compose(&[&a, &a], 0.0), Err(ComposeError::BadWeight { index: 1, .. })));
        let w = Phi::WeightedSum(vec![1.0]);
        assert!(matches!(w.compose(&[&a, &a], 0.0), Err(ComposeError::WeightCount { .. })));
    }

    proptest! {
        #[test]
        fn phi_stays_in_unit_interval_and_is_monotone(
            v in proptest::collection::vec(0.0f32..=1.0, 3),
            i in 0usize..3,
            bump in 0.0f32..=1.0,
        ) {
            for phi in all() {
                let r = phi.combine(&v, 0.0);
                prop_assert!((0.0..=1.0).contains(&r));
                let mut up = v.clone();
                up[i] = (up[i] + bump).min(1.0);
                prop_assert!(phi.combine(&up, 0.0) >= r - 1e-6, "{:?} not monotone", phi);
                let (lo, hi) = v.iter().fold((1.0f32, 0.0f32), |(l, h), &x| (l.min(x), h.max(x)));
                if !matches!(phi, Phi::Product) {
                    prop_assert!(r >= lo - 1e-6 && r <= hi + 1e-6, "{:?} outside [min, max]", phi);
                } else {
                    prop_assert!(r <= lo + 1e-6);
                }
            }
        }
    }
}
