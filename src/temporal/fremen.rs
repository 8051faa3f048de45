//! FreMEn: a binary (or [0, 1]) state as its mean plus its strongest periodic components.

use super::TemporalError;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Smallest probability a model predicts: a door once closed must stay worth retrying.
pub const P_MIN: f64 = 0.01;
/// Largest probability a model predicts.
pub const P_MAX: f64 = 0.99;

/// The candidate periods: P_k = T / k for k = 1..K (FreMEn's harmonic grid).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodGrid {
    /// The longest period T, seconds (default 7 days).
    pub period_max: f64,
    /// The number of periods K (default 84: 7 days down to 2 hours).
    pub periods: usize,
    /// Time (seconds) at which every phase is measured: components are cos(ω(t − epoch) − φ).
    /// 0 for Unix times.
    pub epoch: f64,
}

/// The most periods K of a grid (a week down to a minute is 10 080).
pub const MAX_PERIODS: usize = 10_080;

impl Default for PeriodGrid {
    fn default() -> Self {
        Self { period_max: 7.0 * 86_400.0, periods: 84, epoch: 0.0 }
    }
}

impl PeriodGrid {
    /// Checks T in [1 s, 1e10 s] (about 317 years), K in 1..=[`MAX_PERIODS`], and an epoch
    /// within ±1e12 s: the work of a fit grows with K, and a period or an epoch beyond these
    /// no observation can resolve.
    pub fn validate(&self) -> Result<(), TemporalError> {
        if !(1.0..=1e10).contains(&self.period_max) {
            return Err(TemporalError::Parameter(format!(
                "the longest period must be in [1, 1e10] seconds, got {}",
                self.period_max
            )));
        }
        if !(1..=MAX_PERIODS).contains(&self.periods) {
            return Err(TemporalError::Parameter(format!(
                "the period grid needs K in 1..={MAX_PERIODS} periods, got {}",
                self.periods
            )));
        }
        if !(self.epoch.is_finite() && self.epoch.abs() <= super::MAX_TIME) {
            return Err(TemporalError::Parameter(format!(
                "the epoch must be within ±1e12 s, got {}",
                self.epoch
            )));
        }
        Ok(())
    }
    /// P_k, seconds, for k = 1..=K.
    pub fn period(&self, k: usize) -> f64 {
        self.period_max / k as f64
    }
    /// ω_1 = 2π / T, rad/s.
    fn omega(&self) -> f64 {
        TAU / self.period_max
    }
}

/// One periodic component: p(t) gains 2·amplitude·cos(2π(t − epoch)/period − phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Component {
    /// Period, seconds.
    pub period: f64,
    /// |X_k| / N.
    pub amplitude: f64,
    /// arg X_k, radians, relative to the grid's epoch.
    pub phase: f64,
}

impl Component {
    /// Its term of p(t) at `dt` = t − epoch: 2·A·cos(2π·dt/P − φ).
    pub fn term(&self, dt: f64) -> f64 {
        2.0 * self.amplitude * (TAU * dt / self.period - self.phase).cos()
    }
}

/// A FreMEn model of one state: the running sums from which its spectrum follows.
///
/// It keeps N, Σ s, and for every period of the grid Σ s·e^{iω_k t} and Σ e^{iω_k t}, so that
/// the spectrum X_k = Σ (s − p0)·e^{iω_k t} = Σ s·e^{iω_k t} − p0·Σ e^{iω_k t} uses the mean p0 of
/// *all* observations, however they arrived: adding observations in batches gives the model
/// that adding them at once gives (up to the order of floating-point additions). A server that
/// subtracts the mean known at each batch, as the ROS FremenServer did, does not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fremen {
    /// The candidate periods.
    pub grid: PeriodGrid,
    /// The number m of components [`Fremen::predict`] uses.
    pub order: usize,
    /// N: observations added.
    pub count: u64,
    /// Σ s.
    pub sum: f64,
    /// Σ s·e^{iω_k (t − epoch)}, (re, im) for k = 1..=K.
    pub states: Vec<(f64, f64)>,
    /// Σ e^{iω_k (t − epoch)}, (re, im) for k = 1..=K.
    pub balance: Vec<(f64, f64)>,
}

/// Observations in a block of the accumulation; fixed, so that the sums do not depend on the
/// number of threads.
const CHUNK: usize = 2048;
/// Samples advanced together in the inner loop (vectorised by the compiler).
const LANES: usize = 8;

impl Fremen {
    /// An empty model over `grid`, predicting with `order` components.
    pub fn new(grid: PeriodGrid, order: usize) -> Result<Self, TemporalError> {
        grid.validate()?;
        let k = grid.periods;
        Ok(Self {
            grid,
            order,
            count: 0,
            sum: 0.0,
            states: vec![(0.0, 0.0); k],
            balance: vec![(0.0, 0.0); k],
        })
    }

    /// A model of `obs` (time in seconds, state in [0, 1]).
    pub fn fit(grid: PeriodGrid, order: usize, obs: &[(f64, f64)]) -> Result<Self, TemporalError> {
        let mut m = Self::new(grid, order)?;
        m.add(obs)?;
        Ok(m)
    }

    /// Checks that the stored sums fit the grid (a model read from a file).
    pub fn validate(&self) -> Result<(), TemporalError> {
        self.grid.validate()?;
        let k = self.grid.periods;
        if self.states.len() != k || self.balance.len() != k {
            return Err(TemporalError::Parameter(format!(
                "a model over {k} periods needs {k} sums each, got {} and {}",
                self.states.len(),
                self.balance.len()
            )));
        }
        let finite = self.states.iter().chain(&self.balance).all(|(a, b)| a.is_finite() && b.is_finite());
        if !finite || !self.sum.is_finite() || self.sum < 0.0 || self.sum > self.count as f64 {
            return Err(TemporalError::Parameter("a model's sums must be finite, with 0 ≤ Σ s ≤ N".into()));
        }
        Ok(())
    }

    /// Adds observations (time in seconds, state in [0, 1]), in any order.
    pub fn add(&mut self, obs: &[(f64, f64)]) -> Result<(), TemporalError> {
        if let Some(i) = obs.iter().position(|&(t, s)| !t.is_finite() || !(0.0..=1.0).contains(&s)) {
            let (t, s) = obs[i];
            return Err(TemporalError::Parameter(format!(
                "observation {i} ({t}, {s}): the time must be finite and the state in [0, 1]"
            )));
        }
        let k = self.grid.periods;
        let (omega, epoch, period) = (self.grid.omega(), self.grid.epoch, self.grid.period_max);
        // Σ s·e^{iωt}: only observations with s ≠ 0 contribute (most, for a rare state).
        let weighted: Vec<(f64, f64)> = obs.iter().copied().filter(|o| o.1 != 0.0).collect();
        let states = weighted_sums(&weighted, k, omega, epoch, period);
        let balance = balance_sums(obs, k, omega, epoch, period);
        for (acc, v) in self.states.iter_mut().zip(&states) {
            acc.0 += v.0;
            acc.1 += v.1;
        }
        for (acc, v) in self.balance.iter_mut().zip(&balance) {
            acc.0 += v.0;
            acc.1 += v.1;
        }
        self.sum += obs.iter().map(|o| o.1).sum::<f64>();
        self.count += obs.len() as u64;
        Ok(())
    }

    /// p0, the mean state (0.5 before any observation).
    pub fn mean(&self) -> f64 {
        if self.count == 0 { 0.5 } else { self.sum / self.count as f64 }
    }

    /// Every component of the grid, strongest first (ties: the longer period first).
    pub fn spectrum(&self) -> Vec<Component> {
        let n = self.count.max(1) as f64;
        let p0 = self.mean();
        let mut c: Vec<Component> = (0..self.grid.periods)
            .map(|k| {
                let re = self.states[k].0 - p0 * self.balance[k].0;
                let im = self.states[k].1 - p0 * self.balance[k].1;
                Component {
                    period: self.grid.period(k + 1),
                    amplitude: re.hypot(im) / n,
                    phase: im.atan2(re),
                }
            })
            .collect();
        c.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude).then(b.period.total_cmp(&a.period)));
        c
    }

    /// The `m` strongest components, ready to evaluate.
    pub fn predictor(&self, m: usize) -> Predictor {
        let mut spectrum = self.spectrum();
        spectrum.truncate(m);
        Predictor {
            mean: self.mean(),
            epoch: self.grid.epoch,
            cycle: self.grid.period_max,
            components: spectrum,
        }
    }

    /// p(t) with the model's own order.
    pub fn predict(&self, t: f64) -> f64 {
        self.predictor(self.order).at(t)
    }
}

/// p(t) = p0 + Σ_j 2·A_j·cos(ω_j (t − epoch) − φ_j), clamped to [[`P_MIN`], [`P_MAX`]].
#[derive(Debug, Clone, PartialEq)]
pub struct Predictor {
    /// p0.
    pub mean: f64,
    /// The grid's epoch, seconds.
    pub epoch: f64,
    /// The grid's longest period T, seconds: every component repeats after it.
    pub cycle: f64,
    /// The components used.
    pub components: Vec<Component>,
}

impl Predictor {
    /// t − epoch, reduced to [0, T) (exact; it keeps the angles small and precise).
    pub fn reduce(&self, t: f64) -> f64 {
        reduced(t, self.epoch, self.cycle)
    }
    /// The probability of the state at time `t` (seconds).
    pub fn at(&self, t: f64) -> f64 {
        let dt = self.reduce(t);
        let p = self.components.iter().fold(self.mean, |p, c| p + c.term(dt));
        p.clamp(P_MIN, P_MAX)
    }
}

/// Runs of equally spaced observations at least this long take the closed form of their
/// balance sum.
const MIN_RUN: usize = 64;

/// (t − epoch) reduced to [0, T): e^{iω_k t} has period T for every k, and the reduced angle
/// keeps its precision (an angle of 10⁶ rad loses six digits).
fn reduced(t: f64, epoch: f64, period: f64) -> f64 {
    (t - epoch).rem_euclid(period)
}

/// Σ w·e^{iω_k (t − epoch)} for k = 1..=K over `items` (t, w), in blocks of fixed size (so the
/// result does not depend on the number of threads), in parallel.
fn weighted_sums(items: &[(f64, f64)], k: usize, omega: f64, epoch: f64, period: f64) -> Vec<(f64, f64)> {
    use rayon::prelude::*;
    let partials: Vec<Vec<(f64, f64)>> =
        items.par_chunks(CHUNK).map(|c| weighted_block(c, k, omega, epoch, period)).collect();
    let mut out = vec![(0.0, 0.0); k];
    for p in partials {
        for (acc, v) in out.iter_mut().zip(p) {
            acc.0 += v.0;
            acc.1 += v.1;
        }
    }
    out
}

/// One block: e^{iω_k t} = (e^{iω_1 t})^k, one sine and cosine per observation and a complex
/// product per period, for LANES observations side by side (padding lanes weigh 0).
fn weighted_block(items: &[(f64, f64)], k: usize, omega: f64, epoch: f64, period: f64) -> Vec<(f64, f64)> {
    let mut sr = vec![[0.0f64; LANES]; k];
    let mut si = vec![[0.0f64; LANES]; k];
    for block in items.chunks(LANES) {
        let mut w = [0.0; LANES];
        let mut zr = [1.0; LANES];
        let mut zi = [0.0; LANES];
        for (l, &(t, v)) in block.iter().enumerate() {
            let (sin, cos) = (omega * reduced(t, epoch, period)).sin_cos();
            w[l] = v;
            zr[l] = cos;
            zi[l] = sin;
        }
        let (mut wr, mut wi) = (zr, zi);
        for (r, i) in sr.iter_mut().zip(si.iter_mut()) {
            for l in 0..LANES {
                r[l] += w[l] * wr[l];
                i[l] += w[l] * wi[l];
                let re = wr[l] * zr[l] - wi[l] * zi[l];
                wi[l] = wr[l] * zi[l] + wi[l] * zr[l];
                wr[l] = re;
            }
        }
    }
    sr.iter().zip(&si).map(|(r, i)| (r.iter().sum(), i.iter().sum())).collect()
}

/// Σ e^{iω_k (t − epoch)} over `obs`. A run of L equally spaced times t0, t0 + Δ, … sums in
/// closed form (a Dirichlet kernel): e^{i(a + (L−1)b/2)}·sin(Lb/2)/sin(b/2) with a = ω_k t0,
/// b = ω_k Δ, so a regularly sampled series costs K terms per run instead of K per sample; the
/// rest is summed term by term.
fn balance_sums(obs: &[(f64, f64)], k: usize, omega: f64, epoch: f64, period: f64) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); k];
    let mut singles = Vec::new();
    let n = obs.len();
    let mut i = 0;
    while i < n {
        let mut j = i;
        if i + 1 < n {
            let d = obs[i + 1].0 - obs[i].0;
            j = i + 1;
            while j + 1 < n && ((obs[j + 1].0 - obs[j].0) - d).abs() <= 1e-12 * d.abs() {
                j += 1;
            }
            let len = j - i + 1;
            let a0 = omega * reduced(obs[i].0, epoch, period);
            let b0 = omega * d.rem_euclid(period);
            // Well conditioned unless some ω_k Δ is a multiple of 2π.
            let ok = len >= MIN_RUN && d > 0.0 && (1..=k).all(|m| (m as f64 * b0 / 2.0).sin().abs() > 1e-6);
            if ok {
                let l = len as f64;
                for (m, acc) in out.iter_mut().enumerate() {
                    let m = (m + 1) as f64;
                    let (a, b) = (m * a0, m * b0);
                    let gain = (l * b / 2.0).sin() / (b / 2.0).sin();
                    let (sin, cos) = (a + (l - 1.0) * b / 2.0).sin_cos();
                    acc.0 += gain * cos;
                    acc.1 += gain * sin;
                }
                i = j + 1;
                continue;
            }
        }
        singles.extend(obs[i..=j].iter().map(|o| (o.0, 1.0)));
        i = j + 1;
    }
    for (acc, v) in out.iter_mut().zip(weighted_sums(&singles, k, omega, epoch, period)) {
        acc.0 += v.0;
        acc.1 += v.1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DAY: f64 = 86_400.0;

    fn minutes(days: usize) -> impl Iterator<Item = f64> {
        (0..days * 1440).map(|i| i as f64 * 60.0)
    }

    #[test]
    fn a_pure_daily_sine_is_recovered_with_its_amplitude_and_phase() {
        // s(t) = 0.5 + 0.3·cos(2π t / day − 1.1), sampled every minute for 14 days.
        let obs: Vec<_> = minutes(14).map(|t| (t, 0.5 + 0.3 * (TAU * t / DAY - 1.1).cos())).collect();
        let m = Fremen::fit(PeriodGrid::default(), 1, &obs).unwrap();
        let c = m.spectrum()[0];
        assert!((c.period - DAY).abs() < 1e-9, "{c:?}");
        // 2·A = 0.3: a whole number of periods, so the DFT projects exactly.
        assert!((2.0 * c.amplitude - 0.3).abs() < 1e-9, "{c:?}");
        assert!((c.phase - 1.1).abs() < 1e-9, "{c:?}");
        assert!((m.mean() - 0.5).abs() < 1e-12);
        // Every other component is zero.
        assert!(m.spectrum()[1].amplitude < 1e-9);
        for t in [0.0, 1234.5, 3.3 * DAY] {
            let want = 0.5 + 0.3 * (TAU * t / DAY - 1.1).cos();
            assert!((m.predict(t) - want).abs() < 1e-9);
        }
    }

    #[test]
    fn hand_computed_two_sample_spectrum() {
        // Two samples: s = 1 at t = 0, s = 0 at t = T/2. p0 = 1/2.
        // X_1 = (1/2)·e^0 + (−1/2)·e^{iπ} = 1 → A = 1/2, φ = 0; X_2 = (1/2) − (1/2) = 0.
        let grid = PeriodGrid { period_max: 100.0, periods: 2, epoch: 0.0 };
        let m = Fremen::fit(grid, 1, &[(0.0, 1.0), (50.0, 0.0)]).unwrap();
        let s = m.spectrum();
        assert!((s[0].period - 100.0).abs() < 1e-12 && (s[0].amplitude - 0.5).abs() < 1e-12);
        assert!(s[0].phase.abs() < 1e-12 && s[1].amplitude < 1e-12);
        // p(0) = 1/2 + 2·(1/2)·cos 0 = 1.5, clamped to 0.99; p(25) = 1/2.
        assert_eq!(m.predict(0.0), P_MAX);
        assert!((m.predict(25.0) - 0.5).abs() < 1e-12);
        assert_eq!(m.predict(50.0), P_MIN);
    }

    #[test]
    fn batches_give_the_model_of_all_at_once() {
        // A door-like series: open mornings on weekdays, with noise from a fixed hash.
        let obs: Vec<_> = minutes(21)
            .map(|t| {
                let day = (t / DAY) as usize % 7;
                let hour = (t % DAY) / 3600.0;
                let open = day < 5 && (8.0..12.0).contains(&hour);
                let flip = (t as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 60 == 0;
                (t + 1.45e9, f64::from(u8::from(open != flip)))
            })
            .collect();
        let once = Fremen::fit(PeriodGrid::default(), 3, &obs).unwrap();
        let mut batched = Fremen::new(PeriodGrid::default(), 3).unwrap();
        for part in [&obs[..7], &obs[7..10_000], &obs[10_000..10_001], &obs[10_001..]] {
            batched.add(part).unwrap();
        }
        assert_eq!(once.count, batched.count);
        let (a, b) = (once.spectrum(), batched.spectrum());
        for (x, y) in a.iter().zip(&b).take(10) {
            assert_eq!(x.period, y.period);
            assert!((x.amplitude - y.amplitude).abs() < 1e-12 && (x.phase - y.phase).abs() < 1e-9);
        }
        for t in (0..200).map(|i| 1.45e9 + i as f64 * 7919.0) {
            assert!((once.predict(t) - batched.predict(t)).abs() < 1e-12);
        }
        // A server that subtracts the mean known when each batch arrived (the ROS FremenServer's
        // mistake) gets another spectrum when the batches' means differ.
        let split = 5040; // three and a half days
        let (a1, a2) = (
            Fremen::fit(PeriodGrid::default(), 3, &obs[..split]).unwrap(),
            Fremen::fit(PeriodGrid::default(), 3, &obs[split..]).unwrap(),
        );
        let wrong = |k: usize| {
            let x = |m: &Fremen, c: usize| {
                let (s, b) = (m.states[k], m.balance[k]);
                if c == 0 { s.0 - m.mean() * b.0 } else { s.1 - m.mean() * b.1 }
            };
            (x(&a1, 0) + x(&a2, 0)).hypot(x(&a1, 1) + x(&a2, 1)) / obs.len() as f64
        };
        let right = |k: usize| {
            let p0 = once.mean();
            let (s, b) = (once.states[k], once.balance[k]);
            (s.0 - p0 * b.0).hypot(s.1 - p0 * b.1) / obs.len() as f64
        };
        assert!((wrong(0) - right(0)).abs() > 1e-3, "{} {}", wrong(0), right(0));
    }

    #[test]
    fn closed_form_runs_match_the_term_by_term_sums() {
        // Regular runs with a gap, a jittered stretch and single stray samples.
        let mut obs: Vec<(f64, f64)> = (0..5000).map(|i| (1.45e9 + i as f64 * 60.0, 0.0)).collect();
        obs.extend((0..300).map(|i| (1.46e9 + i as f64 * 60.0 + (i * 17 % 7) as f64, 1.0)));
        obs.extend((0..2000).map(|i| (1.47e9 + i as f64 * 0.1, 0.5)));
        obs.push((1.48e9, 1.0));
        let (k, grid) = (84, PeriodGrid::default());
        let (omega, epoch, period) = (grid.omega(), grid.epoch, grid.period_max);
        let fast = balance_sums(&obs, k, omega, epoch, period);
        let ones: Vec<(f64, f64)> = obs.iter().map(|o| (o.0, 1.0)).collect();
        let slow = weighted_sums(&ones, k, omega, epoch, period);
        for (a, b) in fast.iter().zip(&slow) {
            assert!((a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-8, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn threads_do_not_change_the_sums() {
        let obs: Vec<_> =
            minutes(10).map(|t| (t, f64::from(u8::from(((t / 3600.0) as u64).is_multiple_of(3))))).collect();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let a = one.install(|| Fremen::fit(PeriodGrid::default(), 2, &obs).unwrap());
        let b = Fremen::fit(PeriodGrid::default(), 2, &obs).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let grid = PeriodGrid { periods: 0, ..Default::default() };
        assert!(Fremen::new(grid, 1).is_err());
        let grid = PeriodGrid { period_max: -1.0, ..Default::default() };
        assert!(Fremen::new(grid, 1).is_err());
        // Work and ranges no observation can use are refused before anything is allocated.
        for grid in [
            PeriodGrid { periods: 10_000_000, ..Default::default() },
            PeriodGrid { period_max: 1e-320, ..Default::default() },
            PeriodGrid { epoch: 1e308, ..Default::default() },
        ] {
            assert!(matches!(grid.validate(), Err(TemporalError::Parameter(_))), "{grid:?}");
        }
        let mut m = Fremen::new(PeriodGrid::default(), 1).unwrap();
        assert!(m.add(&[(0.0, 1.5)]).is_err());
        assert!(m.add(&[(f64::NAN, 0.5)]).is_err());
        assert_eq!(m.count, 0);
    }
}
