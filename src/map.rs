//! [`AreaMap`]: one value per area of a space, dense.
//!
//! An affordance map A_E^i, the composed A_E, the cost map and the gain map are all `AreaMap`s:
//! index `a` holds the value of area `a`.

use std::ops::{Deref, DerefMut};

/// A dense map of one `f32` per area.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AreaMap {
    values: Vec<f32>,
}

/// Minimum, maximum and mean of a map's finite values.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Smallest value.
    pub min: f32,
    /// Largest value.
    pub max: f32,
    /// Mean value.
    pub mean: f32,
}

impl AreaMap {
    /// A map of `len` areas, all `value`.
    pub fn filled(len: usize, value: f32) -> Self {
        Self { values: vec![value; len] }
    }
    /// A map from its values.
    pub fn from_vec(values: Vec<f32>) -> Self {
        Self { values }
    }
    /// The values.
    pub fn into_vec(self) -> Vec<f32> {
        self.values
    }
    /// Min, max and mean over the finite values (all NaN for an empty map).
    pub fn summary(&self) -> Summary {
        let (mut min, mut max, mut sum, mut n) = (f32::INFINITY, f32::NEG_INFINITY, 0.0f64, 0usize);
        for &v in self.values.iter().filter(|v| v.is_finite()) {
            min = min.min(v);
            max = max.max(v);
            sum += v as f64;
            n += 1;
        }
        if n == 0 {
            return Summary { min: f32::NAN, max: f32::NAN, mean: f32::NAN };
        }
        Summary { min, max, mean: (sum / n as f64) as f32 }
    }
    /// The area with the largest value (the first on ties), NaN ignored.
    pub fn argmax(&self) -> Option<usize> {
        let mut best: Option<(usize, f32)> = None;
        for (a, &v) in self.values.iter().enumerate() {
            if v.is_finite() && best.is_none_or(|(_, b)| v > b) {
                best = Some((a, v));
            }
        }
        best.map(|(a, _)| a)
    }
}

impl Deref for AreaMap {
    type Target = [f32];
    fn deref(&self) -> &[f32] {
        &self.values
    }
}

impl DerefMut for AreaMap {
    fn deref_mut(&mut self) -> &mut [f32] {
        &mut self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_ignores_nan() {
        let m = AreaMap::from_vec(vec![0.5, f32::NAN, 1.0, 0.0]);
        let s = m.summary();
        assert_eq!((s.min, s.max, s.mean), (0.0, 1.0, 0.5));
        assert_eq!(m.argmax(), Some(2));
        assert!(AreaMap::default().summary().mean.is_nan());
    }
}
