//! Scoring a fitted model on held-out sets: FreMEn at its order and at every order up to
//! [`MAX_AUTO_ORDER`], against the static mean and the daily histogram.

use super::{MAX_AUTO_ORDER, Scores, TemporalModel};
use serde::Serialize;

/// One held-out set: times (seconds) and the states observed then.
#[derive(Debug, Clone)]
pub struct HeldOut {
    /// A name for reports (the times file).
    pub name: String,
    /// Times, seconds.
    pub times: Vec<f64>,
    /// States in [0, 1], one per time.
    pub states: Vec<f64>,
}

/// The scores of the three models on one set.
#[derive(Debug, Clone, Serialize)]
pub struct SetScores {
    /// The set's name.
    pub name: String,
    /// Observations.
    pub n: usize,
    /// FreMEn at the model's order.
    pub fremen: Scores,
    /// The static mean p0.
    pub static_mean: Scores,
    /// The 24-bin daily histogram.
    pub histogram: Scores,
}

/// FreMEn at one order, averaged over the sets.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct OrderScores {
    /// m.
    pub order: usize,
    /// Mean over the sets of the squared error.
    pub mse: f64,
    /// Mean over the sets of the ROC area (sets with one class left out).
    pub auc: Option<f64>,
}

/// A model scored on held-out sets.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The order the model predicts with.
    pub order: usize,
    /// Per set.
    pub sets: Vec<SetScores>,
    /// Means over the sets: FreMEn at the model's order.
    pub fremen: Scores,
    /// Means over the sets: the static mean.
    pub static_mean: Scores,
    /// Means over the sets: the histogram.
    pub histogram: Scores,
    /// FreMEn at m = 0..=5.
    pub orders: Vec<OrderScores>,
    /// The order with the smallest mean squared error over *these* sets: the paper-style
    /// choice, optimistic because it looks at the test data.
    pub optimistic_order: usize,
    /// The strongest periods, hours, strongest first (five of them).
    pub strongest_periods_h: Vec<f64>,
}

fn mean_scores(s: impl Iterator<Item = Scores> + Clone) -> Scores {
    let n = s.clone().count().max(1) as f64;
    let aucs: Vec<f64> = s.clone().filter_map(|x| x.auc).collect();
    Scores {
        mse: s.clone().map(|x| x.mse).sum::<f64>() / n,
        rmse: s.map(|x| x.rmse).sum::<f64>() / n,
        auc: (!aucs.is_empty()).then(|| aucs.iter().sum::<f64>() / aucs.len() as f64),
    }
}

/// Scores `model` on every set.
pub fn evaluate(model: &TemporalModel, sets: &[HeldOut]) -> Evaluation {
    let predict = |f: &dyn Fn(f64) -> f64, set: &HeldOut| {
        Scores::of(&set.times.iter().map(|&t| f(t)).collect::<Vec<_>>(), &set.states)
    };
    let p0 = model.fremen.mean();
    let own = model.fremen.predictor(model.fremen.order);
    let per: Vec<SetScores> = sets
        .iter()
        .map(|s| SetScores {
            name: s.name.clone(),
            n: s.times.len(),
            fremen: predict(&|t| own.at(t), s),
            static_mean: predict(&|_| p0, s),
            histogram: predict(&|t| model.histogram.predict(t), s),
        })
        .collect();
    let orders: Vec<OrderScores> = (0..=MAX_AUTO_ORDER)
        .map(|m| {
            let p = model.fremen.predictor(m);
            let m_scores =
                mean_scores(sets.iter().map(|s| predict(&|t| p.at(t), s)).collect::<Vec<_>>().into_iter());
            OrderScores { order: m, mse: m_scores.mse, auc: m_scores.auc }
        })
        .collect();
    let optimistic_order = orders.iter().fold(0, |b, o| if o.mse < orders[b].mse { o.order } else { b });
    Evaluation {
        order: model.fremen.order,
        fremen: mean_scores(per.iter().map(|s| s.fremen)),
        static_mean: mean_scores(per.iter().map(|s| s.static_mean)),
        histogram: mean_scores(per.iter().map(|s| s.histogram)),
        sets: per,
        orders,
        optimistic_order,
        strongest_periods_h: model.fremen.spectrum().iter().take(5).map(|c| c.period / 3600.0).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::temporal::{Order, PeriodGrid};

    #[test]
    fn a_periodic_state_is_predicted_better_than_by_its_baselines() {
        // A weekly and a daily rhythm: the histogram sees the day only, FreMEn both.
        let series = |days: std::ops::Range<usize>| -> Vec<(f64, f64)> {
            (days.start * 1440..days.end * 1440)
                .map(|i| {
                    let t = i as f64 * 60.0;
                    let tau = std::f64::consts::TAU;
                    (t, 0.5 + 0.25 * (tau * t / 604_800.0).cos() + 0.15 * (tau * t / 86_400.0 - 1.0).cos())
                })
                .collect()
        };
        let model = TemporalModel::fit(PeriodGrid::default(), Order::Fixed(2), &series(0..28)).unwrap();
        let (times, states) = series(28..35).into_iter().unzip();
        let e = evaluate(&model, &[HeldOut { name: "week 5".into(), times, states }]);
        assert!(e.fremen.mse < e.histogram.mse && e.histogram.mse < e.static_mean.mse, "{e:?}");
        assert!(e.fremen.auc.unwrap() > 0.95 && e.static_mean.auc == Some(0.5), "{e:?}");
        assert_eq!(e.orders.len(), MAX_AUTO_ORDER + 1);
        assert!((e.orders[2].mse - e.fremen.mse).abs() < 1e-15 && e.fremen.mse < 1e-12);
        assert_eq!(e.optimistic_order, 2);
        assert!((e.strongest_periods_h[0] - 168.0).abs() < 1e-9, "{:?}", e.strongest_periods_h);
    }
}
