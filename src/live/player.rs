//! The player: the live loop over time, as every door runs it.
//!
//! `stam play`, the Python `Live` and the ROS 2 node are loops over a [`Player`]: they only
//! convert what comes in (a time, people, the robot's pose) and what goes out (JSON lines,
//! bags, topics). The player holds what they share:
//!
//! - **the schedule** ([`Schedule`]): ticks at t_k = from + k / rate, checked bounds;
//! - **the mode** ([`PlayOptions`]): a robot that drives along its path or stands where it is
//!   told, and the horizon h built from its speed (a driving robot's fresh β is where it would
//!   stay longest, [`Horizon::robot_speed`]);
//! - **s_E(t)**: the world's [`Timeline`] at t with the people a [`PeopleTracker`] reported
//!   ([`Timeline::at_with`]): places as task targets, fixed sensors, history and the world's
//!   own tracks, the same through every door;
//! - **the run's figures** ([`RunSummary`]): goal switches, how long a β lasts, the band.

use super::{Drive, Horizon, Live, LiveParams, RobotMode, RunSummary, Tick, band_of, summary::Figures};
use crate::error::Error;
use crate::formats::topics::{Changes, Frame, MapsOf};
use crate::geom::Pose2;
use crate::select::{Goal, NoGoal};
use crate::space::Space;
use crate::state::{Entity, WorldState};
use crate::tasks::TaskLayers;
use crate::timeline::{MAX_TIME, PeopleTracker, Sighting, TaskWindow, Timeline};

/// Slowest tick rate, ticks per second.
pub const MIN_RATE: f64 = 1e-3;
/// Fastest tick rate, ticks per second.
pub const MAX_RATE: f64 = 1e3;
/// Most ticks one schedule makes.
pub const MAX_TICKS: usize = 1_000_000;

/// Why a schedule cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// A rate outside [[`MIN_RATE`], [`MAX_RATE`]].
    #[error("rate must be in [{MIN_RATE}, {MAX_RATE}] ticks per second, got {0}")]
    Rate(f64),
    /// A bound that is NaN or infinite.
    #[error("from and to must be finite, got {0} and {1}")]
    NotFinite(f64, f64),
    /// A bound beyond ±[`MAX_TIME`].
    #[error("from and to must be within ±{MAX_TIME:e} s, got {0} and {1}")]
    Range(f64, f64),
    /// The end before the start.
    #[error("to ({1}) comes before from ({0})")]
    Reversed(f64, f64),
    /// More than [`MAX_TICKS`] ticks.
    #[error(
        "from {from} to {to} at rate {rate} makes {count:.0} ticks; at most {MAX_TICKS} (a shorter span or a lower rate)"
    )]
    TooMany {
        /// Start.
        from: f64,
        /// End.
        to: f64,
        /// Rate.
        rate: f64,
        /// Ticks it would make.
        count: f64,
    },
}

/// When the ticks fall: t_k = from + k · (1 / rate), k = 0 … ticks − 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// The first tick's time, seconds.
    pub from: f64,
    /// The end asked for, seconds (the last tick falls at or before it).
    pub to: f64,
    /// Ticks per second.
    pub rate: f64,
    /// How many ticks.
    pub ticks: usize,
}

impl Schedule {
    /// Ticks from `from` to `to` (both included when `to` falls on a tick) at `rate`.
    pub fn new(from: f64, to: f64, rate: f64) -> Result<Self, ScheduleError> {
        Self::check_rate(rate)?;
        if !(from.is_finite() && to.is_finite()) {
            return Err(ScheduleError::NotFinite(from, to));
        }
        if from.abs() > MAX_TIME || to.abs() > MAX_TIME {
            return Err(ScheduleError::Range(from, to));
        }
        if to < from {
            return Err(ScheduleError::Reversed(from, to));
        }
        // Counted before anything is allocated for the ticks.
        let count = (to - from) * rate + 1.0;
        if count > MAX_TICKS as f64 {
            return Err(ScheduleError::TooMany { from, to, rate, count });
        }
        let ticks = ((to - from) * rate + 1e-9).floor() as usize + 1;
        Ok(Self { from, to, rate, ticks })
    }

    /// A world's schedule: from `from` (default: the world's time `start`) to `to` (default:
    /// the end of the last track or task window, else 10 s after the start).
    pub fn over(
        timeline: &Timeline,
        start: f64,
        from: Option<f64>,
        to: Option<f64>,
        rate: f64,
    ) -> Result<Self, ScheduleError> {
        let from = from.unwrap_or(start);
        let end = timeline.span().map(|(_, b)| b).filter(|&b| b > from).unwrap_or(from + 10.0);
        Self::new(from, to.unwrap_or(end), rate)
    }

    /// Checks a rate alone (a loop stepped from outside has no end).
    pub fn check_rate(rate: f64) -> Result<(), ScheduleError> {
        if (MIN_RATE..=MAX_RATE).contains(&rate) { Ok(()) } else { Err(ScheduleError::Rate(rate)) }
    }

    /// The time step, seconds.
    pub fn dt(&self) -> f64 {
        1.0 / self.rate
    }
    /// The time of tick `k`.
    pub fn time(&self, k: usize) -> f64 {
        self.from + k as f64 * self.dt()
    }
}

/// How a door runs the loop: the options of `stam play`, of the Python `Live` and of the node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlayOptions {
    /// The robot drives along its path, or stays where it is told.
    pub mode: RobotMode,
    /// δ ([`LiveParams::switch_margin`]).
    pub switch_margin: f32,
    /// Recompute every map at every tick ([`LiveParams::full`]).
    pub full: bool,
    /// h, seconds ahead that β is chosen for (0: the present only).
    pub horizon: f64,
    /// The robot's speed for the horizon when it does not drive here (a node's robot drives
    /// under nav2): m/s. A driving robot's is its own cruise speed.
    pub robot_speed: Option<f64>,
}

impl Default for PlayOptions {
    /// A robot driving at [`Drive::default`]'s speed, δ = 0.05, the [`super::PLAY_HORIZON`].
    fn default() -> Self {
        Self {
            mode: RobotMode::Drive(Drive::default()),
            switch_margin: 0.05,
            full: false,
            horizon: super::PLAY_HORIZON,
            robot_speed: None,
        }
    }
}

impl PlayOptions {
    /// A robot that drives at `speed` m/s (`drive`), or stands where it is told (`!drive`), the
    /// other options the defaults: what `stam play --robot drive|fixed --speed` and Python's
    /// `Live(robot=…, speed=…)` ask for.
    pub fn driving(drive: bool, speed: f64) -> Self {
        let mode =
            if drive { RobotMode::Drive(Drive { speed, ..Drive::default() }) } else { RobotMode::Fixed };
        Self { mode, ..Self::default() }
    }

    /// The loop's parameters: the horizon knows the robot's speed (a driving robot's own, else
    /// `robot_speed`). Checks every number.
    pub fn live_params(&self) -> Result<LiveParams, Error> {
        if let RobotMode::Drive(d) = self.mode {
            d.validate()?;
        }
        let robot_speed = match self.mode {
            RobotMode::Drive(d) => Some(d.speed),
            RobotMode::Fixed => self.robot_speed,
        };
        let horizon = Horizon { seconds: self.horizon, robot_speed, ..Horizon::default() };
        let params = LiveParams {
            switch_margin: self.switch_margin,
            full: self.full,
            horizon,
            ..LiveParams::default()
        };
        params.validate()?;
        Ok(params)
    }
}

/// Checks a driving robot's time step between two steps: finite and > 0 seconds.
pub(crate) fn check_step(dt: f64) -> Result<(), Error> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::Parameter(format!("the time step must be finite and > 0 s, got {dt}")))
    }
}

/// One step of a player: the tick, and the robot's pose it was made from.
#[derive(Debug, Clone)]
pub struct Step {
    /// The tick.
    pub tick: Tick,
    /// Where the robot was at the tick.
    pub robot: Pose2,
    /// s_E(t) of the tick.
    pub state: WorldState,
}

impl Step {
    /// The step as the topic tree writes it ([`crate::formats::topics`]), the maps from
    /// `live` (the player's loop, [`Player::live`]).
    pub fn frame<'s>(&'s self, live: &'s Live) -> Frame<'s> {
        let tick = &self.tick;
        Frame {
            t: tick.t,
            task: tick.task.as_ref(),
            robot: self.robot,
            goal: tick.goal.as_ref().ok().map(|g| g.pose),
            path: tick.path.as_ref().map(|p| p.areas.as_slice()),
            config: live.config(),
            maps: MapsOf::Live(live.maps()),
            changes: Changes {
                goal: tick.goal_changed,
                path: tick.replanned,
                maps: tick.stats.recomposed > 0,
                layers: tick.stats.layers_changed > 0,
            },
        }
    }
}

/// The live loop over a world's timeline, for one robot.
pub struct Player<'a> {
    live: Live<'a>,
    space: &'a dyn Space,
    timeline: Timeline,
    people: PeopleTracker,
    mode: RobotMode,
    /// Seconds a driving robot drives between two steps.
    dt: f64,
    robot: Pose2,
    run: RunSummary,
    band: Option<(f64, f64)>,
    total_ms: f64,
}

impl<'a> Player<'a> {
    /// A player over `space` (cost map `cost`) for the tasks and layers of `tasks`, the
    /// world state from `timeline`, the robot starting at `robot`; a driving robot drives `dt`
    /// seconds between steps.
    pub fn new(
        space: &'a dyn Space,
        cost: &'a [f32],
        tasks: TaskLayers,
        timeline: Timeline,
        options: &PlayOptions,
        dt: f64,
        robot: Pose2,
    ) -> Result<Self, Error> {
        let params = options.live_params()?;
        check_step(dt)?;
        let people = PeopleTracker::seeded(0.0, &timeline.entities_at_rest());
        Ok(Self {
            live: Live::with_tasks(space, cost, tasks, params)?,
            space,
            timeline,
            people,
            mode: options.mode,
            dt,
            robot,
            run: RunSummary::new(),
            band: None,
            total_ms: 0.0,
        })
    }

    /// The robot's radius, metres, for the social metrics of the run's figures (they measure
    /// from its edge, as HuNavSim's evaluator does). Before the first step: it starts the
    /// figures afresh.
    pub fn with_robot_radius(mut self, radius: f64) -> Self {
        self.run = RunSummary::with_robot_radius(radius);
        self
    }

    /// The player with the people `people` already reported (a node's, kept across maps).
    pub fn with_people(mut self, people: PeopleTracker) -> Self {
        self.people = people;
        self
    }

    /// The people reported so far, to carry over to another player.
    pub fn into_people(self) -> PeopleTracker {
        self.people
    }

    /// A person seen at `now` ([`PeopleTracker::report`]); false when the report is older
    /// than the person's last one.
    pub fn report(&mut self, s: Sighting, now: f64) -> bool {
        self.people.report(s, now)
    }

    /// The robot is at `pose` (from TF, from a script): the next step starts there.
    pub fn set_robot(&mut self, pose: Pose2) {
        self.robot = pose;
    }

    /// New tasks with their windows and layers (a node's `/stam/tasks`): β is chosen anew.
    pub fn set_tasks(&mut self, windows: Vec<TaskWindow>, layers: TaskLayers) -> Result<(), Error> {
        self.timeline.set_tasks(windows)?;
        self.live.set_tasks(layers)
    }

    /// s_E(t): the timeline at `t` with the people reported present then.
    pub fn state_at(&self, t: f64) -> Result<WorldState, Error> {
        let reported: Vec<Entity> = self.people.present(t);
        Ok(self.timeline.at_with(t, &reported)?)
    }

    /// One tick at `t`, then the robot drives (in [`RobotMode::Drive`]).
    pub fn step(&mut self, t: f64) -> Result<Step, Error> {
        self.step_with(t, &mut |_, _| {})
    }

    /// [`Player::step`], calling `on_goal(β, changed)` as soon as β is chosen
    /// ([`Live::tick_with`]).
    pub fn step_with(
        &mut self,
        t: f64,
        on_goal: &mut dyn FnMut(&Result<Goal, NoGoal>, bool),
    ) -> Result<Step, Error> {
        let state = self.state_at(t)?;
        let robot = self.robot;
        let tick = self.live.tick_with(&state, robot, on_goal)?;
        if let Some(task) = &tick.task {
            self.band = band_of(self.live.config(), task).or(self.band);
        }
        self.run.observe(&tick, &state, robot, self.band);
        self.total_ms += tick.times.total;
        if let (RobotMode::Drive(d), Some(p), Ok(g)) = (self.mode, &tick.path, &tick.goal) {
            self.robot = d.advance(self.space, p, robot, g.pose.heading, self.dt);
        }
        Ok(Step { tick, robot, state })
    }

    /// The loop.
    pub fn live(&self) -> &Live<'a> {
        &self.live
    }
    /// Where the robot is now (after the last step's drive).
    pub fn robot(&self) -> Pose2 {
        self.robot
    }
    /// The figures of the run so far.
    pub fn figures(&self) -> Figures {
        self.run.figures(self.band)
    }
    /// Goal switches so far.
    pub fn switches(&self) -> usize {
        self.run.switches()
    }
    /// Mean tick time so far, milliseconds.
    pub fn mean_tick_ms(&self) -> f64 {
        let n = self.run.ticks();
        if n == 0 { 0.0 } else { self.total_ms / n as f64 }
    }
}
