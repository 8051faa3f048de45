//! Goals that anticipate people: β chosen for [t, t + h], not only for t.
//!
//! Following a walking person, a goal that is good *now* leaves the band as she walks on, and
//! the loop must choose again: on a scanned office floor that is a new β every second or so,
//! and on nav2's warehouse map, where the nearest good cell is at the band's far edge, every
//! other tick; each one is a new goal for the navigation stack. With a [`Horizon`], the loop
//! predicts where the people will be at t + τ_k, τ_k = k·h/K for k = 1..K (a [`MotionModel`]:
//! constant velocity by default, with a spread that grows with τ), evaluates the affordances
//! of every candidate area for those predicted states, and gives each candidate its expected
//! A_E at every instant, E[A_E(a; s_E(t + τ_k))]. The expectation over a prediction's spread
//! σ(τ) along the direction of motion is taken at three sigma points (the mean and ±√3σ,
//! weights 2/3, 1/6, 1/6: exact for a quadratic in the position).
//!
//! What the loop reads of it is how long each candidate stays good: T(a), the last τ_k up to
//! which every instant keeps E[A_E] at or above the selection's threshold (0 when it leaves
//! before τ_1, h when it never leaves). Candidates are the areas admissible *now* (A_E ≥ the
//! threshold, not cropped), so β is inside the band at t. A fresh β is chosen only among the
//! candidates that last longest, or, with the robot's speed v known ([`Horizon::robot_speed`]),
//! among those where the robot would stay longest while β lasts, T(a) − d(a)/v
//! ([`Horizon::eligible`]), by the selection's own criterion on the present maps; β is kept while it is admissible now, and the switch margin δ compares
//! present gains, as without a horizon. So the loop re-goals the navigation stack about once
//! per crossing of the band by the longest-lasting area instead of once per crossing by
//! whichever area the criterion liked; with a person standing, every candidate lasts h and
//! the choice is the present one.

use crate::error::Error;
use crate::geom::{Point2, Pose2};
use crate::pipeline::Config;
use crate::space::{AreaId, Space};
use crate::state::{Entity, EntityKind, Task, WorldState};
use rayon::prelude::*;

/// How far ahead β is scored (see the module docs). `seconds = 0` turns anticipation off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizon {
    /// h, seconds, in [0, 30].
    pub seconds: f64,
    /// K: predicted instants in (t, t + h], in 1..=20.
    pub steps: usize,
    /// v, the robot's speed, m/s, in (0, 10], when known: a fresh β is then one of the
    /// candidates where the robot would stay longest while β is still admissible,
    /// T(a) − d(a)/v with d the straight-line distance from the robot (within `slack`), not
    /// the longest lasting, which with a person as fast as the band is wide is the band's edge
    /// nearest her, where the robot arrives and then waits while she walks on. `None`: the
    /// longest lasting.
    pub robot_speed: Option<f64>,
    /// How far below the best T(a) − d(a)/v a fresh β may be, seconds, in [0, 30]; 0.05 by
    /// default (docs/benchmarks.md, "Goals that anticipate people").
    pub slack: f64,
}

impl Default for Horizon {
    /// Off (h = 0), with K = 5, no robot speed, a slack of 0.05 s.
    fn default() -> Self {
        Self { seconds: 0.0, steps: 5, robot_speed: None, slack: 0.05 }
    }
}

impl Horizon {
    /// h seconds ahead, K = 5.
    pub fn ahead(seconds: f64) -> Self {
        Self { seconds, ..Self::default() }
    }
    /// Whether β is scored ahead at all.
    pub fn is_on(&self) -> bool {
        self.seconds > 0.0
    }
    /// Checks h ∈ [0, 30] s, K ∈ 1..=20, v ∈ (0, 10] m/s and the slack in [0, 30] s.
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        let check =
            |what, ok, expected, value| crate::ParamError::check("horizon", what, ok, expected, value);
        check("seconds", (0.0..=30.0).contains(&self.seconds), "in [0, 30]", self.seconds)?;
        check("steps", (1..=20).contains(&self.steps), "in 1..=20", self.steps as f64)?;
        check("slack", (0.0..=30.0).contains(&self.slack), "in [0, 30]", self.slack)?;
        match self.robot_speed {
            Some(v) => check("robot_speed", v > 0.0 && v <= 10.0, "in (0, 10]", v),
            None => Ok(()),
        }
    }

    /// Which candidates a fresh β may be, given how long each lasts (`lasting`, T(a)) and its
    /// distance from the robot (`distance`, d(a), metres): those of the longest T, or, with
    /// the robot's speed known, those within the slack of the longest T(a) − d(a)/v.
    pub fn eligible(&self, lasting: &[f64], distance: &[f64]) -> Vec<bool> {
        let best_of = |score: &[f64]| score.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if let Some(v) = self.robot_speed {
            let score: Vec<f64> = lasting.iter().zip(distance).map(|(t, d)| t - d / v).collect();
            let best = best_of(&score);
            // A robot that reaches no candidate while it lasts falls back on the longest.
            if best > 0.0 {
                return score.iter().map(|&s| s >= best - self.slack).collect();
            }
        }
        let best = best_of(lasting);
        lasting.iter().map(|&t| t >= best).collect()
    }
}

/// Where a person will be: a predictor of positions over the horizon.
pub trait MotionModel: Send + Sync {
    /// The mean position of `e` `tau` seconds after `now`, the unit direction along which the
    /// prediction spreads, and its standard deviation σ(τ) there, metres.
    fn predict(&self, e: &Entity, now: f64, tau: f64) -> (Point2, Point2, f64);
}

/// Constant velocity: p(t + τ) = p(t) + v·τ, with σ(τ) = `spread`·τ along the direction of
/// motion. The velocity is the entity's own (from its track or the tracker), or, with
/// `smoothing` > 0 and a history, the least-squares slope of its positions over the last
/// `smoothing` seconds (the present position included), which a noisy tracker needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantVelocity {
    /// Growth of the spread, metres per second of look-ahead. The default, 0.2 m/s, is the
    /// spread of the along-track errors of this predictor on the ETH/UCY walkers at 2.4 s
    /// (0.19 m/s over the five scenes, 0.10–0.38 per scene; `examples/pedestrian_prediction`).
    pub spread: f64,
    /// Seconds of history the velocity is fitted over; 0: the entity's velocity.
    pub smoothing: f64,
}

impl Default for ConstantVelocity {
    fn default() -> Self {
        Self { spread: 0.2, smoothing: 0.0 }
    }
}

impl ConstantVelocity {
    /// The velocity this model predicts with.
    pub fn velocity(&self, e: &Entity, now: f64) -> Point2 {
        if self.smoothing <= 0.0 {
            return e.velocity;
        }
        let pts: Vec<(f64, Point2)> = e
            .history
            .iter()
            .copied()
            .filter(|(t, _)| now - t <= self.smoothing + 1e-9 && *t < now)
            .chain(std::iter::once((now, e.pose.position())))
            .collect();
        if pts.len() < 2 {
            return e.velocity;
        }
        let n = pts.len() as f64;
        let tm = pts.iter().map(|p| p.0).sum::<f64>() / n;
        let (xm, ym) =
            (pts.iter().map(|p| p.1.x).sum::<f64>() / n, pts.iter().map(|p| p.1.y).sum::<f64>() / n);
        let stt: f64 = pts.iter().map(|p| (p.0 - tm).powi(2)).sum();
        if stt <= 0.0 {
            return e.velocity;
        }
        let sx: f64 = pts.iter().map(|p| (p.0 - tm) * (p.1.x - xm)).sum();
        let sy: f64 = pts.iter().map(|p| (p.0 - tm) * (p.1.y - ym)).sum();
        Point2::new(sx / stt, sy / stt)
    }
}

impl MotionModel for ConstantVelocity {
    fn predict(&self, e: &Entity, now: f64, tau: f64) -> (Point2, Point2, f64) {
        let v = self.velocity(e, now);
        let p = e.pose.position();
        let speed = v.norm();
        let dir = if speed > 1e-9 {
            Point2::new(v.x / speed, v.y / speed)
        } else {
            Point2::new(e.pose.heading.cos(), e.pose.heading.sin())
        };
        (Point2::new(p.x + v.x * tau, p.y + v.y * tau), dir, self.spread * tau)
    }
}

/// Slowest speed, m/s, at which a person is predicted to move; slower ones stay where they are.
const MOVING: f64 = 0.05;

/// Whether someone in `state` walks: a person at [`MOVING`] or faster. Without one, every
/// predicted state is the present one and the horizon changes nothing.
pub fn anyone_moving(state: &WorldState) -> bool {
    state.entities().iter().any(moves)
}

fn moves(e: &Entity) -> bool {
    e.kind == EntityKind::Person && e.speed() > MOVING
}

/// The predicted states of the horizon: per instant k = 1..=K, the sigma-point states with
/// their weights.
pub fn predicted_states(
    state: &WorldState,
    horizon: &Horizon,
    model: &dyn MotionModel,
) -> Result<Vec<Vec<(WorldState, f64)>>, Error> {
    let now = state.time();
    let mut instants = Vec::with_capacity(horizon.steps);
    for k in 1..=horizon.steps {
        let tau = horizon.seconds * k as f64 / horizon.steps as f64;
        let movers: Vec<(usize, Point2, Point2, f64)> = state
            .entities()
            .iter()
            .enumerate()
            .filter(|(_, e)| moves(e))
            .map(|(i, e)| {
                let (p, dir, sigma) = model.predict(e, now, tau);
                (i, p, dir, sigma)
            })
            .collect();
        let spread = movers.iter().any(|m| m.3 > 0.0);
        let points: &[(f64, f64)] = if spread {
            &[(0.0, 2.0 / 3.0), (3f64.sqrt(), 1.0 / 6.0), (-(3f64.sqrt()), 1.0 / 6.0)]
        } else {
            &[(0.0, 1.0)]
        };
        let mut at = Vec::with_capacity(points.len());
        for &(z, w) in points {
            let mut entities = state.entities().to_vec();
            for &(i, p, dir, sigma) in &movers {
                let e = &mut entities[i];
                let q = Point2::new(p.x + dir.x * z * sigma, p.y + dir.y * z * sigma);
                let heading = e.velocity.y.atan2(e.velocity.x);
                e.history.push((now, e.pose.position()));
                e.pose = Pose2::new(q.x, q.y, heading);
            }
            at.push((WorldState::new(now + tau, entities, state.tasks().to_vec())?, w));
        }
        instants.push(at);
    }
    Ok(instants)
}

/// The expected A_E of some candidate areas at the instants of a horizon ([`anticipate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Ahead {
    /// τ_k, seconds after t, k = 1..=K.
    pub taus: Vec<f64>,
    /// Per instant k, per candidate j: E[A_E(a_j; s_E(t + τ_k))].
    pub expected: Vec<Vec<f32>>,
}

impl Ahead {
    /// T per candidate: the last τ_k up to which every instant keeps the expected A_E at or
    /// above `threshold` (0 when the first instant is below it).
    pub fn lasting(&self, threshold: f32) -> Vec<f64> {
        let n = self.expected.first().map_or(0, Vec::len);
        (0..n)
            .map(|j| {
                let mut last = 0.0;
                for (tau, values) in self.taus.iter().zip(&self.expected) {
                    if values[j] < threshold {
                        break;
                    }
                    last = *tau;
                }
                last
            })
            .collect()
    }
}

/// The expected A_E of the `candidates` at every instant of the horizon (see the module docs):
/// the layers of `config` are evaluated against their tasks (`task` for the unbound ones) in
/// every predicted state, only at the candidates.
pub fn anticipate(
    config: &Config,
    space: &dyn Space,
    state: &WorldState,
    task: &Task,
    horizon: &Horizon,
    model: &dyn MotionModel,
    candidates: &[AreaId],
) -> Result<Ahead, Error> {
    let taus: Vec<f64> =
        (1..=horizon.steps).map(|k| horizon.seconds * k as f64 / horizon.steps as f64).collect();
    if candidates.is_empty() {
        return Ok(Ahead { expected: vec![Vec::new(); taus.len()], taus });
    }
    let instants = predicted_states(state, horizon, model)?;
    // The disc that holds every candidate, so that evaluators can restrict their work to it.
    let centres: Vec<Point2> = candidates.iter().map(|&a| space.centre(a)).collect();
    let n = centres.len() as f64;
    let mid = Point2::new(
        centres.iter().map(|c| c.x).sum::<f64>() / n,
        centres.iter().map(|c| c.y).sum::<f64>() / n,
    );
    let radius = centres.iter().map(|c| c.dist(mid)).fold(0.0, f64::max) + 1e-6;
    let expected: Vec<Vec<f32>> = instants
        .par_iter()
        .map(|points| -> Result<Vec<f32>, Error> {
            let mut sum = vec![0.0f64; candidates.len()];
            for (s, w) in points {
                let mut evals = Vec::with_capacity(config.layers.len());
                for l in &config.layers {
                    let ctx = crate::affordance::Context { space, state: s, task: l.task_or(task) };
                    let mut e = l.affordance.prepare(&ctx)?;
                    e.restrict(mid, radius);
                    evals.push(e);
                }
                let mut buf = vec![0.0f32; evals.len()];
                for (j, (&a, &c)) in candidates.iter().zip(&centres).enumerate() {
                    for (b, e) in buf.iter_mut().zip(&evals) {
                        *b = e.value(a, c);
                    }
                    sum[j] += w * config.phi.combine(&buf, config.unknown) as f64;
                }
            }
            Ok(sum.into_iter().map(|v| v as f32).collect())
        })
        .collect::<Result<_, _>>()?;
    Ok(Ahead { taus, expected })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::affordance::DistanceBand;
    use crate::pipeline::Layer;
    use crate::space::{GridSpace, Occupancy, UnknownPolicy};
    use crate::state::TaskKind;

    #[test]
    fn constant_velocity_predicts_and_smooths() {
        let mut e =
            Entity::new("a", EntityKind::Person, Pose2::new(2.0, 0.0, 0.0)).moving(Point2::new(1.0, 0.0));
        let m = ConstantVelocity::default();
        let (p, dir, s) = m.predict(&e, 10.0, 2.0);
        assert_eq!((p.x, p.y, dir.x, s), (4.0, 0.0, 1.0, 0.4));
        // A history at 0.5 m/s along y gives that velocity when smoothing reads it.
        e.history = vec![(9.0, Point2::new(2.0, -0.5)), (9.5, Point2::new(2.0, -0.25))];
        let v = ConstantVelocity { smoothing: 1.0, ..m }.velocity(&e, 10.0);
        assert!((v.x).abs() < 1e-12 && (v.y - 0.5).abs() < 1e-12, "{v:?}");
        assert!(Horizon { seconds: 31.0, ..Horizon::default() }.validate().is_err());
        assert!(Horizon { steps: 0, ..Horizon::ahead(1.0) }.validate().is_err());
        assert!(Horizon { robot_speed: Some(0.0), ..Horizon::ahead(1.0) }.validate().is_err());
        assert!(Horizon { slack: f64::NAN, ..Horizon::ahead(1.0) }.validate().is_err());
        // Without a speed, the longest lasting; with one, the longest time at β: a candidate
        // lasting 2 s 1.5 m away (0.5 s there at 1 m/s) loses to one lasting 1 s beside the
        // robot (1 s there).
        let (lasting, distance) = ([2.0, 1.0, 0.5], [1.5, 0.0, 0.0]);
        assert_eq!(Horizon::ahead(2.5).eligible(&lasting, &distance), [true, false, false]);
        let h = Horizon { robot_speed: Some(1.0), ..Horizon::ahead(2.5) };
        assert_eq!(h.eligible(&lasting, &distance), [false, true, false]);
        let h = Horizon { slack: 0.6, ..h };
        assert_eq!(h.eligible(&lasting, &distance), [true, true, true]);
        // Reaching none in time (0.1 m/s): the longest lasting.
        let slow = Horizon { robot_speed: Some(0.1), ..h };
        assert_eq!(slow.eligible(&[2.0, 1.0], &[1.5, 0.5]), [true, false]);
    }

    #[test]
    fn areas_ahead_of_a_walker_last_longer() {
        let g = GridSpace::new(
            40,
            20,
            0.25,
            Point2::new(0.0, 0.0),
            vec![Occupancy::Free; 800],
            UnknownPolicy::Lethal,
        )
        .unwrap();
        let walker =
            Entity::new("a", EntityKind::Person, Pose2::new(5.0, 2.5, 0.0)).moving(Point2::new(1.0, 0.0));
        let task = Task::new(TaskKind::Follow, "a");
        let state = WorldState::new(0.0, vec![walker], vec![task.clone()]).unwrap();
        let config = Config::new(vec![Layer::new("d", DistanceBand { min: 1.0, max: 2.0, soft: 0.0 })]);
        // Cells (0.25 m) centred 1.375 m, 0.875 m and 1.875 m behind her: walking on at 1 m/s,
        // the first leaves the band (2 m) after τ = 0.5 s; the second, too near now, is in it
        // from 0.25 s to 1 s; the third leaves at once.
        let at = |x: f64| g.locate(Point2::new(x + 0.01, 2.5 + 0.01)).unwrap();
        let h = Horizon { seconds: 2.0, steps: 8, ..Horizon::default() };
        let model = ConstantVelocity { spread: 0.0, smoothing: 0.0 };
        let cells = [at(3.5), at(4.0), at(3.0)];
        let ahead = anticipate(&config, &g, &state, &task, &h, &model, &cells).unwrap();
        assert_eq!(ahead.taus.len(), 8);
        assert_eq!(ahead.lasting(0.5), vec![0.5, 1.0, 0.0]);
        // Standing still: every area in the band lasts the whole horizon.
        let still = Entity::new("a", EntityKind::Person, Pose2::new(5.0, 2.5, 0.0));
        let still = WorldState::new(0.0, vec![still], vec![task.clone()]).unwrap();
        let ahead = anticipate(&config, &g, &still, &task, &h, &model, &[at(3.5), at(3.0)]).unwrap();
        assert_eq!(ahead.lasting(0.5), vec![2.0, 2.0]);
        // The spread blurs the band's edges: 0.875 m behind her, at τ = 1 s (1.875 m, inside
        // the band) the expectation over σ = 0.5 m is below 1.
        let sharp = anticipate(&config, &g, &state, &task, &h, &model, &[at(4.0)]).unwrap();
        let spread = ConstantVelocity { spread: 0.5, smoothing: 0.0 };
        let blurred = anticipate(&config, &g, &state, &task, &h, &spread, &[at(4.0)]).unwrap();
        assert_eq!(sharp.expected[3][0], 1.0);
        assert!(blurred.expected[3][0] < 1.0, "{:?}", blurred.expected);
    }
}
