//! The RON world file, as written. See `docs/world-format.md` for a commented example.

use crate::compose::Phi;
use crate::geom::{Point2, Pose2};
use crate::library::Signature;
use crate::select::SelectParams;
use crate::space::{Door, Link, Place, Room, RoomOutline, UnknownPolicy};
use crate::state::{EntityKind, TaskKind};
use crate::timeline::Keyframe;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole world file: `World(…)`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, rename = "World")]
pub struct WorldFile {
    /// Name of the world.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Time t of the state `stam run` evaluates, and where `stam play` starts, seconds.
    #[serde(default)]
    pub time: f64,
    /// The representations of the scene; the first is the one `stam run` uses.
    pub spaces: Vec<SpaceSpec>,
    /// The robot (or give `robots`).
    #[serde(default)]
    pub robot: Option<RobotSpec>,
    /// A team of robots that share the STAM, instead of `robot` ([`crate::team`]).
    #[serde(default)]
    pub robots: Vec<RobotSpec>,
    /// People, robots and objects.
    #[serde(default)]
    pub entities: Vec<EntitySpec>,
    /// CSV files of tracked people (`t,id,x,y[,heading]`, paths relative to the world file):
    /// each id becomes a person moving along its track.
    #[serde(default)]
    pub track_files: Vec<String>,
    /// Fixed sensors (cameras, lidars) `(id, pose, fov, range)`: what a patrol's coverage
    /// affordance counts as watched.
    #[serde(default)]
    pub sensors: Vec<crate::state::Sensor>,
    /// The tasks τ(t), each with an optional time window and its own layers.
    pub tasks: Vec<TaskSpec>,
    /// The a-module: named signatures θ.
    #[serde(default)]
    pub library: BTreeMap<String, Signature>,
    /// The affordances A_E^i, by signature name: unbound, the primary task's (the one-task
    /// form); with `task`, that task's.
    #[serde(default)]
    pub layers: Vec<LayerSpec>,
    /// φ (default: the product with unbound `layers`, else a weighted geometric mean of the
    /// layers' weights).
    #[serde(default)]
    pub phi: Option<Phi>,
    /// λ of the gain map.
    #[serde(default = "default_lambda")]
    pub lambda: f64,
    /// Goal selection.
    #[serde(default)]
    pub select: SelectParams,
    /// Weight w of lost gain in the planner.
    #[serde(default = "default_gain_weight")]
    pub gain_weight: f64,
}

fn default_lambda() -> f64 {
    0.3
}
fn default_gain_weight() -> f64 {
    2.0
}

/// One representation of the environment.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SpaceSpec {
    /// An occupancy grid drawn in text, top row first.
    Grid {
        /// Name, unique among the spaces.
        name: String,
        /// Metres per cell.
        resolution: f64,
        /// Lower-left corner.
        #[serde(default)]
        origin: Point2,
        /// The rows, top first, all of one length.
        rows: Vec<String>,
        /// Characters that are free (default ".").
        #[serde(default = "dot")]
        free: String,
        /// Characters that are unknown (default "?"); every other character is occupied.
        #[serde(default = "question")]
        unknown: String,
        /// Semantic labels given to the cells inside polygons.
        #[serde(default)]
        labels: Vec<LabelSpec>,
    },
    /// A ROS map_server YAML (path relative to the world file).
    RosMap {
        /// Name.
        name: String,
        /// The YAML.
        yaml: String,
        /// Labels.
        #[serde(default)]
        labels: Vec<LabelSpec>,
    },
    /// A topological graph.
    Topological {
        /// Name.
        name: String,
        /// The places.
        places: Vec<Place>,
        /// The edges.
        edges: Vec<EdgeSpec>,
        /// A temporal model file (`stam temporal fit`) for the edges whose link names a model
        /// in `open`: their traversability at the world's time.
        #[serde(default)]
        edge_models: Option<String>,
        /// Edges whose P(open) at the world's time is below this are closed.
        #[serde(default = "half")]
        block_below: f64,
    },
    /// Rooms and doors.
    Rooms {
        /// Name.
        name: String,
        /// The rooms.
        rooms: Vec<Room>,
        /// The doors.
        doors: Vec<Door>,
    },
    /// An LCAS topological map (tmap2 YAML, path relative to the world file).
    Tmap2 {
        /// Name.
        name: String,
        /// The file.
        file: String,
        /// A grid of this world to use for line of sight.
        #[serde(default)]
        obstacles: Option<String>,
    },
    /// A nav2 route graph (GeoJSON, path relative to the world file).
    RouteGraph {
        /// Name.
        name: String,
        /// The file.
        file: String,
        /// A grid of this world to use for line of sight.
        #[serde(default)]
        obstacles: Option<String>,
    },
    /// A lattice graph derived from a grid of this world.
    GraphFromGrid {
        /// Name.
        name: String,
        /// The grid's name.
        grid: String,
        /// Lattice spacing, metres.
        spacing: f64,
    },
    /// Rooms of a grid of this world: laid over it as outlines (doors found in shared walls),
    /// or, with `rooms: []`, found in it ([`crate::segment`]).
    RoomsFromGrid {
        /// Name.
        name: String,
        /// The grid's name.
        grid: String,
        /// The outlines; none to segment the grid.
        #[serde(default)]
        rooms: Vec<RoomOutline>,
        /// Smallest gap that counts as a door, metres.
        #[serde(default = "door_width")]
        min_door_width: f64,
        /// Labels of found rooms, by pointing at them (rooms given as outlines carry their own).
        #[serde(default)]
        labels: Vec<PointLabel>,
        /// Segmentation parameters other than the narrowest door.
        #[serde(default)]
        segmentation: SegmentationSpec,
    },
    /// The room graph of a grid of this world: the rooms found in it ([`crate::segment`]), one
    /// place per room and one per door, edges through the doors as long as the walk inside the
    /// room. The grid gives line of sight.
    RoomGraph {
        /// Name.
        name: String,
        /// The grid's name.
        grid: String,
        /// Smallest gap that counts as a door, metres.
        #[serde(default = "door_width")]
        min_door_width: f64,
        /// Labels of the rooms, by pointing at them.
        #[serde(default)]
        labels: Vec<PointLabel>,
        /// Segmentation parameters other than the narrowest door.
        #[serde(default)]
        segmentation: SegmentationSpec,
    },
}

/// A label given to the room that holds a point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointLabel {
    /// A point in the room.
    pub at: Point2,
    /// The label.
    pub label: String,
}

/// Parameters of the room segmentation ([`crate::segment::Params`]); each defaults to the
/// library's default.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentationSpec {
    /// Rooms with less floor than this (m²) join a neighbour.
    #[serde(default)]
    pub min_room_area: Option<f64>,
    /// Widest passage, metres, that separates two rooms.
    #[serde(default)]
    pub max_door_width: Option<f64>,
    /// Widest gap, metres, across which a wall line is extended as a virtual wall; 0 reads no
    /// wall lines.
    #[serde(default)]
    pub wall_gap: Option<f64>,
}

impl SegmentationSpec {
    /// The parameters, with `min_door_width` as the narrowest door.
    pub fn params(&self, min_door_width: f64) -> crate::segment::Params {
        let d = crate::segment::Params::default();
        crate::segment::Params {
            min_room_area: self.min_room_area.unwrap_or(d.min_room_area),
            door_width: (min_door_width, self.max_door_width.unwrap_or(d.door_width.1)),
            wall_gap: self.wall_gap.unwrap_or(d.wall_gap),
            ..d
        }
    }
}

fn dot() -> String {
    ".".into()
}
fn question() -> String {
    "?".into()
}
fn half() -> f64 {
    0.5
}
fn door_width() -> f64 {
    0.6
}

impl SpaceSpec {
    /// The space's name.
    pub fn name(&self) -> &str {
        match self {
            SpaceSpec::Grid { name, .. }
            | SpaceSpec::RosMap { name, .. }
            | SpaceSpec::Topological { name, .. }
            | SpaceSpec::Rooms { name, .. }
            | SpaceSpec::Tmap2 { name, .. }
            | SpaceSpec::RouteGraph { name, .. }
            | SpaceSpec::GraphFromGrid { name, .. }
            | SpaceSpec::RoomsFromGrid { name, .. }
            | SpaceSpec::RoomGraph { name, .. } => name,
        }
    }
}

/// An entity: standing at `pose`, or moving along `track`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntitySpec {
    /// Unique id, referenced by tasks.
    pub id: String,
    /// Person, robot or object.
    pub kind: EntityKind,
    /// Pose in the map frame (required without a track).
    #[serde(default)]
    pub pose: Option<Pose2>,
    /// Velocity in the map frame, m/s (still entities only; a track gives its own).
    #[serde(default)]
    pub velocity: Point2,
    /// Free tags.
    #[serde(default)]
    pub tags: Vec<String>,
    /// Keyframes to move along.
    #[serde(default)]
    pub track: Option<TrackSpec>,
}

/// A track in the world file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Keyframes `(t: …, x: …, y: …, heading: Some(…))`, times strictly increasing.
    pub keyframes: Vec<Keyframe>,
    /// Stand at the first keyframe before it and at the last one after it (default: absent).
    #[serde(default)]
    pub hold: bool,
}

/// A task with its time window and its layers.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSpec {
    /// Follow, approach, avoid.
    pub kind: TaskKind,
    /// Id of the entity.
    pub target: String,
    /// β is chosen for this task when several are active at once.
    #[serde(default)]
    pub primary: bool,
    /// In a team: the id of the robot that must serve it (default: any).
    #[serde(default)]
    pub robot: Option<String>,
    /// In a team: how many robots serve it, each at its own goal (default 1).
    #[serde(default)]
    pub robots: Option<usize>,
    /// The task's own layers (default: the world's unbound `layers` when it is primary, else
    /// its kind's defaults, [`crate::tasks::default_layers`]).
    #[serde(default)]
    pub layers: Option<Vec<LayerSpec>>,
    /// Active from this time on, seconds (default: always).
    #[serde(default)]
    pub from: Option<f64>,
    /// Active until this time, seconds (default: forever).
    #[serde(default)]
    pub to: Option<f64>,
}

/// A label for the grid cells inside a polygon.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelSpec {
    /// The label.
    pub label: String,
    /// The polygon.
    pub polygon: Vec<Point2>,
}

/// A directed edge (or both directions).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeSpec {
    /// From place.
    pub from: String,
    /// To place.
    pub to: String,
    /// Add the reverse edge too.
    #[serde(default)]
    pub both_ways: bool,
    /// Length, cost, action, properties.
    #[serde(default)]
    pub link: Link,
}

/// A robot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Its id, unique among the robots (default "robot").
    #[serde(default)]
    pub id: Option<String>,
    /// URDF file (relative to the world file) to take the footprint from.
    #[serde(default)]
    pub urdf: Option<String>,
    /// The URDF link to use (default base_link, then base_footprint).
    #[serde(default)]
    pub link: Option<String>,
    /// Inscribed radius, metres, when there is no URDF (or to override it).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Footprint polygon in the base frame, metres (nav2's `footprint`); instead of a radius
    /// or the URDF's geometry.
    #[serde(default)]
    pub footprint: Option<Vec<Point2>>,
    /// Start pose.
    pub pose: Pose2,
    /// Inflation radius, metres.
    #[serde(default = "inflation_radius")]
    pub inflation_radius: f64,
    /// costmap_2d `cost_scaling_factor`.
    #[serde(default = "scaling")]
    pub cost_scaling_factor: f64,
    /// How unknown grid cells are treated.
    #[serde(default)]
    pub unknown: UnknownPolicy,
}

fn inflation_radius() -> f64 {
    0.55
}
fn scaling() -> f64 {
    10.0
}

/// A layer: a signature of the library, maybe a constraint.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerSpec {
    /// Name of the signature in `library`.
    pub signature: String,
    /// Crop areas where the layer is below this.
    #[serde(default)]
    pub crop_below: Option<f32>,
    /// Its weight in a weighted φ (default 1; for unbound world layers, or `phi`'s list).
    #[serde(default)]
    pub weight: Option<f64>,
    /// In the world's `layers`: the id of the task it belongs to (`<kind>-<target>`, e.g.
    /// "avoid-bob").
    #[serde(default)]
    pub task: Option<String>,
}
