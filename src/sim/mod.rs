//! The simulator of the following experiment (paper, section 5): two robots in a 2-D world,
//! one navigating at random, the other driven by a simulated expert who follows it.
//!
//! | file | what |
//! | --- | --- |
//! | `floor.rs` | the occupancy grid as disc-shaped bodies see it: continuous collisions, the cells planners may use |
//! | `unicycle.rs` | unicycle kinematics at a fixed time step, stopped by the floor |
//! | `target.rs` | the target: random reachable waypoints, planned with stam's A*, pure pursuit, stops and turns |
//! | `expert.rs` | the expert follower: between d_min and d_max, mostly behind and facing the target, with a reaction delay, joystick noise and lags |
//!
//! [`simulate`] records one demonstration: t, target pose, follower pose at every step, the rows
//! `stam learn fit --frame target` reads. Every random choice comes from one ChaCha seed.

mod expert;
mod floor;
mod target;
mod unicycle;

pub use expert::{Expert, ExpertStyle, situational_spot};
pub use floor::Floor;
pub use target::Wanderer;
pub use unicycle::Unicycle;

use crate::error::ParamError;
use crate::geom::{Point2, Pose2};
use crate::space::GridSpace;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Parameters of a simulated demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Time step, seconds.
    pub dt: f64,
    /// Steps to record.
    pub steps: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Closest the expert lets the target come, metres.
    pub d_min: f64,
    /// Farthest the expert lets the target get, metres.
    pub d_max: f64,
    /// The expert's reaction delay, seconds.
    pub reaction: f64,
    /// Standard deviation of the expert's joystick noise (fraction of the command).
    pub noise: f64,
    /// Chance per second that the expert lags (stops reacting for 0.5–1.5 s).
    pub lag_rate: f64,
    /// The target's top speed, m/s.
    pub target_speed: f64,
    /// Robot radius for collisions and planning, metres.
    pub radius: f64,
    /// How the expert chooses its spot.
    pub expert: ExpertStyle,
}

impl Default for SimConfig {
    /// 10 Hz, 1.2–2.0 m following (human following studies), 0.4 s reaction, 10 % noise,
    /// a lag every 20 s on average, target at up to 0.6 m/s, 0.18 m robots, the paper's expert.
    fn default() -> Self {
        Self {
            dt: 0.1,
            steps: 1000,
            seed: 0,
            d_min: 1.2,
            d_max: 2.0,
            reaction: 0.4,
            noise: 0.1,
            lag_rate: 0.05,
            target_speed: 0.6,
            radius: 0.18,
            expert: ExpertStyle::Paper,
        }
    }
}

impl SimConfig {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ParamError> {
        let check = |what, ok, expected, value| ParamError::check("simulation", what, ok, expected, value);
        check("dt", self.dt.is_finite() && self.dt > 0.0 && self.dt <= 1.0, "in (0, 1] seconds", self.dt)?;
        check("steps", self.steps > 0, "at least 1", self.steps as f64)?;
        check("d_min", self.d_min.is_finite() && self.d_min > 0.0, "finite and > 0", self.d_min)?;
        check("d_max", self.d_max.is_finite() && self.d_max >= self.d_min, "finite and ≥ d_min", self.d_max)?;
        check(
            "reaction",
            self.reaction.is_finite() && self.reaction >= 0.0,
            "finite and ≥ 0",
            self.reaction,
        )?;
        check("noise", self.noise.is_finite() && self.noise >= 0.0, "finite and ≥ 0", self.noise)?;
        check(
            "lag_rate",
            self.lag_rate.is_finite() && self.lag_rate >= 0.0,
            "finite and ≥ 0",
            self.lag_rate,
        )?;
        check(
            "target_speed",
            self.target_speed.is_finite() && self.target_speed > 0.0,
            "finite and > 0",
            self.target_speed,
        )?;
        check("radius", self.radius.is_finite() && self.radius >= 0.0, "finite and ≥ 0", self.radius)
    }
}

/// One recorded step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DemoRow {
    /// Time, seconds.
    pub t: f64,
    /// The target's pose.
    pub target: Pose2,
    /// The follower's pose.
    pub follower: Pose2,
    /// The target's velocity (its speed along its heading), m/s: what s_E(t) knows of its
    /// motion.
    pub target_velocity: Point2,
}

/// Runs one demonstration on `grid` from the two start poses.
pub fn simulate(
    grid: &GridSpace,
    target: Pose2,
    follower: Pose2,
    cfg: &SimConfig,
) -> Result<Vec<DemoRow>, ParamError> {
    cfg.validate()?;
    let floor = Floor::new(grid.clone(), cfg.radius);
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut wanderer = Wanderer::new(Unicycle::new(target));
    let mut expert = Expert::new(Unicycle::new(follower), cfg, &mut rng);
    let mut rows = Vec::with_capacity(cfg.steps);
    for k in 0..cfg.steps {
        let t = k as f64 * cfg.dt;
        let (p, v) = (wanderer.body.pose, wanderer.body.v);
        let target_velocity = Point2::new(v * p.heading.cos(), v * p.heading.sin());
        rows.push(DemoRow { t, target: p, follower: expert.body.pose, target_velocity });
        wanderer.step(&floor, cfg, &mut rng);
        expert.step(&floor, wanderer.body.pose, cfg, &mut rng);
    }
    Ok(rows)
}

/// The target of step `k` of a demonstration as s_E(t) knows it: an entity `"target"` with its
/// pose, its velocity and the positions of the steps of the last `horizon` seconds (one step
/// more, so that the step exactly `horizon` back is in it whatever the rounding of t).
pub fn target_entity(rows: &[DemoRow], k: usize, horizon: f64) -> crate::state::Entity {
    use crate::state::{Entity, EntityKind};
    let r = rows[k];
    let dt = if k > 0 { r.t - rows[k - 1].t } else { 0.0 };
    let from = rows[..k].partition_point(|p| p.t < r.t - horizon - 1.5 * dt);
    Entity {
        history: rows[from..k].iter().map(|p| (p.t, p.target.position())).collect(),
        ..Entity::new("target", EntityKind::Robot, r.target).moving(r.target_velocity)
    }
}

/// The demonstration as CSV text: `t`, [`DEMO_COLUMNS`](crate::learn::DEMO_COLUMNS), then one
/// column per context feature of the target on `space`
/// ([`ContextFeature::NAMES`](crate::learn::ContextFeature::NAMES)), for `stam learn fit
/// --features`.
pub fn to_csv(rows: &[DemoRow], space: &dyn crate::space::Space) -> String {
    use crate::learn::ContextFeature;
    use std::fmt::Write;
    let mut s = String::from("t,");
    s += &crate::learn::DEMO_COLUMNS.join(",");
    for name in ContextFeature::NAMES {
        s.push(',');
        s += name;
    }
    s.push('\n');
    for (k, r) in rows.iter().enumerate() {
        let (a, b) = (r.target, r.follower);
        let _ = write!(
            s,
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            r.t, a.x, a.y, a.heading, b.x, b.y, b.heading
        );
        let target = target_entity(rows, k, ContextFeature::HORIZON);
        for v in crate::learn::context_values(&ContextFeature::ALL, space, &target, r.t) {
            let _ = write!(s, ",{v:.6}");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::{FitOptions, Frame, PoseFeatures};
    use std::f64::consts::PI;

    fn demo(seed: u64) -> (GridSpace, Vec<DemoRow>) {
        let scene = crate::scenes::apartment(0.1).unwrap();
        let cfg = SimConfig { steps: 1500, seed, ..Default::default() };
        let rows = simulate(&scene.grid, Pose2::new(3.0, 2.5, 0.0), Pose2::new(1.3, 2.5, 0.0), &cfg).unwrap();
        (scene.grid, rows)
    }

    #[test]
    fn same_seed_same_demonstration() {
        let (g, a) = demo(4);
        let (_, b) = demo(4);
        assert_eq!(to_csv(&a, &g), to_csv(&b, &g));
        let (_, c) = demo(5);
        assert_ne!(to_csv(&a, &g), to_csv(&c, &g));
    }

    #[test]
    fn robots_stay_off_walls_and_the_expert_keeps_the_band() {
        let (grid, rows) = demo(1);
        let floor = Floor::new(grid, SimConfig::default().radius);
        let moved = rows.first().unwrap().target.position().dist(rows.last().unwrap().target.position());
        let travelled: f64 =
            rows.windows(2).map(|w| w[0].target.position().dist(w[1].target.position())).sum();
        assert!(travelled > 20.0, "the target wanders: {travelled} m ({moved} m net)");
        let mut in_band = 0;
        for r in &rows {
            for p in [r.target.position(), r.follower.position()] {
                assert!(floor.clearance(p, 1.0) > 0.0, "in a wall at {p:?}");
            }
            let d = r.target.position().dist(r.follower.position());
            in_band += usize::from((1.0..=2.6).contains(&d));
        }
        let share = in_band as f64 / rows.len() as f64;
        assert!(share > 0.6, "the expert keeps 1.0–2.6 m only {:.0} % of the time", 100.0 * share);
    }

    #[test]
    fn the_situational_rule_is_close_behind_in_narrow_ways_and_far_aside_in_the_open() {
        let cfg = SimConfig::default();
        let (d, b) = situational_spot(1.2, 0.0, 1.0, &cfg);
        assert!((d - 0.75 * cfg.d_min).abs() < 1e-12 && (b - PI).abs() < 1e-12, "{d} {b}");
        let (d, b) = situational_spot(6.0, 0.5, -1.0, &cfg);
        assert!((d - (cfg.d_max + 0.5)).abs() < 1e-12 && (b - (PI + 0.7)).abs() < 1e-12, "{d} {b}");
        // Half way between narrow and open.
        let (d, _) = situational_spot(2.8, 0.0, 1.0, &cfg);
        assert!((d - 0.5 * (0.75 * cfg.d_min + cfg.d_max)).abs() < 1e-12, "{d}");
    }

    /// Behind a target walking straight at 0.6 m/s, the situational expert settles close in a
    /// corridor and far in a hall, as its rule says; the paper's expert keeps the same band in
    /// both.
    #[test]
    fn the_situational_rule_shows_in_what_the_expert_does() {
        let way = |width: usize| {
            let wall = "#".repeat(400);
            let mut rows = vec![wall.clone()];
            rows.extend((0..width).map(|_| format!("#{}#", ".".repeat(398))));
            rows.push(wall);
            let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
            GridSpace::from_ascii(&rows, 0.1, Point2::default(), ".", "").unwrap()
        };
        let settled = |grid: &GridSpace, expert: ExpertStyle| {
            let cfg = SimConfig { expert, lag_rate: 0.0, seed: 3, ..Default::default() };
            let floor = Floor::new(grid.clone(), cfg.radius);
            let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
            let y = 0.05 * grid.height() as f64;
            let mut e = Expert::new(Unicycle::new(Pose2::new(1.0, y, 0.0)), &cfg, &mut rng);
            let mut ranges = Vec::new();
            for k in 0..600 {
                let target = Pose2::new(2.5 + 0.06 * k as f64, y, 0.0);
                e.step(&floor, target, &cfg, &mut rng);
                if k >= 300 {
                    ranges.push(target.position().dist(e.body.pose.position()));
                }
            }
            ranges.iter().sum::<f64>() / ranges.len() as f64
        };
        let (corridor, hall) = (way(12), way(80));
        let (narrow, open) =
            (settled(&corridor, ExpertStyle::Situational), settled(&hall, ExpertStyle::Situational));
        // Rule plus what 0.4 s of reaction delay adds at 0.6 m/s.
        let want = |w: f64| situational_spot(w, 0.6, 1.0, &SimConfig::default()).0 + 0.4 * 0.6;
        assert!((narrow - want(1.2)).abs() < 0.3, "corridor: {narrow:.2} m, the rule {:.2} m", want(1.2));
        assert!((open - want(6.0)).abs() < 0.4, "hall: {open:.2} m, the rule {:.2} m", want(6.0));
        let paper = (settled(&corridor, ExpertStyle::Paper), settled(&hall, ExpertStyle::Paper));
        // `cargo test --lib the_situational_rule_shows -- --nocapture` prints what
        // docs/experiments.md quotes.
        eprintln!(
            "situational: corridor {narrow:.2} m (rule {:.2}), hall {open:.2} m (rule {:.2}); paper: {:.2} / {:.2} m",
            want(1.2),
            want(6.0),
            paper.0,
            paper.1
        );
        assert!((paper.0 - paper.1).abs() < 0.3, "paper's expert: {paper:?}");
    }

    #[test]
    fn demonstrations_teach_following() {
        let (_, rows) = demo(2);
        let x: Vec<f64> =
            rows.iter().skip(50).flat_map(|r| Frame::Target.features(r.target, r.follower)).collect();
        let sel = crate::learn::select_by_bic(&x, 4, 4, &FitOptions::new(1)).unwrap();
        let pos = sel.model.marginal(&[0, 1]).unwrap();
        // The learned spot is behind the target (x < 0 in its frame), about 1–2.5 m away.
        let m = pos.mean();
        assert!(m[0] < -0.8 && m[0] > -2.6 && m[1].abs() < 0.8, "mean follower position {m:?}");
    }

    #[test]
    fn bad_parameters_are_errors() {
        let grid = crate::scenes::apartment(0.1).unwrap().grid;
        let bad = SimConfig { d_min: 2.5, d_max: 2.0, ..Default::default() };
        assert!(simulate(&grid, Pose2::new(3.0, 2.5, 0.0), Pose2::new(1.3, 2.5, 0.0), &bad).is_err());
        let bad = SimConfig { dt: 0.0, ..Default::default() };
        assert!(bad.validate().is_err());
    }
}
