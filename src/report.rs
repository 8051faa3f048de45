//! What a run or a tick reports, as typed records: `stam run --json`, `stam play --json` and
//! `stam ros --json` print them, the Python bindings return them, and each reader takes them
//! back as fields, so a value read through any door is the same value.
//!
//! Every record carries [`SCHEMA`], the version of these shapes; a reader refuses a record of
//! another version rather than misread it.
//!
//! - [`RunReport`]: one tick of the world's active set τ(t) on one of its spaces, with β, the
//!   path and a summary of every layer A_E^i and of the composed A_E ([`WorldRunReport`]
//!   gathers them for `stam run`);
//! - [`TickReport`]: one tick of the live loop ([`crate::live::Tick`]), one line of
//!   `stam play --json`;
//! - [`TeamTickReport`] and [`TeamRunReport`]: the same for a team, per robot;
//! - [`SummaryLine`]: the last line of `stam play --json`, the run's figures ([`crate::live::Figures`]).

use crate::formats::topics::{layer_name, path_poses};
use crate::geom::Pose2;
use crate::live::Tick;
use crate::pipeline::Outcome;
use crate::plan::Path;
use crate::space::Space;
use crate::state::Task;
use crate::team::TeamTick;
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The version of the records of this module.
pub const SCHEMA: u32 = 1;

fn schema() -> u32 {
    SCHEMA
}

/// A task as reported: its id, kind and target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRef {
    /// `<kind>-<target>`.
    pub id: String,
    /// Follow, Approach, Avoid, Patrol, …
    pub kind: String,
    /// The entity or place it is about.
    pub target: String,
}

impl From<&Task> for TaskRef {
    fn from(t: &Task) -> Self {
        Self { id: t.id(), kind: format!("{:?}", t.kind), target: t.target.clone() }
    }
}

/// A pose as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseRef {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading, radians.
    pub heading: f64,
}

impl From<Pose2> for PoseRef {
    fn from(p: Pose2) -> Self {
        Self { x: p.x, y: p.y, heading: p.heading }
    }
}

impl From<PoseRef> for Pose2 {
    fn from(p: PoseRef) -> Self {
        Pose2::new(p.x, p.y, p.heading)
    }
}

/// Time spent in the stages of a tick, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StagesMs {
    /// Layers, φ, gain and crop.
    pub maps: f64,
    /// Goal selection.
    pub select: f64,
    /// Planning.
    pub plan: f64,
}

/// One tick of the live loop (one line of `stam play --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TickReport {
    /// [`SCHEMA`].
    #[serde(default = "schema")]
    pub schema: u32,
    /// The time t, seconds.
    pub t: f64,
    /// The primary task of τ(t), if any.
    pub task: Option<TaskRef>,
    /// The ids of τ(t).
    pub tasks: Vec<String>,
    /// β, if any.
    pub goal: Option<PoseRef>,
    /// Why there is no β.
    pub reason: Option<String>,
    /// β is not the last tick's.
    pub goal_changed: bool,
    /// The path's length, metres.
    pub path_length: Option<f64>,
    /// The path was planned afresh.
    pub replanned: bool,
    /// Nodes the planner expanded, when it replanned.
    pub expanded: Option<usize>,
    /// Areas whose layers were evaluated.
    pub areas_evaluated: usize,
    /// Areas where A_E was recomposed.
    pub areas_recomposed: usize,
    /// Areas of the space.
    pub areas: usize,
    /// The robot's pose the tick was made from.
    pub robot: PoseRef,
    /// The tick's time, milliseconds.
    pub ms: f64,
    /// Its stages.
    pub stages_ms: StagesMs,
}

impl TickReport {
    /// The report of `tick` over a space of `areas` areas, the robot at `robot`.
    pub fn of(tick: &Tick, areas: usize, robot: Pose2) -> Self {
        Self {
            schema: SCHEMA,
            t: tick.t,
            task: tick.task.as_ref().map(TaskRef::from),
            tasks: tick.tasks.iter().map(|t| t.id()).collect(),
            goal: tick.goal.as_ref().ok().map(|g| g.pose.into()),
            reason: tick.goal.as_ref().err().map(|e| e.to_string()),
            goal_changed: tick.goal_changed,
            // + 0.0: a path of length −0 (cut to nothing) reads 0.
            path_length: tick.path.as_ref().map(|p| p.length + 0.0),
            replanned: tick.replanned,
            expanded: tick.path.as_ref().filter(|_| tick.replanned).map(|p| p.expanded),
            areas_evaluated: tick.stats.evaluated,
            areas_recomposed: tick.stats.recomposed,
            areas,
            robot: robot.into(),
            ms: tick.times.total,
            stages_ms: StagesMs { maps: tick.times.maps, select: tick.times.select, plan: tick.times.plan },
        }
    }
}

/// A task of τ(t) in a run: whether β is for it and where its layers come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskReport {
    /// Its id.
    pub id: String,
    /// Its kind.
    pub kind: String,
    /// Its target.
    pub target: String,
    /// β is for it.
    pub primary: bool,
    /// The names of its layers.
    pub layers: Vec<String>,
    /// Where they come from ("its own layers", "the shared layers", its kind's defaults).
    pub layers_from: String,
}

/// β of a run, or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GoalReport {
    /// β.
    Found {
        /// x, metres.
        x: f64,
        /// y, metres.
        y: f64,
        /// Heading, radians.
        heading: f64,
        /// Its area.
        area: usize,
        /// m(β) (an f32 map value, widened).
        gain: f64,
        /// A_E(β) (widened from f32).
        likelihood: f64,
        /// How many areas were admissible.
        admissible: usize,
        /// Metres from the primary task's target.
        distance_to_target: Option<f64>,
        /// Metres from each task's target, by task id.
        distance_to_task_targets: BTreeMap<String, f64>,
    },
    /// No β.
    None {
        /// Why.
        none: String,
    },
}

/// A path as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathReport {
    /// Metres.
    pub length: f64,
    /// Mean gain m along it.
    pub mean_gain: f64,
    /// Its areas.
    pub areas: Vec<usize>,
    /// Its poses (x, y, heading), each facing the next, the last as β.
    pub poses: Vec<[f64; 3]>,
}

impl PathReport {
    /// The report of `path` over `space` with gain map `gain`, ending facing `heading`.
    pub fn of(space: &dyn Space, path: &Path, gain: &[f32], heading: Option<f64>) -> Self {
        let poses = path_poses(space, &path.areas, heading).iter().map(|q| [q.x, q.y, q.heading]).collect();
        Self { length: path.length, mean_gain: path.mean_gain(gain), areas: path.areas.clone(), poses }
    }
}

/// The summary of one map of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    /// The layer's name, or "composed".
    pub name: String,
    /// The task the layer is evaluated against (none for "composed").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    /// Smallest value (the map's f32, widened).
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Mean value.
    pub mean: f64,
}

impl MapSummary {
    fn of(name: &str, task: Option<String>, m: &crate::map::AreaMap) -> Self {
        let s = m.summary();
        Self { name: name.into(), task, min: s.min as f64, max: s.max as f64, mean: s.mean as f64 }
    }
}

/// One tick of the world's active set on one of its spaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// The space's name.
    pub space: String,
    /// Its kind (grid, graph, rooms).
    pub kind: String,
    /// Its areas.
    pub areas: usize,
    /// The primary task.
    pub task: TaskRef,
    /// τ(t).
    pub tasks: Vec<TaskReport>,
    /// β.
    pub goal: GoalReport,
    /// The path.
    pub path: Option<PathReport>,
    /// Each layer, then "composed".
    pub affordances: Vec<MapSummary>,
    /// Wall-clock time of the tick, milliseconds.
    pub ms: f64,
}

/// `stam run --json`: the first space's run in front, every run after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldRunReport {
    /// [`SCHEMA`].
    pub schema: u32,
    /// The world's name.
    pub world: String,
    /// The world's time, seconds.
    pub time: f64,
    /// τ(t).
    pub tasks: Vec<TaskReport>,
    /// β on the first space.
    pub goal: GoalReport,
    /// The path on the first space.
    pub path: Option<PathReport>,
    /// The maps of the first space.
    pub affordances: Vec<MapSummary>,
    /// One per space.
    pub runs: Vec<RunReport>,
}

impl WorldRunReport {
    /// The runs of `w`, the first in front.
    pub fn new(w: &World, runs: Vec<RunReport>) -> Option<Self> {
        let first = runs.first()?.clone();
        Some(Self {
            schema: SCHEMA,
            world: w.name.clone(),
            time: w.time,
            tasks: first.tasks,
            goal: first.goal,
            path: first.path,
            affordances: first.affordances,
            runs,
        })
    }
}

/// The task layer `i` of the world's configuration is evaluated against, and the layer's name
/// without the `<task id>/` that a set puts before it.
pub fn layer_task<'a>(w: &'a World, i: usize, primary: &'a Task) -> (&'a Task, &'a str) {
    let layer = &w.config.layers[i];
    let task = layer.task_or(primary);
    (task, layer_name(layer, task))
}

/// The set τ(t) as reported: each task, whether β is for it, and where its layers come from.
pub fn tasks(w: &World, primary: &Task) -> Vec<TaskReport> {
    w.state
        .tasks()
        .iter()
        .map(|t| {
            let is_primary = t.same(primary);
            let layers = (0..w.config.layers.len())
                .map(|i| layer_task(w, i, primary))
                .filter(|(lt, _)| lt.same(t))
                .map(|(_, n)| n.to_string())
                .collect();
            TaskReport {
                id: t.id(),
                kind: format!("{:?}", t.kind),
                target: t.target.clone(),
                primary: is_primary,
                layers,
                layers_from: w.task_layers.source(t, is_primary),
            }
        })
        .collect()
}

/// One tick of the world's active set on its space `index` ([`World::tick`]), as reported,
/// with the outcome itself beside it, for its maps.
pub fn run(w: &World, index: usize, primary: &Task) -> Result<(RunReport, Outcome), crate::Error> {
    let t0 = std::time::Instant::now();
    let out = w.tick(index)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let (name, built, _) = &w.spaces[index];
    let space = built.space();
    let affordances = out
        .layers
        .iter()
        .enumerate()
        .map(|(i, (_, m))| {
            let (task, n) = layer_task(w, i, primary);
            MapSummary::of(n, Some(task.id()), m)
        })
        .chain(std::iter::once(MapSummary::of("composed", None, &out.composed)))
        .collect();
    let target = w.state.entity(&primary.target).map(|e| e.pose.position());
    let goal = match &out.goal {
        Ok(g) => GoalReport::Found {
            x: g.pose.x,
            y: g.pose.y,
            heading: g.pose.heading,
            area: g.area,
            gain: g.gain as f64,
            likelihood: g.likelihood as f64,
            admissible: g.admissible,
            distance_to_target: target.map(|t| t.dist(g.pose.position())),
            distance_to_task_targets: w
                .state
                .tasks()
                .iter()
                .filter_map(|t| {
                    w.state.entity(&t.target).map(|e| (t.id(), e.pose.position().dist(g.pose.position())))
                })
                .collect(),
        },
        Err(why) => GoalReport::None { none: why.to_string() },
    };
    let heading = out.goal.as_ref().ok().map(|g| g.pose.heading);
    let path = out.path.as_ref().map(|p| PathReport::of(space, p, &out.gain, heading));
    let report = RunReport {
        space: name.clone(),
        kind: space.kind().into(),
        areas: space.len(),
        task: primary.into(),
        tasks: tasks(w, primary),
        goal,
        path,
        affordances,
        ms,
    };
    Ok((report, out))
}

/// One robot of a team tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamRobotReport {
    /// The robot's id.
    pub id: String,
    /// The slot it serves.
    pub slot: Option<usize>,
    /// v(r, k) of that slot.
    pub value: Option<f64>,
    /// Its path (in `stam run`'s report; a tick line has only its length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathReport>,
    /// Its tick.
    #[serde(flatten)]
    pub tick: TickReport,
}

/// One tick of a team (one line of `stam play --json` on a team world).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamTickReport {
    /// [`SCHEMA`].
    pub schema: u32,
    /// The time t.
    pub t: f64,
    /// The assignment is not the last tick's.
    pub reassigned: bool,
    /// The slots' task ids.
    pub slots: Vec<String>,
    /// Every robot.
    pub robots: Vec<TeamRobotReport>,
}

impl TeamTickReport {
    /// The report of `tick` for robots `ids` at `poses` over a space of `areas` areas.
    pub fn of(ids: &[String], tick: &TeamTick, areas: usize, poses: &[Pose2]) -> Self {
        let robots = tick
            .robots
            .iter()
            .enumerate()
            .map(|(r, t)| {
                let slot = tick.assignment[r];
                TeamRobotReport {
                    id: ids[r].clone(),
                    slot,
                    value: slot.and_then(|k| tick.values[r][k]),
                    path: None,
                    tick: TickReport::of(t, areas, poses[r]),
                }
            })
            .collect();
        Self {
            schema: SCHEMA,
            t: tick.t,
            reassigned: tick.reassigned,
            slots: tick.slots.iter().map(|s| s.task.id()).collect(),
            robots,
        }
    }
}

/// `stam run --json` on a team world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeamRunReport {
    /// The world's name.
    pub world: String,
    /// The space's name.
    pub space: String,
    /// Wall-clock time of the tick, milliseconds.
    pub ms: f64,
    /// The tick, every robot with its path.
    #[serde(flatten)]
    pub tick: TeamTickReport,
}

/// The last line of `stam play --json`: the run's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryLine<T> {
    /// [`SCHEMA`].
    pub schema: u32,
    /// The figures ([`crate::live::Figures`] for one robot, [`crate::team::TeamFigures`] for a team).
    pub summary: T,
}

impl<T> SummaryLine<T> {
    /// The line of `summary`.
    pub fn new(summary: T) -> Self {
        Self { schema: SCHEMA, summary }
    }
}
