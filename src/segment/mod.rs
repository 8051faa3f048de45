//! Rooms and doors from an occupancy grid.
//!
//! The semantic-room backend of E ([`crate::space::RoomSpace`]) needs rooms; a robot's map has
//! only cells. This module finds them: [`segment`] takes the free cells of a raster and returns
//! a [`Segmentation`], one label per cell, rooms (cells, outline, centroid) and the doors
//! between them.
//!
//! ## Method
//!
//! A door is a narrow passage between two wider spaces. On the distance transform d(p) (the
//! clearance of each free cell) a door is a *saddle*: the highest point of the lowest path
//! between two maxima. The segmentation is a watershed on −d with persistence merging
//! (topological persistence, as in ToMATo, Chazal et al. 2013): cells are flooded in order of
//! decreasing clearance; each new maximum starts a basin; where two basins meet at a cell of
//! clearance s, they stay apart only when the meeting point looks like a door:
//!
//! - 2s is at most the widest door (`door_width.1`),
//! - s ≤ `saddle_ratio` × the lower basin's peak (the passage is clearly narrower than the
//!   spaces it joins), and the peak is at least `min_depth` above s.
//!
//! Otherwise they merge: a corridor's many shallow maxima become one room, an L-shaped room
//! stays whole. Basins with less floor than `min_room_area` join the neighbour with which they
//! share the longest border.
//!
//! Clearance misses a room whose opening is as wide as the room, or whose wall the scan saw
//! only in pieces. Before the flood, [`walls`] reads the building's structure as ROSE² does:
//! the walls' dominant direction, the wall lines along and across it, and a *virtual wall*
//! across each gap of a line where the space beside the gap runs on along the wall (a door, a
//! room's open side; not a corridor between two rooms that face each other). The flood treats
//! virtual walls as obstacles, and a narrowing that no wall line passes must be narrower
//! (`off_line_ratio` in place of `saddle_ratio`), between spaces that already hold
//! `off_line_area` of floor each, to separate two rooms.
//!
//! Furniture and scan clutter would create false saddles (a gap between a table and a wall).
//! Before the distance transform, *clutter* is taken out: obstacle blobs that do not touch the
//! map's outer obstacle mass and are small or compact ([`clutter`]). Walls, even free-standing
//! ones, are long and thin and stay. Clutter cells are never labelled: a segmentation labels
//! the free cells it was given, nothing else.
//!
//! Why this and not a Voronoi graph: the survey of Bormann et al. (ICRA 2016) found Voronoi
//! segmentation the most accurate of the classic methods; its critical points are the same
//! saddles of the clearance (a Voronoi-graph node of locally minimal clearance is a saddle of
//! d). The watershed finds them on the raster directly, in linear time, and the persistence
//! rule replaces the survey's heuristic merging of small segments. `docs/rooms.md` gives the
//! scores on the survey's benchmark.
//!
//! ## Outputs
//!
//! [`Segmentation::labels`] is row-major with row 0 at the grid's bottom (y up), as
//! [`crate::space::GridSpace`] stores cells; [`score`] scores it against a ground truth;
//! [`graph`] turns it into a room graph for the topological backend, and
//! [`export`] into a [`crate::space::RoomSpace`] or a world's RON `Rooms` block.

pub mod clutter;
pub mod export;
pub mod graph;
mod regions;
pub mod runs;
pub mod score;
#[cfg(test)]
mod tests;
pub mod walls;
mod watershed;

use crate::error::ParamError;
use crate::geom::Point2;
use crate::space::GridSpace;
use serde::Serialize;

/// Parameters of [`segment`], in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Rooms with less floor than this (m²) join a neighbour.
    pub min_room_area: f64,
    /// Narrowest and widest opening, metres, that counts as a door. Openings narrower than
    /// the first are not listed as doors (nothing passes); passages wider than the second
    /// never separate rooms.
    pub door_width: (f64, f64),
    /// A passage separates two spaces when its half-width is at most this fraction of the
    /// smaller space's clearance.
    pub saddle_ratio: f64,
    /// ... and when the smaller space's clearance exceeds the passage's half-width by this
    /// much, metres.
    pub min_depth: f64,
    /// Obstacle blobs apart from the walls with at most this area (m²) may be clutter.
    pub clutter_area: f64,
    /// Widest gap, metres, across which a wall line is extended as a virtual wall
    /// ([`walls`]); 0 reads no wall lines.
    pub wall_gap: f64,
    /// In place of `saddle_ratio`, for a passage that no wall line passes (furniture against
    /// a wall, a funnel-shaped room): such a passage must be narrower to separate two spaces.
    /// At most `saddle_ratio` counts; without wall lines it is unused.
    pub off_line_ratio: f64,
    /// ... and the smaller of the two spaces must already hold this much floor (m²) above the
    /// passage when the flood meets it: a pocket beside a cabinet does not split a room.
    pub off_line_area: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            min_room_area: 2.5,
            door_width: (0.5, 2.0),
            saddle_ratio: 0.75,
            min_depth: 0.15,
            clutter_area: 12.0,
            wall_gap: 2.0,
            off_line_ratio: 0.6,
            off_line_area: 1.5,
        }
    }
}

impl Params {
    /// The names [`Params::set`] takes.
    pub const NAMES: [&'static str; 9] = [
        "min_room_area",
        "door_min",
        "door_max",
        "saddle_ratio",
        "min_depth",
        "clutter_area",
        "wall_gap",
        "off_line_ratio",
        "off_line_area",
    ];

    /// Sets one parameter by its field's name (`door_min` and `door_max` for the two ends of
    /// `door_width`), for parameter studies and tools; false, and nothing set, for a name not
    /// in [`Params::NAMES`]. Ranges are checked by [`Params::validate`].
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match name {
            "min_room_area" => self.min_room_area = value,
            "door_min" => self.door_width.0 = value,
            "door_max" => self.door_width.1 = value,
            "saddle_ratio" => self.saddle_ratio = value,
            "min_depth" => self.min_depth = value,
            "clutter_area" => self.clutter_area = value,
            "wall_gap" => self.wall_gap = value,
            "off_line_ratio" => self.off_line_ratio = value,
            "off_line_area" => self.off_line_area = value,
            _ => return false,
        }
        true
    }

    /// Checks every parameter's range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let bad = |what: &'static str, expected: &'static str, value: f64| ParamError {
            of: "segmentation",
            what,
            expected,
            value,
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if !nonneg(self.min_room_area) {
            return Err(bad("min_room_area", "a finite number of m² ≥ 0", self.min_room_area));
        }
        if !nonneg(self.door_width.0) {
            return Err(bad("door_width.0", "a finite number of metres ≥ 0", self.door_width.0));
        }
        if !(pos(self.door_width.1) && self.door_width.1 >= self.door_width.0) {
            return Err(bad("door_width.1", "a finite number of metres ≥ door_width.0", self.door_width.1));
        }
        if !(self.saddle_ratio.is_finite() && self.saddle_ratio > 0.0 && self.saddle_ratio <= 1.0) {
            return Err(bad("saddle_ratio", "in (0, 1]", self.saddle_ratio));
        }
        if !nonneg(self.min_depth) {
            return Err(bad("min_depth", "a finite number of metres ≥ 0", self.min_depth));
        }
        if !nonneg(self.clutter_area) {
            return Err(bad("clutter_area", "a finite number of m² ≥ 0", self.clutter_area));
        }
        if !nonneg(self.wall_gap) {
            return Err(bad("wall_gap", "a finite number of metres ≥ 0", self.wall_gap));
        }
        if !(self.off_line_ratio.is_finite() && self.off_line_ratio > 0.0 && self.off_line_ratio <= 1.0) {
            return Err(bad("off_line_ratio", "in (0, 1]", self.off_line_ratio));
        }
        if !nonneg(self.off_line_area) {
            return Err(bad("off_line_area", "a finite number of m² ≥ 0", self.off_line_area));
        }
        Ok(())
    }
}

/// Where a raster lies in the world: cell (i, j)'s lower-left corner is at
/// `origin + R(yaw)·(i, j)·resolution`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The raster's lower-left corner.
    pub origin: Point2,
    /// Metres per cell.
    pub resolution: f64,
    /// Rotation of the raster, radians.
    pub yaw: f64,
}

impl Frame {
    /// The frame of a grid.
    pub fn of(grid: &GridSpace) -> Self {
        Self { origin: grid.origin(), resolution: grid.resolution(), yaw: grid.yaw() }
    }
    /// World point at fractional cell coordinates.
    pub fn at(&self, fx: f64, fy: f64) -> Point2 {
        let (s, c) = self.yaw.sin_cos();
        let (x, y) = (fx * self.resolution, fy * self.resolution);
        Point2::new(self.origin.x + c * x - s * y, self.origin.y + s * x + c * y)
    }
}

/// The free cells of a raster to segment, row-major, row 0 at the bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Per cell: free.
    pub free: Vec<bool>,
}

impl Raster {
    /// The free cells of a grid (unknown cells are not free, whatever the grid's policy for
    /// planning: a room is floor that was seen).
    pub fn of(grid: &GridSpace) -> Self {
        let free = grid.cells().iter().map(|&c| c == crate::space::Occupancy::Free).collect();
        Self { width: grid.width(), height: grid.height(), free }
    }
}

/// One room found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundRoom {
    /// Its label in [`Segmentation::labels`] (1, 2, …).
    pub id: u32,
    /// Number of cells.
    pub cells: usize,
    /// Floor area, m².
    pub area: f64,
    /// Mean of its cells' centres.
    pub centroid: Point2,
    /// Its cell of greatest clearance (inside the room, where the centroid of a ring-shaped
    /// corridor may not be): the room graph's node.
    pub anchor: Point2,
    /// Outer outline, simplified, counter-clockwise, world coordinates.
    pub outline: Vec<Point2>,
    /// Its holes of at least `min_room_area` (a ring corridor's inner rooms, a shaft), each an
    /// outline simplified like the outer one, clockwise.
    pub holes: Vec<Vec<Point2>>,
}

/// One door: an opening where two rooms meet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoundDoor {
    /// Centre of the opening.
    pub position: Point2,
    /// Width of the opening, metres.
    pub width: f64,
    /// The two rooms, by id, lower first.
    pub rooms: (u32, u32),
    /// A cell of each room at the opening (row-major index, the nearest to its centre), in the
    /// order of `rooms`.
    pub cells: (usize, usize),
}

/// The result of [`segment`].
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The raster's frame.
    pub frame: Frame,
    /// Per cell, row-major, row 0 at the bottom: the room id (1, 2, …), 0 for no room.
    pub labels: Vec<u32>,
    /// The rooms, in id order (`rooms[k].id == k + 1`).
    pub rooms: Vec<FoundRoom>,
    /// The doors.
    pub doors: Vec<FoundDoor>,
}

impl Segmentation {
    /// The cell (row-major index) at a world point, if it is on the raster.
    pub fn cell_at(&self, p: Point2) -> Option<usize> {
        let (s, c) = self.frame.yaw.sin_cos();
        let (dx, dy) = (p.x - self.frame.origin.x, p.y - self.frame.origin.y);
        let (fx, fy) =
            ((c * dx + s * dy) / self.frame.resolution, (-s * dx + c * dy) / self.frame.resolution);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        (i < self.width && j < self.height).then_some(j * self.width + i)
    }

    /// The room at a world point, if any.
    pub fn room_at(&self, p: Point2) -> Option<u32> {
        let l = self.labels[self.cell_at(p)?];
        (l > 0).then_some(l)
    }

    /// Per door, the length in metres of the shortest path inside each of its two rooms
    /// from the room's anchor to the door's cell on that side (8-connected moves over the
    /// room's cells, diagonal steps √2 long), in the order of the door's `rooms`. Infinite where
    /// the anchor and the door are in separate pieces of a room.
    pub fn door_distances(&self) -> Vec<(f64, f64)> {
        regions::door_distances(self)
    }
}

/// Segments the free cells of `raster` into rooms and doors.
pub fn segment(raster: &Raster, frame: Frame, params: &Params) -> Result<Segmentation, ParamError> {
    params.validate()?;
    if !(frame.resolution.is_finite() && frame.resolution > 0.0) {
        return Err(ParamError {
            of: "segmentation",
            what: "resolution",
            expected: "a positive finite number of metres per cell",
            value: frame.resolution,
        });
    }
    let (w, h) = (raster.width, raster.height);
    assert_eq!(raster.free.len(), w * h, "raster size");
    // Floor for the analysis: the free cells and the clutter on them.
    let clutter::Floor { floor: mut structure, walls } =
        clutter::floor_without_clutter(raster, frame.resolution, params);
    let walls = walls::close_openings(&mut structure, &walls, w, h, frame.resolution, params.wall_gap);
    let mut basins = watershed::flood(w, h, &structure, &walls, frame.resolution, params);
    walls::label_virtual(&mut basins.basin, w, h, &walls.virtual_walls);
    Ok(regions::finish(raster, basins, frame, params))
}

/// The grey at or above which a pixel of a bare map image is free (0–255): how
/// ipa_room_segmentation and the room-segmentation benchmark read their maps.
pub const FREE_GREY: f64 = 250.0;

/// A bare map image read as room segmentation reads it: floor (free) where the grey (the mean
/// of the colour channels, alpha ignored) is at least [`FREE_GREY`], nowhere else, so the
/// unknown grey of a SLAM map (205) is never floor. Below it, a pixel darker than mid-grey is
/// occupied and a lighter one unknown (for pictures; neither is floor). Cell (0, 0)'s corner
/// at `origin`.
pub fn grid_of_image(
    img: &crate::formats::rosmap::GreyImage,
    resolution: f64,
    origin: Point2,
) -> Result<GridSpace, crate::space::SpaceError> {
    use crate::space::{Occupancy, UnknownPolicy};
    let free = img.mask_bottom_up(|v| v >= FREE_GREY);
    let dark = img.mask_bottom_up(|v| v < 128.0);
    let cells = free
        .into_iter()
        .zip(dark)
        .map(|(f, d)| match (f, d) {
            (true, _) => Occupancy::Free,
            (false, true) => Occupancy::Occupied,
            (false, false) => Occupancy::Unknown,
        })
        .collect();
    GridSpace::new(img.width, img.height, resolution, origin, cells, UnknownPolicy::Lethal)
}

/// Segments a grid's free cells ([`Raster::of`]) in the grid's frame.
pub fn segment_grid(grid: &GridSpace, params: &Params) -> Result<Segmentation, ParamError> {
    segment(&Raster::of(grid), Frame::of(grid), params)
}

/// The name of room `id` in the room graph and the room space: `room-<id>`.
pub fn room_name(id: u32) -> String {
    format!("room-{id}")
}
