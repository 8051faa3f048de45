//! How well a temporal model predicts held-out states.

use serde::Serialize;

/// Mean squared error of predictions against states (NaN for no state).
pub fn mse(predicted: &[f64], states: &[f64]) -> f64 {
    let n = predicted.len().min(states.len());
    predicted.iter().zip(states).map(|(p, s)| (p - s) * (p - s)).sum::<f64>() / n as f64
}

/// Area under the ROC curve of `predicted` as a score for `states` ≥ 0.5 (the Mann–Whitney
/// statistic, ties counted as one half); `None` when the states hold one class only.
///
/// It measures ranking, which the mean squared error hides when the state is rare: a door open
/// 12 % of the time is predicted below 0.5 almost always, whatever the model.
pub fn auc(predicted: &[f64], states: &[f64]) -> Option<f64> {
    let mut pairs: Vec<(f64, bool)> = predicted.iter().zip(states).map(|(&p, &s)| (p, s >= 0.5)).collect();
    let positives = pairs.iter().filter(|p| p.1).count();
    let negatives = pairs.len() - positives;
    if positives == 0 || negatives == 0 {
        return None;
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Sum of the positives' ranks (1-based, ties averaged).
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < pairs.len() {
        let mut j = i;
        while j < pairs.len() && pairs[j].0 == pairs[i].0 {
            j += 1;
        }
        let mean_rank = (i + 1 + j) as f64 / 2.0;
        rank_sum += mean_rank * pairs[i..j].iter().filter(|p| p.1).count() as f64;
        i = j;
    }
    let (p, n) = (positives as f64, negatives as f64);
    Some((rank_sum - p * (p + 1.0) / 2.0) / (p * n))
}

/// The scores of one model on one held-out set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// Mean squared error.
    pub mse: f64,
    /// Its square root.
    pub rmse: f64,
    /// ROC area; `None` when the set holds one class only.
    pub auc: Option<f64>,
}

impl Scores {
    /// The scores of `predicted` against `states`.
    pub fn of(predicted: &[f64], states: &[f64]) -> Self {
        let e = mse(predicted, states);
        Self { mse: e, rmse: e.sqrt(), auc: auc(predicted, states) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_values() {
        assert!((mse(&[0.5, 1.0], &[0.0, 1.0]) - 0.125).abs() < 1e-15);
        // Perfect ranking, reversed ranking, all tied.
        assert_eq!(auc(&[0.1, 0.2, 0.8, 0.9], &[0.0, 0.0, 1.0, 1.0]), Some(1.0));
        assert_eq!(auc(&[0.9, 0.8, 0.2, 0.1], &[0.0, 0.0, 1.0, 1.0]), Some(0.0));
        assert_eq!(auc(&[0.3; 4], &[0.0, 1.0, 0.0, 1.0]), Some(0.5));
        // Pairs (pos, neg): (0.4 vs 0.1) win, (0.4 vs 0.5) lose, (0.7 vs both) win → 3/4.
        assert_eq!(auc(&[0.1, 0.4, 0.5, 0.7], &[0.0, 1.0, 0.0, 1.0]), Some(0.75));
        assert_eq!(auc(&[0.1, 0.2], &[1.0, 1.0]), None);
    }
}
