//! The player of a team: [`crate::live::Player`]'s loop for every robot of a [`Team`].
//!
//! Each step builds s_E(t) from the timeline (and the people reported), ticks the team, keeps
//! every robot's figures ([`RunSummary`]), the reassignments and the closest two goals, and
//! drives every robot along its own path.

use super::{Team, TeamParams, TeamTick};
use crate::error::Error;
use crate::geom::Pose2;
use crate::live::{Figures, PlayOptions, RobotMode, RunSummary, band_of};
use crate::space::Space;
use crate::state::WorldState;
use crate::timeline::{PeopleTracker, Sighting, Timeline};
use serde::Serialize;

/// The live loop of a team over a world's timeline.
pub struct TeamPlayer<'a> {
    team: Team<'a>,
    space: &'a dyn Space,
    timeline: Timeline,
    people: PeopleTracker,
    ids: Vec<String>,
    mode: RobotMode,
    dt: f64,
    poses: Vec<Pose2>,
    runs: Vec<RunSummary>,
    bands: Vec<Option<(f64, f64)>>,
    ticks: usize,
    reassignments: usize,
    closest: Option<f64>,
    total_ms: f64,
}

/// One robot's figures in a team's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotFigures {
    /// The robot.
    pub id: String,
    /// Its figures.
    pub figures: Figures,
}

/// A team run's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeamFigures {
    /// Every robot's.
    pub robots: Vec<RobotFigures>,
    /// Times the assignment changed after the first tick.
    pub reassignments: usize,
    /// The closest two goals of one tick over the run, metres.
    pub closest_goals_m: Option<f64>,
}

/// One step of a team: the tick, the poses it was made from, and s_E(t).
#[derive(Debug, Clone)]
pub struct TeamStep {
    /// The team's tick.
    pub tick: TeamTick,
    /// Where each robot was at the tick.
    pub poses: Vec<Pose2>,
    /// s_E(t).
    pub state: WorldState,
}

impl<'a> TeamPlayer<'a> {
    /// A player for `team` (robots `ids`, starting at `poses`) over `space`, the state from
    /// `timeline`; driving robots drive `dt` seconds between steps. Each robot's loop takes
    /// the options' δ, horizon and mode (the team was made with [`TeamPlayer::params`]).
    pub fn new(
        team: Team<'a>,
        space: &'a dyn Space,
        timeline: Timeline,
        ids: Vec<String>,
        poses: Vec<Pose2>,
        options: &PlayOptions,
        dt: f64,
    ) -> Result<Self, Error> {
        options.live_params()?;
        if ids.len() != poses.len() || ids.len() != team.members().len() {
            return Err(Error::Parameter(format!(
                "a team of {} robots with {} ids and {} poses",
                team.members().len(),
                ids.len(),
                poses.len()
            )));
        }
        crate::live::check_step(dt)?;
        let n = poses.len();
        let runs = team.members().iter().map(|m| RunSummary::with_robot_radius(m.radius)).collect();
        let people = PeopleTracker::seeded(0.0, &timeline.entities_at_rest());
        Ok(Self {
            team,
            space,
            timeline,
            people,
            ids,
            mode: options.mode,
            dt,
            poses,
            runs,
            bands: vec![None; n],
            ticks: 0,
            reassignments: 0,
            closest: None,
            total_ms: 0.0,
        })
    }

    /// The team's parameters for `options`: the defaults with each robot's loop as a
    /// [`crate::live::Player`]'s.
    pub fn params(options: &PlayOptions) -> Result<TeamParams, Error> {
        Ok(TeamParams { live: options.live_params()?, ..TeamParams::default() })
    }

    /// A person seen at `now` ([`PeopleTracker::report`]).
    pub fn report(&mut self, s: Sighting, now: f64) -> bool {
        self.people.report(s, now)
    }

    /// One tick of the team at `t`, then every driving robot drives.
    pub fn step(&mut self, t: f64) -> Result<TeamStep, Error> {
        let reported = self.people.present(t);
        let state = self.timeline.at_with(t, &reported)?;
        let poses = self.poses.clone();
        let tick = self.team.tick(&state, &poses)?;
        self.reassignments += usize::from(tick.reassigned && self.ticks > 0);
        self.ticks += 1;
        if let Some(d) = closest_goals(&tick) {
            self.closest = Some(self.closest.map_or(d, |c| c.min(d)));
        }
        for (r, rt) in tick.robots.iter().enumerate() {
            self.total_ms += rt.times.total;
            if let (Some(task), Some(live)) = (&rt.task, self.team.live(r)) {
                self.bands[r] = band_of(live.config(), task).or(self.bands[r]);
            }
            let own = state.with_tasks(rt.tasks.clone())?;
            self.runs[r].observe(rt, &own, poses[r], self.bands[r]);
        }
        if let RobotMode::Drive(d) = self.mode {
            for (r, rt) in tick.robots.iter().enumerate() {
                if let (Some(path), Ok(g)) = (&rt.path, &rt.goal) {
                    self.poses[r] = d.advance(self.space, path, self.poses[r], g.pose.heading, self.dt);
                }
            }
        }
        Ok(TeamStep { tick, poses, state })
    }

    /// The team.
    pub fn team(&self) -> &Team<'a> {
        &self.team
    }
    /// The robots' ids.
    pub fn ids(&self) -> &[String] {
        &self.ids
    }
    /// Where the robots are now.
    pub fn poses(&self) -> &[Pose2] {
        &self.poses
    }
    /// The run's figures so far.
    pub fn figures(&self) -> TeamFigures {
        TeamFigures {
            robots: self
                .runs
                .iter()
                .zip(&self.bands)
                .zip(&self.ids)
                .map(|((run, band), id)| RobotFigures { id: id.clone(), figures: run.figures(*band) })
                .collect(),
            reassignments: self.reassignments,
            closest_goals_m: self.closest,
        }
    }
    /// Mean tick time per robot so far, milliseconds.
    pub fn mean_tick_ms(&self) -> f64 {
        let n = self.ticks * self.poses.len();
        if n == 0 { 0.0 } else { self.total_ms / n as f64 }
    }
}

/// The smallest distance between two robots' goals in one tick, metres.
pub fn closest_goals(tick: &TeamTick) -> Option<f64> {
    let goals: Vec<_> =
        tick.robots.iter().filter_map(|t| t.goal.as_ref().ok().map(|g| g.pose.position())).collect();
    let mut best: Option<f64> = None;
    for (i, p) in goals.iter().enumerate() {
        for q in &goals[..i] {
            let d = p.dist(*q);
            best = Some(best.map_or(d, |b| b.min(d)));
        }
    }
    best
}
