//! The `/stam` topic tree: one set of topics, types and frames for every writer.
//!
//! `stam run --bag`, `stam play --bag` and the ROS 2 node (`stam ros`) write what a tick found
//! through [`TopicTree`] into a [`Sink`]: the MCAP bag writer ([`crate::formats::bag::Bag`])
//! and the node's publishers implement it, so the three give the same topics with the same
//! messages, written on the same changes.
//!
//! | topic | type | written |
//! | --- | --- | --- |
//! | `/stam/cost` | `nav_msgs/msg/OccupancyGrid` | once per map |
//! | `/stam/costmap_filter_info` | `nav2_msgs/msg/CostmapFilterInfo` | once per map: type 0 (keepout), base 0, multiplier 1, naming the mask |
//! | `/stam/robot` | `geometry_msgs/msg/PoseStamped` | every tick: the robot's pose the tick used |
//! | `/stam/keepout_mask` | `nav_msgs/msg/OccupancyGrid` | the first tick and when the crop changed: 100 where a constraint crops, 0 elsewhere |
//! | `/stam/<kind>_<target>/composed` | `nav_msgs/msg/OccupancyGrid` | the first tick, then when A_E changed, at most once per grid period: A_E of the set, under the primary task |
//! | `/stam/<kind>_<target>/gain` | `nav_msgs/msg/OccupancyGrid` | with A_E: m |
//! | `/stam/<kind>_<target>/affordance/<layer>` | `nav_msgs/msg/OccupancyGrid` | with layers on: each A_E^i under its own task, the first tick and when layers changed, at most once per grid period |
//! | `/stam/<kind>_<target>/goal` | `geometry_msgs/msg/PoseStamped` | the first tick and when β changed |
//! | `/stam/<kind>_<target>/path` | `nav_msgs/msg/Path` | the first tick, when β changed and when replanned; the last pose faces as β |
//!
//! A tick with no active task writes only `/stam/robot`. Every message is stamped with the
//! tick's time and framed in the tree's global frame (`map` by default). Grids are 0–100,
//! −1 where unknown or NaN ([`msg::occupancy_grid`]).
//!
//! The grid period ([`TopicTree::with_grid_period`]) bounds how often the full-size maps A_E,
//! m and A_E^i go out: a change is written at once when the period since the last write has
//! passed, else at the first tick after it (a change is never lost, only delayed). β, the
//! path, the robot and the mask, which nav2 acts on, follow every tick. A bag writes every
//! change (period 0); the node, at most once a second by default (`--grid-rate`).

use crate::formats::msg::{self, CostmapFilterInfo, OccupancyGrid, Path, PoseStamped};
use crate::geom::Pose2;
use crate::pipeline::{Config, Layer, Maps, Outcome};
use crate::space::{AreaId, GridSpace, Space};
use crate::state::Task;
use std::borrow::Cow;

/// The cost map.
pub const COST: &str = "/stam/cost";
/// nav2's costmap filter info, naming [`KEEPOUT_MASK`].
pub const FILTER_INFO: &str = "/stam/costmap_filter_info";
/// The keepout mask for nav2's keepout filter.
pub const KEEPOUT_MASK: &str = "/stam/keepout_mask";
/// The robot's pose.
pub const ROBOT: &str = "/stam/robot";

/// Where the tree's messages go: a bag, a node's publishers, a test's list.
pub trait Sink {
    /// What a write can fail with.
    type Error;
    /// Writes a grid (the message is the sink's: a publisher sends it without a copy).
    fn grid(&mut self, topic: &str, m: OccupancyGrid) -> Result<(), Self::Error>;
    /// Writes a pose.
    fn pose(&mut self, topic: &str, m: PoseStamped) -> Result<(), Self::Error>;
    /// Writes a path.
    fn path(&mut self, topic: &str, m: Path) -> Result<(), Self::Error>;
    /// Writes costmap filter info.
    fn filter_info(&mut self, topic: &str, m: CostmapFilterInfo) -> Result<(), Self::Error>;
}

/// A ROS topic name from free text: letters, digits and `_`, not starting with a digit.
pub fn topic_part(s: &str) -> String {
    let mut t: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if t.is_empty() || t.starts_with(|c: char| c.is_ascii_digit()) {
        t.insert(0, '_');
    }
    t
}

/// The topic root of a task: `/stam/<kind>_<target>`.
pub fn task_topic(task: &Task) -> String {
    format!("/stam/{}_{}", topic_part(&format!("{:?}", task.kind)), topic_part(&task.target))
}

/// A layer's name without the `<task id>/` that a set of tasks puts before it.
pub fn layer_name<'a>(layer: &'a Layer, task: &Task) -> &'a str {
    layer.name.strip_prefix(&format!("{}/", task.id())).unwrap_or(&layer.name)
}

/// The topic of layer `layer` of a set whose primary task is `primary`: under the layer's own
/// task, `/stam/<kind>_<target>/affordance/<layer>`.
pub fn layer_topic(layer: &Layer, primary: &Task) -> String {
    let task = layer.task_or(primary);
    format!("{}/affordance/{}", task_topic(task), topic_part(layer_name(layer, task)))
}

/// The path's areas as poses, each facing the next area; the last takes `last_heading` (β's,
/// facing the person) where given, so that a controller ends the path facing the way β does.
pub fn path_poses(space: &dyn Space, areas: &[AreaId], last_heading: Option<f64>) -> Vec<Pose2> {
    let pts: Vec<_> = areas.iter().map(|&a| space.centre(a)).collect();
    pts.iter()
        .enumerate()
        .map(|(k, q)| {
            let (a, b) = if k + 1 < pts.len() {
                (*q, pts[k + 1])
            } else if k > 0 {
                (pts[k - 1], *q)
            } else {
                (*q, *q)
            };
            let along = (b.y - a.y).atan2(b.x - a.x);
            let heading = if k + 1 == pts.len() { last_heading.unwrap_or(along) } else { along };
            Pose2::new(q.x, q.y, heading)
        })
        .collect()
}

/// What changed in a tick, which decides what the tree writes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Changes {
    /// β changed (or was lost).
    pub goal: bool,
    /// The path was planned afresh.
    pub path: bool,
    /// A_E, m and the crop were recomposed somewhere.
    pub maps: bool,
    /// Some layer A_E^i changed.
    pub layers: bool,
}

impl Changes {
    /// Everything: a one-shot run, or the first tick.
    pub const ALL: Changes = Changes { goal: true, path: true, maps: true, layers: true };
}

/// One tick as the tree writes it.
pub struct Frame<'a> {
    /// The time t, seconds.
    pub t: f64,
    /// The primary task of τ(t), if any.
    pub task: Option<&'a Task>,
    /// The robot's pose the tick used.
    pub robot: Pose2,
    /// β, if any.
    pub goal: Option<Pose2>,
    /// The path's areas, if any.
    pub path: Option<&'a [AreaId]>,
    /// The configuration the maps were composed with (for the layers' tasks and names).
    pub config: &'a Config,
    /// The maps.
    pub maps: MapsOf<'a>,
    /// What changed since the last tick.
    pub changes: Changes,
}

/// Where a frame's maps come from: the live loop's kept maps, or a one-shot outcome.
#[derive(Clone, Copy)]
pub enum MapsOf<'a> {
    /// [`crate::live::Live::maps`].
    Live(&'a Maps),
    /// [`crate::pipeline::Stam::tick`]'s outcome.
    Once(&'a Outcome),
}

impl MapsOf<'_> {
    fn composed(&self) -> &[f32] {
        match self {
            MapsOf::Live(m) => m.composed(),
            MapsOf::Once(o) => &o.composed,
        }
    }
    fn gain(&self) -> &[f32] {
        match self {
            MapsOf::Live(m) => m.gain(),
            MapsOf::Once(o) => &o.gain,
        }
    }
    fn blocked(&self) -> &[bool] {
        match self {
            MapsOf::Live(m) => m.blocked(),
            MapsOf::Once(o) => &o.blocked,
        }
    }
    fn layer(&self, i: usize) -> Option<Cow<'_, [f32]>> {
        match self {
            MapsOf::Live(m) => m.layer(i).map(|c| match c {
                Cow::Borrowed(b) => Cow::Borrowed(&b[..]),
                Cow::Owned(o) => Cow::Owned(o.into_vec()),
            }),
            MapsOf::Once(o) => o.layers.get(i).map(|(_, m)| Cow::Borrowed(&m[..])),
        }
    }
}

/// Writes the topic tree, tick after tick, into a [`Sink`].
#[derive(Debug, Clone)]
pub struct TopicTree {
    /// The frame of every message (`map`).
    pub frame: String,
    /// Write each A_E^i too.
    pub layers: bool,
    /// No tick written since the last map: the next one writes everything.
    first: bool,
    /// Least time between two writes of the full-size maps, seconds (0: every change).
    grid_period: f64,
    /// When A_E and m, and the layers, were last written.
    grids_at: Option<f64>,
    layers_at: Option<f64>,
    /// Changes not yet written: of A_E and m, of the layers.
    grids_due: bool,
    layers_due: bool,
    /// The keepout mask last written (kept in place: no allocation per tick).
    mask: Vec<bool>,
}

impl TopicTree {
    /// A tree in frame `frame`, with or without the layers.
    pub fn new(frame: impl Into<String>, layers: bool) -> Self {
        Self {
            frame: frame.into(),
            layers,
            first: true,
            grid_period: 0.0,
            grids_at: None,
            layers_at: None,
            grids_due: false,
            layers_due: false,
            mask: Vec::new(),
        }
    }

    /// The full-size maps (A_E, m, each A_E^i) written at most once per `seconds` (a change is
    /// delayed to the first tick after the period, never lost); 0 or less: every change.
    pub fn with_grid_period(mut self, seconds: f64) -> Self {
        self.grid_period = if seconds.is_finite() { seconds.max(0.0) } else { 0.0 };
        self
    }

    /// No mask written since the last map.
    fn first_mask(&self) -> bool {
        self.mask.is_empty()
    }

    /// Whether maps last written at `at` may be written again at `t`.
    fn period_over(&self, at: Option<f64>, t: f64) -> bool {
        // A clock that went back counts as a period over.
        at.is_none_or(|a| t < a || t - a >= self.grid_period - 1e-9)
    }

    /// A new map E and its cost: [`COST`] and [`FILTER_INFO`]; the next tick writes every
    /// topic.
    pub fn map<S: Sink>(
        &mut self,
        sink: &mut S,
        t: f64,
        grid: &GridSpace,
        cost: &[f32],
    ) -> Result<(), S::Error> {
        self.first = true;
        sink.grid(COST, msg::occupancy_grid(grid, cost, t, &self.frame))?;
        let info = CostmapFilterInfo {
            header: msg::Header { stamp: msg::Time::from_seconds(t), frame_id: self.frame.clone() },
            filter_type: 0,
            filter_mask_topic: KEEPOUT_MASK.into(),
            base: 0.0,
            multiplier: 1.0,
        };
        sink.filter_info(FILTER_INFO, info)
    }

    /// One tick over `grid`: what changed, as the table of the module says.
    pub fn tick<S: Sink>(&mut self, sink: &mut S, grid: &GridSpace, f: &Frame) -> Result<(), S::Error> {
        let c = if std::mem::take(&mut self.first) { Changes::ALL } else { f.changes };
        let (t, frame) = (f.t, self.frame.as_str());
        sink.pose(ROBOT, msg::pose_stamped(f.robot, t, frame))?;
        let Some(task) = f.task else { return Ok(()) };
        let root = task_topic(task);
        if let (Some(goal), true) = (f.goal, c.goal) {
            sink.pose(&format!("{root}/goal"), msg::pose_stamped(goal, t, frame))?;
        }
        if let (Some(areas), true) = (f.path, c.goal || c.path) {
            let poses = path_poses(grid, areas, f.goal.map(|g| g.heading));
            sink.path(&format!("{root}/path"), msg::path(&poses, t, frame))?;
        }
        // The mask when the crop itself changed (A_E may change where nothing is cropped).
        let blocked = f.maps.blocked();
        if c.maps && (self.first_mask() || self.mask != blocked) {
            sink.grid(KEEPOUT_MASK, msg::occupancy_mask(grid, blocked, t, frame))?;
            self.mask.clear();
            self.mask.extend_from_slice(blocked);
        }
        self.grids_due |= c.maps;
        if self.grids_due && self.period_over(self.grids_at, t) {
            sink.grid(&format!("{root}/composed"), msg::occupancy_grid(grid, f.maps.composed(), t, frame))?;
            sink.grid(&format!("{root}/gain"), msg::occupancy_grid(grid, f.maps.gain(), t, frame))?;
            (self.grids_due, self.grids_at) = (false, Some(t));
        }
        self.layers_due |= self.layers && c.layers;
        if self.layers_due && self.period_over(self.layers_at, t) {
            for (i, layer) in f.config.layers.iter().enumerate() {
                if let Some(values) = f.maps.layer(i) {
                    sink.grid(&layer_topic(layer, task), msg::occupancy_grid(grid, &values, t, frame))?;
                }
            }
            (self.layers_due, self.layers_at) = (false, Some(t));
        }
        Ok(())
    }
}

/// A sink that keeps every message's topic, in order (for tests and for listing a tree).
#[derive(Debug, Clone, Default)]
pub struct Topics(pub Vec<String>);

impl Sink for Topics {
    type Error = std::convert::Infallible;
    fn grid(&mut self, topic: &str, _: OccupancyGrid) -> Result<(), Self::Error> {
        self.0.push(topic.into());
        Ok(())
    }
    fn pose(&mut self, topic: &str, _: PoseStamped) -> Result<(), Self::Error> {
        self.0.push(topic.into());
        Ok(())
    }
    fn path(&mut self, topic: &str, _: Path) -> Result<(), Self::Error> {
        self.0.push(topic.into());
        Ok(())
    }
    fn filter_info(&mut self, topic: &str, _: CostmapFilterInfo) -> Result<(), Self::Error> {
        self.0.push(topic.into());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_size_maps_go_out_at_most_once_per_period_and_no_change_is_lost() {
        use crate::space::Space;
        let grid = GridSpace::from_ascii(&["...", "..."], 1.0, crate::geom::Point2::new(0.0, 0.0), ".", "")
            .expect("a grid");
        let n = grid.len();
        let out = Outcome {
            layers: Vec::new(),
            composed: crate::map::AreaMap::filled(n, 0.5),
            gain: crate::map::AreaMap::filled(n, 0.5),
            blocked: vec![false; n],
            goal: Err(crate::select::NoGoal::Invalid("none".into())),
            path: None,
            affordance_time: Default::default(),
            decision_time: Default::default(),
        };
        let config = Config::new(Vec::new());
        let task = Task::new(crate::state::TaskKind::Follow, "alice");
        // Ticks at 10 Hz for 2 s; A_E changes at every tick, then only at t = 1.25.
        let run = |changing: &dyn Fn(f64) -> bool| {
            let mut tree = TopicTree::new("map", false).with_grid_period(1.0);
            let mut sink = Topics::default();
            let mut at = Vec::new();
            for k in 0..=20 {
                let t = k as f64 * 0.1;
                let before = sink.0.len();
                let f = Frame {
                    t,
                    task: Some(&task),
                    robot: Pose2::default(),
                    goal: None,
                    path: None,
                    config: &config,
                    maps: MapsOf::Once(&out),
                    changes: Changes { maps: changing(t), ..Changes::default() },
                };
                tree.tick(&mut sink, &grid, &f).expect("no error");
                if sink.0[before..].iter().any(|s| s.ends_with("/composed")) {
                    at.push(k);
                }
                let masks = sink.0[before..].iter().filter(|s| *s == KEEPOUT_MASK).count();
                assert_eq!(masks, usize::from(k == 0), "the crop never changes: the mask once");
            }
            at
        };
        assert_eq!(run(&|_| true), [0, 10, 20], "every change, once a second");
        assert_eq!(
            run(&|t| (t - 1.2).abs() < 1e-9),
            [0, 12],
            "a lone change at once when the period is over"
        );
        assert_eq!(run(&|t| (t - 0.3).abs() < 1e-9), [0, 10], "a change within the period waits for its end");
        // A crop that changes goes out at once, whatever the period.
        let mut cropped = out.clone();
        cropped.blocked[0] = true;
        let mut tree = TopicTree::new("map", false).with_grid_period(1.0);
        let mut sink = Topics::default();
        for (k, o) in [&out, &out, &cropped, &cropped, &out].into_iter().enumerate() {
            let f = Frame {
                t: k as f64 * 0.1,
                task: Some(&task),
                robot: Pose2::default(),
                goal: None,
                path: None,
                config: &config,
                maps: MapsOf::Once(o),
                changes: Changes { maps: true, ..Changes::default() },
            };
            tree.tick(&mut sink, &grid, &f).expect("no error");
        }
        assert_eq!(sink.0.iter().filter(|s| *s == KEEPOUT_MASK).count(), 3, "{:?}", sink.0);
    }

    #[test]
    fn topic_names_are_ros_names() {
        assert_eq!(topic_part("Follow alice-2"), "follow_alice_2");
        assert_eq!(topic_part("2nd"), "_2nd");
        let t = Task::new(crate::state::TaskKind::Follow, "Alice");
        assert_eq!(task_topic(&t), "/stam/follow_alice");
    }
}
