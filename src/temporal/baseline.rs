//! The daily-histogram baseline: the mean state in each hour of the day.

use super::TemporalError;
use serde::{Deserialize, Serialize};

/// Seconds in a day.
const DAY: f64 = 86_400.0;

/// The mean state per bin of the day (24 one-hour bins by default), measured from an epoch:
/// the usual baseline of long-term prediction beside the static mean. A bin with no
/// observation predicts the overall mean. Predictions are not clamped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DailyHistogram {
    /// Time (seconds) at which bin 0 starts each day.
    pub epoch: f64,
    /// The mean per bin; its length is the number of bins.
    pub values: Vec<f64>,
}

impl DailyHistogram {
    /// The histogram of `obs` with `bins` bins a day.
    pub fn fit(bins: usize, epoch: f64, obs: &[(f64, f64)]) -> Result<Self, TemporalError> {
        if bins == 0 || !epoch.is_finite() {
            return Err(TemporalError::Parameter(format!(
                "a daily histogram needs at least one bin and a finite epoch, got {bins} bins from {epoch}"
            )));
        }
        let mut sum = vec![0.0; bins];
        let mut n = vec![0u64; bins];
        let h = Self { epoch, values: vec![0.0; bins] };
        for &(t, s) in obs {
            let b = h.bin(t);
            sum[b] += s;
            n[b] += 1;
        }
        let mean = if obs.is_empty() { 0.5 } else { sum.iter().sum::<f64>() / obs.len() as f64 };
        let values = sum.iter().zip(&n).map(|(&s, &k)| if k == 0 { mean } else { s / k as f64 }).collect();
        Ok(Self { values, ..h })
    }
    fn bin(&self, t: f64) -> usize {
        let bins = self.values.len().max(1);
        let b = ((t - self.epoch).rem_euclid(DAY) / (DAY / bins as f64)) as usize;
        b.min(bins - 1)
    }
    /// The mean of the bin that holds time `t`.
    pub fn predict(&self, t: f64) -> f64 {
        self.values.get(self.bin(t)).copied().unwrap_or(0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_hold_the_mean_of_their_hour() {
        // Open from 09:00 to 10:00 on two days, and half of 13:00–14:00 on one of them.
        let mut obs = Vec::new();
        for day in 0..2 {
            for minute in 0..1440 {
                let t = (day * 1440 + minute) as f64 * 60.0;
                let hour = minute / 60;
                let open = hour == 9 || (day == 0 && hour == 13 && minute % 60 < 30);
                obs.push((t, f64::from(u8::from(open))));
            }
        }
        let h = DailyHistogram::fit(24, 0.0, &obs).unwrap();
        assert_eq!(h.predict(9.5 * 3600.0), 1.0);
        assert_eq!(h.predict(86_400.0 + 13.2 * 3600.0), 0.25);
        assert_eq!(h.predict(3.0 * 3600.0), 0.0);
        // Times before the epoch wrap to the previous day.
        assert_eq!(h.predict(-14.5 * 3600.0), 1.0);
        assert!(DailyHistogram::fit(0, 0.0, &obs).is_err());
    }
}
