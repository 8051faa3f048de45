//! What a run of the live loop did, for `stam play`'s summary: how often β changed, how long
//! each β lasted, and how far the robot (and β) stayed from the band of distances the primary
//! task asks for.

use super::Tick;
use super::social::{Social, SocialFigures};
use crate::geom::{Point2, Pose2};
use crate::pipeline::Config;
use crate::state::{Task, WorldState};
use serde::Serialize;

/// The band of distances to the primary task's target that `config` asks for: the first
/// layer evaluated against `primary` whose affordance is a band ([`crate::affordance::Affordance::distance_band`]).
pub fn band_of(config: &Config, primary: &Task) -> Option<(f64, f64)> {
    config
        .layers
        .iter()
        .filter(|l| l.task_or(primary).same(primary))
        .find_map(|l| l.affordance.distance_band())
}

/// How far `d` is outside [min, max] (0 inside).
fn outside((min, max): (f64, f64), d: f64) -> f64 {
    (min - d).max(d - max).max(0.0)
}

/// Figures of a run, accumulated tick by tick ([`RunSummary::observe`]).
#[derive(Debug, Clone, Default)]
pub struct RunSummary {
    ticks: usize,
    first: Option<f64>,
    last: f64,
    with_goal: usize,
    switches: usize,
    /// When the current β was chosen.
    since: Option<f64>,
    lifetimes: Vec<f64>,
    robot_errors: Vec<f64>,
    goal_errors: Vec<f64>,
    lowest: Option<f32>,
    social: Social,
}

/// The figures, as reported.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Figures {
    /// Ticks.
    pub ticks: usize,
    /// Seconds from the first tick to the last.
    pub seconds: f64,
    /// Ticks with a goal.
    pub ticks_with_goal: usize,
    /// Times β changed to another area or was lost after the first tick.
    pub goal_switches: usize,
    /// `goal_switches` per minute of the run.
    pub switches_per_minute: f64,
    /// How long a β stayed, seconds: mean over every β of the run (the last one until the end).
    pub mean_goal_lifetime_s: f64,
    /// The band of distances to the primary target, metres, when the task has one.
    pub band: Option<(f64, f64)>,
    /// Mean over the ticks of how far the robot is outside the band, metres.
    pub robot_band_error_m: Option<f64>,
    /// Mean over the ticks with a goal of how far β is outside the band, metres.
    pub goal_band_error_m: Option<f64>,
    /// Largest distance of β outside the band, metres (0: every β inside it; within the
    /// band's soft edges β can be outside the hard band and still admissible).
    pub goal_band_error_max_m: Option<f64>,
    /// The lowest A_E of β over the run (at or above the selection's threshold: every β was
    /// admissible when it was β).
    pub lowest_goal_likelihood: Option<f64>,
    /// The social-navigation metrics of the robot's run, under HuNavSim's names
    /// ([`super::social`]).
    #[serde(flatten)]
    pub social: SocialFigures,
}

impl RunSummary {
    /// Nothing seen yet (a robot of radius 0 for the social metrics).
    pub fn new() -> Self {
        Self::default()
    }

    /// Nothing seen yet, for a robot of radius `radius` metres (the social metrics measure
    /// from its edge).
    pub fn with_robot_radius(radius: f64) -> Self {
        Self { social: Social::new(radius), ..Self::default() }
    }

    /// Takes one tick, the state it was for and the robot's pose at it; `band` is the primary
    /// task's band ([`band_of`]).
    pub fn observe(&mut self, tick: &Tick, state: &WorldState, robot: Pose2, band: Option<(f64, f64)>) {
        let t = tick.t;
        let first = *self.first.get_or_insert(t);
        self.ticks += 1;
        self.last = t;
        let target: Option<Point2> =
            tick.task.as_ref().and_then(|task| state.entity(&task.target)).map(|e| e.pose.position());
        if tick.goal_changed && t > first {
            self.switches += 1;
        }
        if tick.goal_changed {
            if let Some(s) = self.since.take() {
                self.lifetimes.push(t - s);
            }
            if tick.goal.is_ok() {
                self.since = Some(t);
            }
        }
        if let Ok(g) = &tick.goal {
            self.with_goal += 1;
            self.lowest = Some(self.lowest.map_or(g.likelihood, |l| l.min(g.likelihood)));
            if let (Some(b), Some(p)) = (band, target) {
                self.goal_errors.push(outside(b, g.pose.position().dist(p)));
            }
        }
        if let (Some(b), Some(p)) = (band, target) {
            self.robot_errors.push(outside(b, robot.position().dist(p)));
        }
        let people = state.entities().iter().filter(|e| e.kind == crate::state::EntityKind::Person);
        self.social.observe(t, robot, people.map(|e| e.pose.position()));
    }

    /// Goal switches so far (as [`Figures::goal_switches`], without building the figures).
    pub fn switches(&self) -> usize {
        self.switches
    }

    /// Ticks so far.
    pub fn ticks(&self) -> usize {
        self.ticks
    }

    /// The figures so far.
    pub fn figures(&self, band: Option<(f64, f64)>) -> Figures {
        let seconds = self.first.map_or(0.0, |f| self.last - f);
        let mut lifetimes = self.lifetimes.clone();
        if let Some(s) = self.since {
            lifetimes.push(self.last - s);
        }
        let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        Figures {
            ticks: self.ticks,
            seconds,
            ticks_with_goal: self.with_goal,
            goal_switches: self.switches,
            switches_per_minute: if seconds > 0.0 { self.switches as f64 * 60.0 / seconds } else { 0.0 },
            mean_goal_lifetime_s: mean(&lifetimes).unwrap_or(0.0),
            band,
            robot_band_error_m: band.and(mean(&self.robot_errors)),
            goal_band_error_m: band.and(mean(&self.goal_errors)),
            lowest_goal_likelihood: self.lowest.map(f64::from),
            social: self.social.figures(),
            goal_band_error_max_m: band.and(
                (!self.goal_errors.is_empty()).then(|| self.goal_errors.iter().copied().fold(0.0, f64::max)),
            ),
        }
    }
}
