//! The environment E: one [`Space`] trait over every representation.
//!
//! An *area* of E (a grid cell, a topological place, a room) is a dense id `0..space.len()`.
//! Affordance functions, φ, the gain map, goal selection and the planner see areas only through
//! this trait, so they run unchanged over each backend:
//!
//! | backend | area | file |
//! | --- | --- | --- |
//! | [`GridSpace`] | an occupancy-grid cell (ROS map conventions) | `grid.rs` |
//! | [`TopoSpace`] | a place of a topological graph (petgraph) | `topo.rs` |
//! | [`RoomSpace`] | a semantic room (polygon) joined to others by doors | `rooms.rs` |
//!
//! Conversions between them (a graph or rooms derived from a grid) are in `convert.rs`.

mod convert;
pub mod edt;
mod fov;
mod grid;
mod rooms;
mod topo;

pub use convert::{RoomOutline, rooms_from_grid, topo_from_grid};
pub use fov::FieldOfView;
pub use grid::{GridSpace, Occupancy, UnknownPolicy};
pub use rooms::{Door, Room, RoomSpace};
pub use topo::{Influence, Link, Place, TopoSpace};

use crate::geom::Point2;

/// Dense id of an area of a [`Space`]: `0..space.len()`.
pub type AreaId = usize;

/// Normalised cost of an area that must never be entered (an obstacle), as `LETHAL_OBSTACLE`
/// (254) in costmap_2d divided by 254.
pub const LETHAL: f32 = 1.0;

/// Normalised cost of an area where the robot's inscribed circle touches an obstacle
/// (costmap_2d `INSCRIBED_INFLATED_OBSTACLE`, 253/254). The robot's centre can't go there either.
pub const INSCRIBED: f32 = 253.0 / 254.0;

/// True when a normalised cost forbids the robot's centre from the area (lethal or inscribed).
pub fn is_lethal(cost: f32) -> bool {
    cost >= INSCRIBED
}

/// One move out of an area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The area reached.
    pub to: AreaId,
    /// Metric length of the move, metres (> 0).
    pub length: f64,
    /// Normalised traversal cost of the move itself in [0, 1] (an edge's cost; 0 on grids).
    pub cost: f32,
}

/// A representation of the environment E whose areas are numbered `0..len()`.
///
/// The required methods are what every backend can answer; the provided ones are conveniences
/// built on them that a backend may override when it can do better (a grid finds the cells in a
/// disc without scanning the whole map).
pub trait Space: Send + Sync {
    /// Number of areas.
    fn len(&self) -> usize;
    /// Metric position of the area (cell centre, place pose, room centroid).
    fn centre(&self, area: AreaId) -> Point2;
    /// Metric extent of the area in m² (cell size, influence zone, room floor).
    fn extent(&self, area: AreaId) -> f64;
    /// Semantic label of the area, if it has one.
    fn label(&self, area: AreaId) -> Option<&str>;
    /// Unique name of the area (a room's or a place's name), where the representation names its
    /// areas. Default: none (grid cells).
    fn name(&self, _area: AreaId) -> Option<&str> {
        None
    }
    /// Static normalised cost in [0, 1] ([`LETHAL`] for an obstacle).
    fn static_cost(&self, area: AreaId) -> f32;
    /// Clears `out` and fills it with the moves out of `area`.
    fn neighbours(&self, area: AreaId, out: &mut Vec<Step>);
    /// The area that holds point `p`, if any.
    fn locate(&self, p: Point2) -> Option<AreaId>;
    /// Whether `to` is visible from `from` (nothing in E blocks the segment).
    fn line_of_sight(&self, from: Point2, to: Point2) -> bool;
    /// Short name of the representation ("grid", "topological", "rooms").
    fn kind(&self) -> &'static str;

    /// True when the space has no area.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when `a` is a corridor area: it has exactly two neighbours, and the moves between
    /// it and each of them go both ways. A* passes along corridors without queueing their
    /// areas, which changes no result. Default: false (no area is treated as a corridor).
    fn is_corridor(&self, _a: AreaId) -> bool {
        false
    }

    /// A lower bound on the length of any path from `a` to `b`, used by A*. It must be
    /// *consistent*: for every step `a → c` of length `l`, `heuristic(a, b) ≤ l + heuristic(c, b)`
    /// (which also makes it admissible). The planner closes each area once, so an admissible but
    /// inconsistent heuristic could return a longer path. Default: the distance between the
    /// centres, consistent whenever every step is at least as long as the distance between its
    /// ends.
    fn heuristic(&self, a: AreaId, b: AreaId) -> f64 {
        self.centre(a).dist(self.centre(b))
    }

    /// Clears `out` and fills it with the areas whose centre lies within `radius` of `centre`.
    /// Default: a scan over all areas.
    fn areas_within(&self, centre: Point2, radius: f64, out: &mut Vec<AreaId>) {
        out.clear();
        let r2 = radius * radius;
        out.extend((0..self.len()).filter(|&a| self.centre(a).dist2(centre) <= r2));
    }

    /// Distance in metres from each area to the nearest obstacle, where the representation
    /// knows it (a grid, by a distance transform); `None` otherwise. Used for inflation.
    fn obstacle_distance(&self) -> Option<Vec<f64>> {
        None
    }

    /// The space as a regular grid, for evaluators with a row-by-row fast path
    /// ([`Evaluator::fill`](crate::affordance::Evaluator::fill)). Only [`GridSpace`] says yes.
    fn as_grid(&self) -> Option<&GridSpace> {
        None
    }

    /// Axis-aligned bounding box of the space, (lower-left, upper-right), from area centres.
    fn bounds(&self) -> (Point2, Point2) {
        let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for a in 0..self.len() {
            let c = self.centre(a);
            lo = Point2::new(lo.x.min(c.x), lo.y.min(c.y));
            hi = Point2::new(hi.x.max(c.x), hi.y.max(c.y));
        }
        (lo, hi)
    }
}

/// Errors in building a space from user data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// A grid resolution that is not a positive finite number.
    #[error("grid resolution must be a positive finite number of metres per cell, got {0}")]
    BadResolution(f64),
    /// Grid dimensions that do not match the cells given.
    #[error("grid of {width}×{height} needs {expected} cells, got {got}")]
    BadGridSize {
        /// Width in cells.
        width: usize,
        /// Height in cells.
        height: usize,
        /// width × height.
        expected: usize,
        /// Cells supplied.
        got: usize,
    },
    /// A grid with no cell, a graph with no place, rooms with no room.
    #[error("the {0} has no area")]
    Empty(&'static str),
    /// A coordinate, radius or length that is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NotFinite {
        /// What the number is.
        what: String,
        /// The value.
        value: f64,
    },
    /// A polygon with fewer than three vertices.
    #[error("polygon of {what} has {got} vertices; at least 3 are needed")]
    PolygonTooSmall {
        /// Whose polygon.
        what: String,
        /// Vertices given.
        got: usize,
    },
    /// A polygon with zero area.
    #[error("polygon of {0} has zero area")]
    DegeneratePolygon(String),
    /// A reference (an edge end, a door's room) to an area that does not exist.
    #[error("{what} refers to unknown {kind} '{name}'")]
    UnknownArea {
        /// Which item holds the reference.
        what: String,
        /// Place or room.
        kind: &'static str,
        /// The name that was not found.
        name: String,
    },
    /// Two areas with the same name.
    #[error("two {kind}s are named '{name}'")]
    DuplicateName {
        /// Place or room.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A number outside its documented range.
    #[error("{what} must be {expected}, got {value}")]
    OutOfRange {
        /// What the number is.
        what: String,
        /// The range, in words.
        expected: &'static str,
        /// The value.
        value: f64,
    },
}

/// Checks that `v` is finite, naming it in the error.
pub(crate) fn finite(what: impl FnOnce() -> String, v: f64) -> Result<f64, SpaceError> {
    if v.is_finite() { Ok(v) } else { Err(SpaceError::NotFinite { what: what(), value: v }) }
}

/// Checks a polygon: at least three finite vertices and a non-zero area.
pub(crate) fn check_polygon(what: &str, poly: &[Point2]) -> Result<(), SpaceError> {
    if poly.len() < 3 {
        return Err(SpaceError::PolygonTooSmall { what: what.to_string(), got: poly.len() });
    }
    for (i, p) in poly.iter().enumerate() {
        finite(|| format!("vertex {i} of {what} (x)"), p.x)?;
        finite(|| format!("vertex {i} of {what} (y)"), p.y)?;
    }
    if crate::geom::polygon_area(poly) <= 1e-12 {
        return Err(SpaceError::DegeneratePolygon(what.to_string()));
    }
    Ok(())
}
