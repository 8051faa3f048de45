//! Teams of robots that share one STAM.
//!
//! The paper's framework is meant for robot teaming: several robots read the same affordance
//! maps. A [`Team`] runs one live loop ([`Live`]) per robot over one space and, every tick:
//!
//! 1. **slots**: every task of τ(t) that a robot serves (follow, approach: not avoid) is a
//!    slot, or several when its [`Duty`] asks for more than one robot ("two followers of one
//!    person"); a duty may name the robot that must serve it. Avoid tasks are no slot: they
//!    join the set of every robot;
//! 2. **values**: v(r, k), the value of robot r's best reachable goal for slot k: the largest
//!    m(a) − w_d · d_r(a) over the areas a admissible for k's task (A_E ≥ threshold, not
//!    cropped), with d_r the path length from the robot (a Dijkstra over unblocked areas) and
//!    w_d the `travel_weight`;
//! 3. **assignment**: robots to slots, each robot to at most one, jointly optimal
//!    ([`assign`], Kuhn–Munkres): as many slots served as can be, then the largest total
//!    value. The last assignment stays while it serves as many slots and the optimum beats its
//!    total by no more than `reassign_margin`: assignments do not flicker either;
//! 4. **goals that never overlap**: each robot's β is chosen by its own loop for its set
//!    {its slot's task (primary), the avoid tasks}, robots in order of their value, each kept
//!    out of discs around the goals already chosen (the two robots' radii and a `clearance`):
//!    no goal inside, no path through ([`KeepOut`]).
//!
//! Paths are not coordinated in time: each robot plans around the others' goals, not around
//! where they will be on their way (docs/concepts.md, "Teams").
//!
//! The maps behind the values are computed once per task, over the team's cost map (one for
//! all robots; a world computes it with the widest robot's inflation); each robot's loop keeps
//! its own maps for its own set.

pub mod assign;
mod player;

pub use assign::{Assignment, assign, greedy};
pub use player::{RobotFigures, TeamFigures, TeamPlayer, TeamStep, closest_goals};

use crate::error::Error;
use crate::geom::Pose2;
use crate::live::{KeepOut, Live, LiveParams, Tick};
use crate::pipeline::{Config, Maps};
use crate::plan::AStar;
use crate::select::NoGoal;
use crate::space::{AreaId, Space, is_lethal};
use crate::state::{Task, TaskKind, WorldState};
use crate::tasks::TaskLayers;

/// A robot of a team.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Its id.
    pub id: String,
    /// The radius of the disc that holds its footprint, metres (goals are kept apart by it).
    pub radius: f64,
}

/// Who serves a task: how many robots, and maybe which one.
#[derive(Debug, Clone, PartialEq)]
pub struct Duty {
    /// The task (matched by kind and target).
    pub task: Task,
    /// The robot that must serve it; `None`: any.
    pub robot: Option<String>,
    /// How many robots serve it (≥ 1).
    pub robots: usize,
}

/// How a team assigns and separates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeamParams {
    /// Free space kept between two robots at their goals, metres, beyond their radii.
    pub clearance: f64,
    /// The last assignment stays unless the optimal one's total value is higher by more than
    /// this.
    pub reassign_margin: f64,
    /// w_d: value lost per metre between a robot and a goal.
    pub travel_weight: f64,
    /// Each robot's loop.
    pub live: LiveParams,
}

impl Default for TeamParams {
    /// 0.3 m apart, a margin of 0.1, 0.02 per metre, the loop's defaults.
    fn default() -> Self {
        Self { clearance: 0.3, reassign_margin: 0.1, travel_weight: 0.02, live: LiveParams::default() }
    }
}

impl TeamParams {
    /// Checks every number: finite and ≥ 0.
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        let check = |what, v: f64| {
            crate::ParamError::check("team", what, v.is_finite() && v >= 0.0, "finite and ≥ 0", v)
        };
        check("clearance", self.clearance)?;
        check("reassign_margin", self.reassign_margin)?;
        check("travel_weight", self.travel_weight)?;
        self.live.validate()
    }
}

/// One robot's place in a slot: the task and which of its robots (0 for the first).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slot {
    /// The task served.
    pub task: Task,
    /// Which of the task's robots this slot is.
    pub index: usize,
}

/// What one tick of a team found.
#[derive(Debug, Clone)]
pub struct TeamTick {
    /// The time t.
    pub t: f64,
    /// The slots of τ(t).
    pub slots: Vec<Slot>,
    /// v(r, k): per robot, per slot, the value of its best reachable goal (`None`: it cannot
    /// serve the slot).
    pub values: Vec<Vec<Option<f64>>>,
    /// Per robot, the slot it serves.
    pub assignment: Vec<Option<usize>>,
    /// The assignment is not the last tick's.
    pub reassigned: bool,
    /// Per robot, its loop's tick.
    pub robots: Vec<Tick>,
}

/// The maps of one task, for the values.
struct TaskMaps {
    task: Task,
    config: Config,
    maps: Maps,
    /// The areas admissible for the task this tick: A_E ≥ threshold, not blocked.
    admissible: Vec<AreaId>,
}

/// A team of robots running over one space and cost map, tick after tick.
pub struct Team<'a> {
    space: &'a dyn Space,
    cost: &'a [f32],
    recipe: TaskLayers,
    members: Vec<Member>,
    duties: Vec<Duty>,
    params: TeamParams,
    lives: Vec<Live<'a>>,
    task_maps: Vec<TaskMaps>,
    /// The areas no robot may enter (lethal in the team's cost map).
    lethal: Vec<bool>,
    planner: AStar,
    /// The last assignment, by slot.
    last: Vec<Option<Slot>>,
}

impl<'a> Team<'a> {
    /// A team of `members` over `space` and the team's cost map `cost`, with the tasks' layers
    /// `tasks` and the `duties` of tasks that need more than one robot or a named one (every
    /// other task: one robot, any).
    pub fn new(
        space: &'a dyn Space,
        cost: &'a [f32],
        tasks: TaskLayers,
        members: Vec<Member>,
        duties: Vec<Duty>,
        params: TeamParams,
    ) -> Result<Self, Error> {
        params.validate()?;
        if members.is_empty() {
            return Err(Error::Parameter("a team needs at least one robot".into()));
        }
        for (i, m) in members.iter().enumerate() {
            if members[..i].iter().any(|o| o.id == m.id) {
                return Err(Error::Parameter(format!("two robots of the team are '{}'", m.id)));
            }
            if !(m.radius.is_finite() && m.radius >= 0.0) {
                return Err(Error::Parameter(format!(
                    "robot '{}': radius must be finite and ≥ 0, got {}",
                    m.id, m.radius
                )));
            }
        }
        for d in &duties {
            if d.robots == 0 {
                return Err(Error::Parameter(format!("task '{}' asks for 0 robots", d.task.id())));
            }
            if let Some(r) = &d.robot
                && !members.iter().any(|m| &m.id == r)
            {
                return Err(Error::Parameter(format!(
                    "task '{}' names robot '{r}', which the team does not have",
                    d.task.id()
                )));
            }
        }
        let lives = members
            .iter()
            .map(|_| Live::with_tasks(space, cost, tasks.clone(), params.live))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            space,
            cost,
            lethal: cost.iter().map(|&c| is_lethal(c)).collect(),
            recipe: tasks,
            last: vec![None; members.len()],
            members,
            duties,
            params,
            lives,
            task_maps: Vec::new(),
            planner: AStar::new(),
        })
    }

    /// The robots.
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// Robot `i`'s loop (its maps, its configuration).
    pub fn live(&self, i: usize) -> Option<&Live<'a>> {
        self.lives.get(i)
    }

    /// The slots of the active set: each served task's duty, in the order of τ(t).
    fn slots(&self, tasks: &[Task]) -> Vec<(Slot, Option<usize>)> {
        let mut slots = Vec::new();
        for t in tasks.iter().filter(|t| t.kind != TaskKind::Avoid) {
            let duty = self.duties.iter().find(|d| d.task.same(t));
            let named = duty
                .and_then(|d| d.robot.as_ref())
                .and_then(|r| self.members.iter().position(|m| &m.id == r));
            for index in 0..duty.map_or(1, |d| d.robots) {
                slots.push((Slot { task: t.clone(), index }, named));
            }
        }
        slots
    }

    /// The set a robot serving `task` composes: that task, primary, and every avoid task.
    fn set_for(task: Option<&Task>, tasks: &[Task]) -> Vec<Task> {
        let Some(task) = task else {
            return Vec::new();
        };
        let mut set = vec![Task { primary: true, ..task.clone() }];
        set.extend(
            tasks.iter().filter(|t| t.kind == TaskKind::Avoid).map(|t| Task { primary: false, ..t.clone() }),
        );
        set
    }

    /// One tick at `state.time()` with the robots at `poses` (one per member, in order).
    pub fn tick(&mut self, state: &WorldState, poses: &[Pose2]) -> Result<TeamTick, Error> {
        if poses.len() != self.members.len() {
            return Err(Error::Parameter(format!(
                "{} robot poses for a team of {}",
                poses.len(),
                self.members.len()
            )));
        }
        let tasks = state.tasks();
        let slots = self.slots(tasks);
        // The maps of every served task, kept from tick to tick.
        let mut kept = std::mem::take(&mut self.task_maps);
        let mut task_maps = Vec::new();
        for (slot, _) in slots.iter().filter(|(s, _)| s.index == 0) {
            let set = Self::set_for(Some(&slot.task), tasks);
            let config = self.recipe.config_for(&set)?;
            let mut tm = match kept
                .iter()
                .position(|k| k.task == slot.task && names(&k.config) == names(&config))
            {
                Some(i) => kept.swap_remove(i),
                None => {
                    TaskMaps { task: slot.task.clone(), config, maps: Maps::new(), admissible: Vec::new() }
                }
            };
            let primary = &set[0];
            let sub = state.with_tasks(set.clone()).map_err(|e| Error::Parameter(e.to_string()))?;
            tm.maps.update(&tm.config, self.space, self.cost, &sub, primary, self.params.live.full)?;
            tm.admissible = admissible(self.space, &tm.maps, tm.config.select.threshold);
            task_maps.push(tm);
        }
        // Path lengths from every robot.
        let mut dist = Vec::with_capacity(poses.len());
        for p in poses {
            dist.push(match self.space.locate(p.position()) {
                Some(start) => self.planner.distances(self.space, start, Some(&self.lethal))?,
                None => vec![f64::INFINITY; self.space.len()],
            });
        }
        let values: Vec<Vec<Option<f64>>> = (0..self.members.len())
            .map(|r| {
                slots
                    .iter()
                    .map(|(slot, named)| {
                        if named.is_some_and(|n| n != r) {
                            return None;
                        }
                        let tm = task_maps.iter().find(|m| m.task == slot.task)?;
                        best_value(tm, &dist[r], self.params.travel_weight)
                    })
                    .collect()
            })
            .collect();
        self.task_maps = task_maps;
        // The optimum, or the last assignment while it holds.
        let best = assign(&values);
        let last: Vec<Option<usize>> = self
            .last
            .iter()
            .map(|s| s.as_ref().and_then(|s| slots.iter().position(|(o, _)| o == s)))
            .collect();
        let held = self.last.iter().zip(&last).all(|(s, l)| s.is_some() == l.is_some());
        let chosen = match Assignment::value_of(&values, &last) {
            Some(total)
                if held
                    && last.iter().flatten().count() == best.slot_of.iter().flatten().count()
                    && best.total <= total + self.params.reassign_margin =>
            {
                last
            }
            _ => best.slot_of,
        };
        let next: Vec<Option<Slot>> = chosen.iter().map(|s| s.map(|k| slots[k].0.clone())).collect();
        let reassigned = next != self.last;
        self.last = next;
        // Goals, the most valuable robot first, each kept out of the goals chosen before.
        let mut order: Vec<usize> = (0..self.members.len()).collect();
        let value_of = |r: usize| chosen[r].and_then(|k| values[r][k]).unwrap_or(f64::NEG_INFINITY);
        order.sort_by(|&a, &b| value_of(b).total_cmp(&value_of(a)).then(a.cmp(&b)));
        let mut ticks: Vec<Option<Tick>> = vec![None; self.members.len()];
        let mut held_goals: Vec<(usize, crate::geom::Point2)> = Vec::new();
        for r in order {
            let task = chosen[r].map(|k| &slots[k].0.task);
            let sub =
                state.with_tasks(Self::set_for(task, tasks)).map_err(|e| Error::Parameter(e.to_string()))?;
            let keep_out: Vec<KeepOut> = held_goals
                .iter()
                .map(|&(o, c)| KeepOut {
                    centre: c,
                    radius: self.members[r].radius + self.members[o].radius + self.params.clearance,
                })
                .collect();
            let own = self.members[r].radius;
            let mut tick = self.lives[r].tick_among(&sub, poses[r], own, &keep_out, &mut |_, _| {})?;
            if task.is_none() {
                tick.goal = Err(NoGoal::Invalid("no task is assigned to this robot".into()));
            }
            // Where the robot stands inside a disc, the disc is only emptied of A_E: at a
            // selection threshold of 0 a goal could still fall there, and is refused.
            if let Ok(g) = &tick.goal
                && keep_out.iter().any(|k| g.pose.position().dist(k.centre) <= k.radius)
            {
                tick.goal = Err(NoGoal::Invalid("every admissible area is held by another robot".into()));
                tick.path = None;
            }
            if let Ok(g) = &tick.goal {
                held_goals.push((r, g.pose.position()));
            }
            ticks[r] = Some(tick);
        }
        Ok(TeamTick {
            t: state.time(),
            slots: slots.into_iter().map(|(s, _)| s).collect(),
            values,
            assignment: chosen,
            reassigned,
            robots: ticks.into_iter().flatten().collect(),
        })
    }
}

/// The names of a configuration's layers.
fn names(c: &Config) -> Vec<&str> {
    c.layers.iter().map(|l| l.name.as_str()).collect()
}

/// The areas of `maps` with A_E ≥ `threshold` and not blocked (searched in the region of
/// interest when the maps have one).
fn admissible(space: &dyn Space, maps: &Maps, threshold: f32) -> Vec<AreaId> {
    let (composed, blocked) = (maps.composed(), maps.blocked());
    let ok = |a: &AreaId| composed[*a] >= threshold && !blocked[*a];
    match maps.region() {
        Some(r) => r.iter().copied().filter(ok).collect(),
        None => (0..space.len()).filter(ok).collect(),
    }
}

/// max over the task's admissible areas that the robot reaches of m(a) − w_d · d(a); `None`
/// when there is none.
fn best_value(tm: &TaskMaps, dist: &[f64], travel_weight: f64) -> Option<f64> {
    let gain = tm.maps.gain();
    tm.admissible
        .iter()
        .filter(|&&a| dist[a].is_finite())
        .map(|&a| gain[a] as f64 - travel_weight * dist[a])
        .max_by(f64::total_cmp)
}

#[cfg(test)]
mod tests;
