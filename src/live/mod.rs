//! The live STAM: a loop over time that keeps the previous tick.
//!
//! [`Live::tick`] takes s_E(t) (for instance from a [`Timeline`](crate::timeline::Timeline))
//! and the robot's pose and brings everything up to date:
//!
//! 1. the maps A_E^i, A_E, m and the crop, recomputed only where they can have changed
//!    ([`Maps`]); `full` in [`LiveParams`] recomputes everything instead, with the same result;
//! 2. **stable goals**: the previous β is kept while it stays admissible (A_E ≥ threshold, not
//!    cropped, reachable), unless the goal selection would now choose one whose gain beats β's
//!    by more than the margin δ (`switch_margin`). Two goals within δ of each other never make
//!    β flicker;
//! 3. **replanning** only when β changed, the path crosses an area that is now blocked
//!    (cropped or lethal), or the robot is more than `off_path` metres from its path; otherwise
//!    the path is kept, cut to start where the robot is.
//!
//! β is chosen for the primary task of τ(t) ([`WorldState::primary`]); when it changes, β is
//! chosen afresh. A loop made [`Live::with_tasks`] composes the whole active set τ(t) at every
//! tick ([`crate::tasks`]): when the set changes the configuration is rebuilt, and while it
//! holds each layer is evaluated against its own task, so a moving bob recomputes only the
//! layers that read bob.

mod anticipate;
mod drive;
mod player;
mod sight;
mod social;
mod summary;

pub use anticipate::{Ahead, ConstantVelocity, Horizon, MotionModel, anticipate, predicted_states};
pub use drive::{Drive, RobotMode};
pub(crate) use player::check_step;
pub use player::{MAX_RATE, MAX_TICKS, MIN_RATE, PlayOptions, Player, Schedule, ScheduleError, Step};
pub use sight::Sight;
pub use social::{Social, SocialFigures};
pub use summary::{Figures, RunSummary, band_of};

/// The horizon h, seconds, that `stam play` and the Python `Live` choose β for by default
/// ([`Horizon`]): measured on `worlds/office-day.ron` and on nav2's warehouse map in
/// docs/benchmarks.md ("Goals that anticipate people").
pub const PLAY_HORIZON: f64 = 2.5;

use crate::error::Error;
use crate::geom::Pose2;
use crate::pipeline::{Config, Maps, UpdateStats, choose};
use crate::plan::{AStar, Lifelong, Path, PlanRequest};
use crate::select::{Goal, NoGoal, Selector};
use crate::space::{AreaId, Space};
use crate::state::{Task, WorldState};
use crate::tasks::TaskLayers;
use std::time::Instant;

/// How the loop keeps goals and paths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveParams {
    /// δ: a new goal replaces an admissible β only when its gain is higher by more than this.
    pub switch_margin: f32,
    /// Replan when the robot is farther than this from its path, metres.
    pub off_path: f64,
    /// Recompute every map over every area at every tick (for checking the incremental path).
    pub full: bool,
    /// Score β over [t, t + h] ([`Horizon`]); off by default.
    pub horizon: Horizon,
    /// How far the robot sees, metres, for a patrol's memory of what it saw ([`Sight`]).
    pub sight: f64,
}

impl Default for LiveParams {
    /// δ = 0.05, off path beyond 0.5 m, incremental, no horizon, 3 m of sight.
    fn default() -> Self {
        Self { switch_margin: 0.05, off_path: 0.5, full: false, horizon: Horizon::default(), sight: 3.0 }
    }
}

impl LiveParams {
    /// Checks δ ∈ [0, 1] and a finite off-path distance > 0.
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        let check =
            |what, ok, expected, value| crate::ParamError::check("live loop", what, ok, expected, value);
        check(
            "switch_margin",
            (0.0..=1.0).contains(&self.switch_margin),
            "in [0, 1]",
            self.switch_margin as f64,
        )?;
        check("off_path", self.off_path.is_finite() && self.off_path > 0.0, "finite and > 0", self.off_path)?;
        check("sight", self.sight.is_finite() && self.sight > 0.0, "finite and > 0", self.sight)?;
        self.horizon.validate()
    }
}

/// Time spent in each stage of a tick, milliseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTimes {
    /// Layers, φ, gain and crop.
    pub maps: f64,
    /// Goal selection.
    pub select: f64,
    /// Planning (0 when the path was kept).
    pub plan: f64,
    /// The whole tick.
    pub total: f64,
}

/// What one tick found.
#[derive(Debug, Clone)]
pub struct Tick {
    /// The time t.
    pub t: f64,
    /// The task β is for (the primary one of τ(t)), if any.
    pub task: Option<Task>,
    /// The active set τ(t) the maps composed.
    pub tasks: Vec<Task>,
    /// β, or why there is none.
    pub goal: Result<Goal, NoGoal>,
    /// β is not the previous tick's β (or there was none).
    pub goal_changed: bool,
    /// The path was planned afresh this tick.
    pub replanned: bool,
    /// The path from the robot to β.
    pub path: Option<Path>,
    /// What the map update did.
    pub stats: UpdateStats,
    /// Where the time went.
    pub times: StageTimes,
}

/// A STAM running over one space and cost map, tick after tick.
pub struct Live<'a> {
    space: &'a dyn Space,
    cost: &'a [f32],
    config: Config,
    /// Rebuilds `config` for each new active set (a loop made by [`Live::with_tasks`]).
    recipe: Option<TaskLayers>,
    /// The set `config` was built for.
    set: Vec<Task>,
    params: LiveParams,
    maps: Maps,
    selector: Selector,
    planner: AStar,
    /// On grids: the search kept from the last replan (LPA*).
    lifelong: Lifelong,
    task: Option<Task>,
    goal: Option<Goal>,
    path: Option<Path>,
    /// Where people will be, for a horizon.
    motion: Box<dyn MotionModel>,
    /// The areas the last tick's [`KeepOut`]s held: those left passable (the robot's own
    /// footprint) and those blocked, each ascending.
    kept_out: (Vec<AreaId>, Vec<AreaId>),
    /// What the robot saw, kept while a patrol is active.
    sight: Option<Sight>,
}

/// A disc that another robot holds ([`crate::team`]): no goal inside it and no path through
/// it for this robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeepOut {
    /// Its centre: the other robot's goal.
    pub centre: crate::geom::Point2,
    /// Its radius, metres: the two robots' radii and a clearance.
    pub radius: f64,
}

impl<'a> Live<'a> {
    /// A loop over `space`, whose normalised cost map is `cost`, with one configuration for
    /// every tick (its unbound layers evaluated against the primary task of τ(t)).
    pub fn new(
        space: &'a dyn Space,
        cost: &'a [f32],
        config: Config,
        params: LiveParams,
    ) -> Result<Self, Error> {
        config.validate()?;
        params.validate()?;
        if cost.len() != space.len() {
            return Err(Error::Parameter(format!(
                "cost map has {} values for {} areas",
                cost.len(),
                space.len()
            )));
        }
        Ok(Self {
            space,
            cost,
            config,
            recipe: None,
            set: Vec::new(),
            params,
            maps: Maps::new(),
            selector: Selector::new(),
            planner: AStar::new(),
            lifelong: Lifelong::new(),
            task: None,
            goal: None,
            path: None,
            motion: Box::new(ConstantVelocity::default()),
            kept_out: (Vec::new(), Vec::new()),
            sight: None,
        })
    }

    /// A loop that composes the active set τ(t) at every tick: the configuration for each new
    /// set comes from `tasks` ([`TaskLayers::config_for`]).
    pub fn with_tasks(
        space: &'a dyn Space,
        cost: &'a [f32],
        tasks: TaskLayers,
        params: LiveParams,
    ) -> Result<Self, Error> {
        tasks.validate()?;
        let mut live = Self::new(space, cost, tasks.base.clone(), params)?;
        live.recipe = Some(tasks);
        Ok(live)
    }

    /// Replaces the layers of the tasks (a loop made by [`Live::with_tasks`], or one that
    /// becomes such a loop): the next tick composes its set afresh and chooses β anew.
    pub fn set_tasks(&mut self, tasks: TaskLayers) -> Result<(), Error> {
        tasks.validate()?;
        self.recipe = Some(tasks);
        self.set.clear();
        self.maps.reset();
        self.task = None;
        self.goal = None;
        self.path = None;
        Ok(())
    }

    /// Predicts people with `model` when a [`Horizon`] is on (default: [`ConstantVelocity`]).
    pub fn with_motion_model(mut self, model: impl MotionModel + 'static) -> Self {
        self.motion = Box::new(model);
        self
    }

    /// What the robot has seen, once a patrol made the loop keep it.
    pub fn sight(&self) -> Option<&Sight> {
        self.sight.as_ref()
    }
    /// The maps of the last tick.
    pub fn maps(&self) -> &Maps {
        &self.maps
    }
    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// One tick at `state.time()` with the robot at `robot`.
    pub fn tick(&mut self, state: &WorldState, robot: Pose2) -> Result<Tick, Error> {
        self.tick_with(state, robot, &mut |_, _| {})
    }

    /// [`Live::tick`], calling `on_goal(β, changed)` as soon as β is chosen, before the path is
    /// planned: a node sends β to the navigation stack without waiting for the path.
    pub fn tick_with(
        &mut self,
        state: &WorldState,
        robot: Pose2,
        on_goal: &mut dyn FnMut(&Result<Goal, NoGoal>, bool),
    ) -> Result<Tick, Error> {
        self.tick_among(state, robot, 0.0, &[], on_goal)
    }

    /// [`Live::tick_with`] for a robot among others: no goal inside, and no path through, the
    /// discs `keep_out` (the others' goals, [`crate::team`]), except that the areas within
    /// `own_radius` of the robot stay passable, so that it can always leave a disc it stands
    /// in (still no goal there). β kept from the last tick inside a disc is given up.
    pub fn tick_among(
        &mut self,
        state: &WorldState,
        robot: Pose2,
        own_radius: f64,
        keep_out: &[KeepOut],
        on_goal: &mut dyn FnMut(&Result<Goal, NoGoal>, bool),
    ) -> Result<Tick, Error> {
        let t0 = Instant::now();
        let mut times = StageTimes::default();
        let Some(task) = state.primary().cloned() else {
            self.task = None;
            let changed = self.goal.take().is_some();
            self.path = None;
            times.total = ms(t0);
            return Ok(Tick {
                t: state.time(),
                task: None,
                tasks: Vec::new(),
                goal: Err(NoGoal::Invalid("no task is active at this time".into())),
                goal_changed: changed,
                replanned: false,
                path: None,
                stats: UpdateStats::default(),
                times,
            });
        };
        if let Some(recipe) = &self.recipe
            && self.set != state.tasks()
        {
            self.config = recipe.config_for(state.tasks())?;
            self.set = state.tasks().to_vec();
            self.maps.reset();
        }
        if self.task.as_ref() != Some(&task) {
            self.goal = None;
            self.path = None;
            self.task = Some(task.clone());
        }
        // A patrol reads when the robot last saw each area: look first, so that what it sees
        // now is not stale.
        let patrolled;
        let state = if state.tasks().iter().any(|t| t.kind == crate::state::TaskKind::Patrol) {
            let sight = self.sight.get_or_insert_with(|| Sight::new(self.params.sight));
            sight.look(self.space, robot.position(), state.time());
            patrolled = state.clone().with_last_seen(sight.last_seen().into());
            &patrolled
        } else {
            state
        };
        let stats = self.maps.update(&self.config, self.space, self.cost, state, &task, self.params.full)?;
        self.lifelong.note_changes(self.maps.changed());
        self.hold_out(robot.position(), own_radius, keep_out);
        times.maps = ms(t0);
        let robot = self.foothold(robot);
        let t1 = Instant::now();
        // Nobody walking: the horizon would give the present choice; skip its evaluations.
        let (fresh, kept) = if self.params.horizon.is_on() && anticipate::anyone_moving(state) {
            self.choose_ahead(state, &task, robot)?
        } else {
            let fresh = choose(&mut self.selector, &self.config, &self.maps, self.space, state, &task, robot);
            let kept = keep(
                self.goal.filter(|g| self.admissible_now(g.area)),
                self.path.as_ref(),
                &self.maps,
                &self.params,
                self.space,
                &fresh,
                state,
                &task,
            );
            (fresh, kept)
        };
        let goal = match (kept, fresh) {
            (Some(g), _) => Ok(g),
            (None, f) => f,
        };
        times.select = ms(t1);
        let goal_changed = match (&goal, &self.goal) {
            (Ok(g), Some(prev)) => g.area != prev.area,
            (Ok(_), None) => true,
            (Err(_), prev) => prev.is_some(),
        };
        on_goal(&goal, goal_changed);
        let t2 = Instant::now();
        let start = self.space.locate(robot.position());
        let mut replanned = false;
        match (&goal, start) {
            (Ok(g), Some(start)) => {
                let keep_path =
                    !goal_changed && self.path.as_ref().is_some_and(|p| self.path_holds(p, start, robot));
                if keep_path {
                    if let Some(p) = self.path.as_mut() {
                        trim(self.space, p, start);
                    }
                } else {
                    let req = PlanRequest {
                        start,
                        goal: g.area,
                        gain: Some(self.maps.gain()),
                        blocked: Some(self.maps.blocked()),
                        gain_weight: self.config.gain_weight,
                        gain_bound: self.maps.gain_bound(&self.config),
                    };
                    self.path = match self.space.as_grid() {
                        // Moves go both ways on a grid: the kept search serves (LPA*).
                        Some(grid) => self.lifelong.plan(grid, &req)?,
                        None => self.planner.plan_in(self.space, &req)?,
                    };
                    replanned = true;
                }
            }
            _ => self.path = None,
        }
        times.plan = ms(t2);
        self.maps.restore();
        self.goal = goal.as_ref().ok().copied();
        times.total = ms(t0);
        Ok(Tick {
            t: state.time(),
            task: Some(task),
            tasks: state.tasks().to_vec(),
            goal,
            goal_changed,
            replanned,
            path: self.path.clone(),
            stats,
            times,
        })
    }

    /// Keeps the robot at `here` out of the discs `keep_out` until the end of the tick
    /// ([`Live::tick_among`]), and tells the kept search which areas changed since the last
    /// tick's.
    fn hold_out(&mut self, here: crate::geom::Point2, own_radius: f64, keep_out: &[KeepOut]) {
        if keep_out.is_empty() && self.kept_out.0.is_empty() && self.kept_out.1.is_empty() {
            return;
        }
        let (mut areas, mut disc) = (Vec::new(), Vec::new());
        for k in keep_out {
            self.space.areas_within(k.centre, k.radius, &mut disc);
            areas.append(&mut disc);
        }
        areas.sort_unstable();
        areas.dedup();
        let r2 = own_radius * own_radius;
        let (no_goal, blocked): (Vec<AreaId>, Vec<AreaId>) =
            areas.iter().partition(|&&a| self.space.centre(a).dist2(here) <= r2);
        // Only the areas whose values change from the last tick's keep-out to this one's: a
        // keep-out that holds still leaves the kept search as it is.
        let (last_free, last_blocked) = std::mem::take(&mut self.kept_out);
        let mut flipped = Vec::new();
        for (before, now) in [(&last_free, &no_goal), (&last_blocked, &blocked)] {
            flipped.extend(before.iter().filter(|a| now.binary_search(a).is_err()));
            flipped.extend(now.iter().filter(|a| before.binary_search(a).is_err()));
        }
        if !flipped.is_empty() {
            self.lifelong.note_changes(Some(&flipped));
        }
        self.maps.keep_out(&no_goal, &blocked);
        self.kept_out = (no_goal, blocked);
    }

    /// Where the robot plans from: where it is, or, when it stands in a blocked area (a driven
    /// robot cuts corners; a crop may move onto it) walled in by blocked areas, the nearest
    /// unblocked area within 1 m, as a recovery would take it there first.
    fn foothold(&self, robot: Pose2) -> Pose2 {
        let blocked = self.maps.blocked();
        let here = robot.position();
        let Some(start) = self.space.locate(here) else {
            return robot;
        };
        if !blocked[start] {
            return robot;
        }
        let mut steps = Vec::new();
        self.space.neighbours(start, &mut steps);
        if steps.iter().any(|s| !blocked[s.to]) {
            return robot;
        }
        let mut near = Vec::new();
        self.space.areas_within(here, 1.0, &mut near);
        near.into_iter()
            .filter(|&a| !blocked[a])
            .min_by(|&a, &b| {
                self.space.centre(a).dist2(here).total_cmp(&self.space.centre(b).dist2(here)).then(a.cmp(&b))
            })
            .map_or(robot, |a| {
                let c = self.space.centre(a);
                Pose2::new(c.x, c.y, robot.heading)
            })
    }

    /// Whether `area` is admissible in the present maps: A_E ≥ the threshold and not cropped.
    fn admissible_now(&self, area: AreaId) -> bool {
        self.maps.composed()[area] >= self.config.select.threshold && !self.maps.blocked()[area]
    }

    /// β chosen over the horizon ([`Horizon`]): the fresh choice only among the areas
    /// admissible now that stay admissible longest over [t, t + h], or where the robot would
    /// stay longest while they do ([`Horizon::eligible`]), by the selection's criterion on the
    /// present maps; β kept while admissible now, δ on the present gain.
    fn choose_ahead(
        &mut self,
        state: &WorldState,
        task: &Task,
        robot: Pose2,
    ) -> Result<(Result<Goal, NoGoal>, Option<Goal>), Error> {
        let threshold = self.config.select.threshold;
        let (composed, blocked) = (self.maps.composed(), self.maps.blocked());
        let admissible = |a: &AreaId| composed[*a] >= threshold && !blocked[*a];
        let candidates: Vec<AreaId> = match self.maps.region() {
            Some(r) => r.iter().copied().filter(admissible).collect(),
            None => (0..self.space.len()).filter(admissible).collect(),
        };
        let ahead = anticipate(
            &self.config,
            self.space,
            state,
            task,
            &self.params.horizon,
            &*self.motion,
            &candidates,
        )?;
        let lasting = ahead.lasting(threshold);
        let here = robot.position();
        let distance: Vec<f64> = candidates.iter().map(|&a| self.space.centre(a).dist(here)).collect();
        let eligible = self.params.horizon.eligible(&lasting, &distance);
        // The others are not admissible for a fresh choice.
        let sooner: Vec<AreaId> =
            candidates.iter().zip(&eligible).filter(|&(_, &ok)| !ok).map(|(&a, _)| a).collect();
        let zeros = vec![0.0f32; sooner.len()];
        let gains: Vec<f32> = sooner.iter().map(|&a| self.maps.gain()[a]).collect();
        let prev = self.goal.filter(|g| self.admissible_now(g.area));
        let (selector, config, space) = (&mut self.selector, &self.config, self.space);
        let mut fresh = self.maps.with_overrides(&sooner, &zeros, &gains, |maps| {
            choose(selector, config, maps, space, state, task, robot)
        });
        if fresh.is_err() {
            fresh = choose(&mut self.selector, &self.config, &self.maps, self.space, state, task, robot);
        }
        let kept = keep(prev, self.path.as_ref(), &self.maps, &self.params, self.space, &fresh, state, task);
        Ok((fresh, kept))
    }

    /// The kept path still serves: it crosses no blocked area from the robot on, and the robot
    /// is on it (within `off_path`).
    fn path_holds(&self, path: &Path, start: AreaId, robot: Pose2) -> bool {
        let blocked = self.maps.blocked();
        let here = robot.position();
        let Some(k) = nearest_on_path(self.space, path, here) else {
            return false;
        };
        let near = self.space.centre(path.areas[k]).dist(here) <= self.params.off_path;
        let on = path.areas.get(k) == Some(&start) || near;
        on && path.areas[k + 1..].iter().all(|&a| !blocked[a])
    }
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// The previous β `prev` (admissible now: the caller checks it), brought up to date, if it
/// stays: reachable by the kept `path`, and the fresh choice does not beat its gain in `maps`
/// by more than δ.
#[allow(clippy::too_many_arguments)]
fn keep(
    prev: Option<Goal>,
    path: Option<&Path>,
    maps: &Maps,
    params: &LiveParams,
    space: &dyn Space,
    fresh: &Result<Goal, NoGoal>,
    state: &WorldState,
    task: &Task,
) -> Option<Goal> {
    let prev = prev?;
    let fresh = fresh.as_ref().ok()?;
    let a = prev.area;
    let (likelihood, gain) = (maps.composed()[a], maps.gain()[a]);
    if fresh.area == a || fresh.gain > gain + params.switch_margin {
        return None;
    }
    // Reachable: the path kept from the last tick ends there (`path_holds` then checks it
    // for areas blocked since, and a replan that fails drops the path).
    let reachable = path.is_some_and(|p| p.areas.last() == Some(&a));
    if !reachable {
        return None;
    }
    let c = space.centre(a);
    let heading = match state.entity(&task.target) {
        Some(t) if t.pose.position().dist(c) > 1e-9 => (t.pose.y - c.y).atan2(t.pose.x - c.x),
        _ => prev.pose.heading,
    };
    Some(Goal { pose: Pose2::new(c.x, c.y, heading), gain, likelihood, admissible: fresh.admissible, ..prev })
}

/// The index of the path area nearest to `p`.
fn nearest_on_path(space: &dyn Space, path: &Path, p: crate::geom::Point2) -> Option<usize> {
    (0..path.areas.len()).min_by(|&i, &j| {
        space.centre(path.areas[i]).dist2(p).total_cmp(&space.centre(path.areas[j]).dist2(p))
    })
}

/// Cuts the path to start at `start` when it passes there.
fn trim(space: &dyn Space, path: &mut Path, start: AreaId) {
    if let Some(k) = path.areas.iter().position(|&a| a == start)
        && k > 0
    {
        path.areas.drain(..k);
        path.length = crate::plan::path_length(space, &path.areas, &mut Vec::new());
    }
}

#[cfg(test)]
mod tests;
