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

pub use expert::{Expert, ExpertStyle};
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

/// The demonstration as CSV text: `t` and [`DEMO_COLUMNS`](crate::learn::DEMO_COLUMNS).
pub fn to_csv(rows: &[DemoRow]) -> String {
    let mut s = String::from("t,");
    s += &crate::learn::DEMO_COLUMNS.join(",");
    s.push('\n');
    for r in rows {
        let (a, b) = (r.target, r.follower);
        s += &format!(
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            r.t, a.x, a.y, a.heading, b.x, b.y, b.heading
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::{FitOptions, Frame, PoseFeatures};

    fn demo(seed: u64) -> (GridSpace, Vec<DemoRow>) {
        let scene = crate::scenes::apartment(0.1).unwrap();
        let cfg = SimConfig { steps: 1500, seed, ..Default::default() };
        let rows = simulate(&scene.grid, Pose2::new(3.0, 2.5, 0.0), Pose2::new(1.3, 2.5, 0.0), &cfg).unwrap();
        (scene.grid, rows)
    }

    #[test]
    fn same_seed_same_demonstration() {
        let (_, a) = demo(4);
        let (_, b) = demo(4);
        assert_eq!(to_csv(&a), to_csv(&b));
        let (_, c) = demo(5);
        assert_ne!(to_csv(&a), to_csv(&c));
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

    /// The situational expert keeps closer where the target's place is narrow than where it is
    /// open, and the paper's expert does not care.
    #[test]
    fn the_situational_expert_keeps_closer_in_narrow_places() {
        let scene = crate::scenes::apartment(0.1).unwrap();
        let floor = Floor::new(scene.grid.clone(), SimConfig::default().radius);
        let gap = |expert: ExpertStyle| {
            let (mut narrow, mut open) = (Vec::new(), Vec::new());
            for seed in 0..3 {
                let cfg = SimConfig { steps: 1500, seed, expert, ..Default::default() };
                let rows =
                    simulate(&scene.grid, Pose2::new(3.0, 2.5, 0.0), Pose2::new(1.3, 2.5, 0.0), &cfg).unwrap();
                for r in rows.iter().skip(50) {
                    let o = Expert::openness(&floor, r.target.position());
                    let d = r.target.position().dist(r.follower.position());
                    if o < 0.3 {
                        narrow.push(d);
                    } else if o > 0.9 {
                        open.push(d);
                    }
                }
            }
            assert!(narrow.len() > 100 && open.len() > 100, "{} narrow, {} open", narrow.len(), open.len());
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            eprintln!("{expert:?}: narrow {:.2} ({}) open {:.2} ({})", mean(&narrow), narrow.len(), mean(&open), open.len());
            mean(&open) - mean(&narrow)
        };
        let (situational, paper) = (gap(ExpertStyle::Situational), gap(ExpertStyle::Paper));
        assert!(situational > 0.25, "open minus narrow: {situational:.2} m");
        assert!(situational > paper + 0.15, "situational {situational:.2} m, paper {paper:.2} m");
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
