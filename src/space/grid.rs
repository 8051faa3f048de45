//! Occupancy grid backend, in the ROS `map_server` conventions.
//!
//! Cell `(i, j)` (column `i`, row `j`, row 0 at the *bottom*) has id `j · width + i` and centre
//! `origin + ((i + 0.5)·res, (j + 0.5)·res)`: `origin` is the lower-left corner of cell (0, 0).
//! Moves are 8-connected, orthogonal steps cost `res`, diagonal ones `√2·res`, and a diagonal
//! step is allowed only when both orthogonal cells it passes are traversable (no corner
//! cutting), as in the MovingAI benchmarks.

use super::{AreaId, LETHAL, Space, SpaceError, Step};
use crate::geom::Point2;
use serde::{Deserialize, Serialize};
use std::f64::consts::SQRT_2;

/// State of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Occupancy {
    /// Known free.
    Free,
    /// Known occupied (an obstacle).
    Occupied,
    /// Never observed.
    Unknown,
}

/// How unknown cells are treated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum UnknownPolicy {
    /// Unknown is an obstacle: not traversable, lethal cost (the default, and nav2's
    /// behaviour with `allow_unknown: false`).
    #[default]
    Lethal,
    /// Unknown is free space.
    Free,
    /// Unknown is traversable at this normalised cost in [0, 1).
    Cost(f32),
}

/// An occupancy grid.
#[derive(Debug, Clone)]
pub struct GridSpace {
    width: usize,
    height: usize,
    resolution: f64,
    origin: Point2,
    /// Rotation of the grid's frame about `origin` (map_server's origin yaw), radians, and its
    /// cosine and sine.
    yaw: (f64, f64, f64),
    cells: Vec<Occupancy>,
    /// Per cell: [`PASSABLE`], and [`CORRIDOR`] when it has exactly two moves. One byte, so the
    /// planner's corridor test reads the byte the move test just read.
    flags: Vec<u8>,
    unknown: UnknownPolicy,
    labels: Vec<u16>,
    label_names: Vec<String>,
    /// `labels` as runs (start, end, code) in row-major order, covering every cell.
    label_runs: Vec<(usize, usize, u16)>,
    /// ⌈2⁶⁴ / width⌉, so that a cell id splits into (column, row) by one multiplication
    /// instead of a division; 0 where that is not exact (see [`div_magic`]).
    div_magic: u64,
    /// Static cost of traversable cells in [0, 1) (map_server `scale` and `raw` maps).
    cell_cost: Option<Vec<f32>>,
}

/// [`GridSpace`] cell flag: the robot's centre may stand here.
const PASSABLE: u8 = 1;
/// [`GridSpace`] cell flag: exactly two moves lead out (see [`Space::is_corridor`]).
const CORRIDOR: u8 = 2;

impl GridSpace {
    /// A grid of `width × height` cells (row-major, row 0 at the bottom), `resolution` metres
    /// per cell, lower-left corner at `origin`.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point2,
        cells: Vec<Occupancy>,
        unknown: UnknownPolicy,
    ) -> Result<Self, SpaceError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(SpaceError::BadResolution(resolution));
        }
        super::finite(|| "grid origin x".into(), origin.x)?;
        super::finite(|| "grid origin y".into(), origin.y)?;
        if width == 0 || height == 0 {
            return Err(SpaceError::Empty("grid"));
        }
        let expected = width.checked_mul(height).ok_or(SpaceError::BadGridSize {
            width,
            height,
            expected: usize::MAX,
            got: cells.len(),
        })?;
        if cells.len() != expected {
            return Err(SpaceError::BadGridSize { width, height, expected, got: cells.len() });
        }
        if let UnknownPolicy::Cost(c) = unknown
            && !(0.0..1.0).contains(&c)
        {
            return Err(SpaceError::OutOfRange {
                what: "unknown-space cost".into(),
                expected: "in [0, 1)",
                value: c as f64,
            });
        }
        let flags = cells.iter().map(|&c| if traversable(c, unknown) { PASSABLE } else { 0 }).collect();
        Ok(Self {
            width,
            height,
            resolution,
            origin,
            yaw: (0.0, 1.0, 0.0),
            cells,
            flags,
            unknown,
            labels: vec![0; expected],
            label_names: Vec::new(),
            label_runs: vec![(0, expected, 0)],
            div_magic: div_magic(width, expected),
            cell_cost: None,
        }
        .with_corridors())
    }

    /// A grid from text rows, top row first (as a picture reads): `free` characters are free,
    /// `unknown` characters unknown, every other character occupied.
    pub fn from_ascii(
        rows: &[&str],
        resolution: f64,
        origin: Point2,
        free: &str,
        unknown: &str,
    ) -> Result<Self, SpaceError> {
        let height = rows.len();
        let width = rows.first().map_or(0, |r| r.chars().count());
        let mut cells = vec![Occupancy::Occupied; width * height];
        for (r, row) in rows.iter().enumerate() {
            let n = row.chars().count();
            if n != width {
                return Err(SpaceError::BadGridSize {
                    width,
                    height,
                    expected: width * height,
                    got: (width * r) + n,
                });
            }
            let j = height - 1 - r;
            for (i, ch) in row.chars().enumerate() {
                cells[j * width + i] = if free.contains(ch) {
                    Occupancy::Free
                } else if unknown.contains(ch) {
                    Occupancy::Unknown
                } else {
                    Occupancy::Occupied
                };
            }
        }
        Self::new(width, height, resolution, origin, cells, UnknownPolicy::default())
    }

    /// Gives traversable cells a static cost (one value per cell, each in [0, 1); ignored on
    /// occupied and unknown cells), as map_server's `scale` mode does between its thresholds.
    pub fn with_costs(mut self, costs: Vec<f32>) -> Result<Self, SpaceError> {
        if costs.len() != self.cells.len() {
            return Err(SpaceError::BadGridSize {
                width: self.width,
                height: self.height,
                expected: self.cells.len(),
                got: costs.len(),
            });
        }
        if let Some(&c) = costs.iter().find(|c| !(0.0..1.0).contains(*c)) {
            return Err(SpaceError::OutOfRange {
                what: "cell cost".into(),
                expected: "in [0, 1)",
                value: c as f64,
            });
        }
        self.cell_cost = Some(costs);
        Ok(self)
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }
    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// Lower-left corner of cell (0, 0).
    pub fn origin(&self) -> Point2 {
        self.origin
    }
    /// Rotation of the grid's frame about its origin, radians (map_server's origin yaw): cell
    /// (i, j) is centred at origin + R(yaw)·((i + ½)·res, (j + ½)·res).
    pub fn yaw(&self) -> f64 {
        self.yaw.0
    }
    /// The same grid with its frame rotated by `yaw` about its origin.
    pub fn with_yaw(mut self, yaw: f64) -> Result<Self, SpaceError> {
        super::finite(|| "grid origin yaw".into(), yaw)?;
        let (s, c) = yaw.sin_cos();
        self.yaw = if yaw == 0.0 { (0.0, 1.0, 0.0) } else { (yaw, c, s) };
        Ok(self)
    }
    /// `p` in the unrotated grid: origin + R(−yaw)·(p − origin). Every cell computation works in
    /// this frame, where cells are axis-aligned.
    pub(crate) fn aligned(&self, p: Point2) -> Point2 {
        if self.yaw.0 == 0.0 {
            return p;
        }
        let (c, s) = (self.yaw.1, self.yaw.2);
        let (dx, dy) = (p.x - self.origin.x, p.y - self.origin.y);
        Point2::new(self.origin.x + c * dx + s * dy, self.origin.y - s * dx + c * dy)
    }
    /// The world point at (fx, fy) cells from the origin along the grid's axes (fractional: the
    /// corner of cell (i, j) is (i, j), its centre (i + ½, j + ½)).
    pub fn at_cells(&self, fx: f64, fy: f64) -> Point2 {
        let (lx, ly) = (fx * self.resolution, fy * self.resolution);
        if self.yaw.0 == 0.0 {
            // The common, unrotated grid: no rotation on the per-cell path.
            return Point2::new(self.origin.x + lx, self.origin.y + ly);
        }
        let (c, s) = (self.yaw.1, self.yaw.2);
        Point2::new(self.origin.x + c * lx - s * ly, self.origin.y + s * lx + c * ly)
    }
    /// The cells, row-major from the bottom row.
    pub fn cells(&self) -> &[Occupancy] {
        &self.cells
    }
    /// The policy for unknown cells.
    pub fn unknown_policy(&self) -> UnknownPolicy {
        self.unknown
    }
    /// Id of cell (column `i`, row `j`).
    pub fn id(&self, i: usize, j: usize) -> AreaId {
        j * self.width + i
    }
    /// (column, row) of a cell id.
    #[inline]
    pub fn cell(&self, a: AreaId) -> (usize, usize) {
        // Integer division by a run-time width costs tens of cycles, and A* splits ids several
        // times an expansion.
        let j = if self.div_magic != 0 {
            ((self.div_magic as u128 * a as u128) >> 64) as usize
        } else {
            a / self.width
        };
        (a - j * self.width, j)
    }
    /// Whether the robot's centre may stand in the cell (ignores inflation).
    pub fn passable(&self, a: AreaId) -> bool {
        self.flags[a] & PASSABLE != 0
    }
    /// Calls `visit(to, length)` for every move out of `a`: 8-connected, orthogonal steps
    /// `res` long and diagonal ones `√2·res`, a diagonal only when both cells it passes are
    /// traversable.
    #[inline]
    fn moves(&self, a: AreaId, mut visit: impl FnMut(AreaId, f64)) {
        let w = self.width;
        let (i, j) = self.cell(a);
        let p = |c: AreaId| self.flags[c] & PASSABLE != 0;
        let res = self.resolution;
        let diag = res * SQRT_2;
        let left = i > 0 && p(a - 1);
        let right = i + 1 < w && p(a + 1);
        let down = j > 0 && p(a - w);
        let up = j + 1 < self.height && p(a + w);
        if left {
            visit(a - 1, res);
        }
        if right {
            visit(a + 1, res);
        }
        if down {
            visit(a - w, res);
        }
        if up {
            visit(a + w, res);
        }
        if left && down && p(a - w - 1) {
            visit(a - w - 1, diag);
        }
        if right && down && p(a - w + 1) {
            visit(a - w + 1, diag);
        }
        if left && up && p(a + w - 1) {
            visit(a + w - 1, diag);
        }
        if right && up && p(a + w + 1) {
            visit(a + w + 1, diag);
        }
    }

    /// Marks the traversable cells with exactly two moves as corridors.
    fn with_corridors(mut self) -> Self {
        for a in 0..self.flags.len() {
            if self.flags[a] & PASSABLE != 0 {
                let mut n = 0;
                self.moves(a, |_, _| n += 1);
                if n == 2 {
                    self.flags[a] |= CORRIDOR;
                }
            }
        }
        self
    }

    /// The (column, row) holding `p`, if it lies on the map.
    pub fn cell_of(&self, p: Point2) -> Option<(usize, usize)> {
        let p = self.aligned(p);
        let fx = (p.x - self.origin.x) / self.resolution;
        let fy = (p.y - self.origin.y) / self.resolution;
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (i, j) = (fx as usize, fy as usize);
        (i < self.width && j < self.height).then_some((i, j))
    }

    /// The label of every cell as a code (0: none; k: the k-th of [`GridSpace::label_names`]),
    /// row-major like [`GridSpace::cells`].
    pub fn label_codes(&self) -> &[u16] {
        &self.labels
    }
    /// The names of the label codes 1, 2, ….
    pub fn label_names(&self) -> &[String] {
        &self.label_names
    }

    /// Gives every cell whose centre lies inside `polygon` the semantic label `label`.
    pub fn label_polygon(&mut self, polygon: &[Point2], label: &str) -> Result<(), SpaceError> {
        super::check_polygon(&format!("label '{label}'"), polygon)?;
        let code = match self.label_names.iter().position(|l| l == label) {
            Some(k) => k + 1,
            None => {
                self.label_names.push(label.to_string());
                self.label_names.len()
            }
        };
        let code = u16::try_from(code).map_err(|_| SpaceError::OutOfRange {
            what: "number of grid labels".into(),
            expected: "at most 65535",
            value: code as f64,
        })?;
        for a in 0..self.len() {
            if crate::geom::point_in_polygon(self.centre(a), polygon) {
                self.labels[a] = code;
            }
        }
        self.label_runs.clear();
        let mut start = 0;
        for a in 1..=self.labels.len() {
            if a == self.labels.len() || self.labels[a] != self.labels[start] {
                self.label_runs.push((start, a, self.labels[start]));
                start = a;
            }
        }
        Ok(())
    }

    /// The label codes as runs of equal code (start, end, code), row-major, covering every
    /// cell: a per-label value is written run by run.
    pub fn label_runs(&self) -> &[(usize, usize, u16)] {
        &self.label_runs
    }

    /// Squared Euclidean distance, in cells², from every cell to the nearest untraversable
    /// cell (an exact distance transform, [`super::edt::squared_distance_transform`]). Cells off
    /// the map do not count as obstacles. `f64::INFINITY` everywhere when there is no obstacle.
    pub fn squared_distance_transform(&self) -> Vec<f64> {
        super::edt::squared_distance_transform(self.width, self.height, |a| self.flags[a] & PASSABLE == 0)
    }

    /// Distance from `p` to the map's edge, metres (0 outside the map).
    pub fn edge_distance(&self, p: Point2) -> f64 {
        let (res, o, p) = (self.resolution, self.origin, self.aligned(p));
        let (fx, fy) = ((p.x - o.x) / res, (p.y - o.y) / res);
        (fx.min(fy).min(self.width as f64 - fx).min(self.height as f64 - fy) * res).max(0.0)
    }

    /// Distance from `p` to the nearest untraversable cell (or the map's edge), looked for out
    /// to `reach` metres; `reach` when there is none that close. A scan of the cells within
    /// `reach`, for one point (the whole map's distances are [`Space::obstacle_distance`]).
    pub fn clearance(&self, p: Point2, reach: f64) -> f64 {
        let edge = self.edge_distance(p);
        let (res, o, p) = (self.resolution, self.origin, self.aligned(p));
        let (fx, fy) = ((p.x - o.x) / res, (p.y - o.y) / res);
        if edge <= 0.0 {
            return 0.0;
        }
        let mut best = reach.min(edge);
        let span = (reach / res).ceil() as isize + 1;
        let (ci, cj) = (fx.floor() as isize, fy.floor() as isize);
        for j in (cj - span).max(0)..=(cj + span).min(self.height as isize - 1) {
            for i in (ci - span).max(0)..=(ci + span).min(self.width as isize - 1) {
                if self.passable(self.id(i as usize, j as usize)) {
                    continue;
                }
                // Point-to-square distance.
                let dx = (i as f64 - fx).max(0.0).max(fx - (i + 1) as f64) * res;
                let dy = (j as f64 - fy).max(0.0).max(fy - (j + 1) as f64) * res;
                best = best.min(dx.hypot(dy));
            }
        }
        best
    }

    /// How far the floor runs from `p` along the unit direction `dir` before the first
    /// untraversable cell or the map's edge, looked for out to `reach` metres (sampled every
    /// half cell); 0 when `p` itself is not on free floor.
    pub fn free_run(&self, p: Point2, dir: Point2, reach: f64) -> f64 {
        let step = 0.5 * self.resolution;
        let steps = (reach / step).ceil() as usize;
        for k in 0..=steps {
            let s = (k as f64 * step).min(reach);
            let q = Point2::new(p.x + s * dir.x, p.y + s * dir.y);
            if !self.locate(q).is_some_and(|a| self.passable(a)) {
                return (s - step).max(0.0);
            }
        }
        reach
    }

    /// The width of the free way across `pose`'s heading: how far the floor runs to its left
    /// plus how far to its right ([`GridSpace::free_run`], each out to `reach`), as
    /// `(left, right)`. A corridor walked along gives its width, a doorway walked through the
    /// door's, an open room `2·reach`.
    pub fn way_across(&self, pose: crate::geom::Pose2, reach: f64) -> (f64, f64) {
        let (s, c) = pose.heading.sin_cos();
        let p = pose.position();
        (self.free_run(p, Point2::new(-s, c), reach), self.free_run(p, Point2::new(s, -c), reach))
    }

    /// [`GridSpace::squared_distance_transform`] in whole cells², without the copy to `f64`:
    /// [`super::edt::NONE`] where the map has no obstacle.
    pub fn squared_distance_transform_u32(&self) -> Vec<u32> {
        super::edt::squared_distance_transform_u32(self.width, self.height, |a| self.flags[a] & PASSABLE == 0)
    }

    /// Octile distance between two cells, metres.
    #[inline]
    fn octile(&self, a: AreaId, b: AreaId) -> f64 {
        let (ax, ay) = self.cell(a);
        let (bx, by) = self.cell(b);
        // Differences of in-memory indices are below 2⁶³: a signed conversion is exact and
        // one instruction, where an unsigned one is several.
        let dx = ax.abs_diff(bx) as i64 as f64;
        let dy = ay.abs_diff(by) as i64 as f64;
        let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
        ((hi - lo) + SQRT_2 * lo) * self.resolution
    }
}

/// ⌈2⁶⁴ / d⌉ when ids below `n` divide by `d` exactly through it: for 32-bit n and d > 1,
/// ⌊n·⌈2⁶⁴/d⌉ / 2⁶⁴⌋ = ⌊n / d⌋ (Lemire, Kaser & Kurz, "Faster remainder by direct
/// computation", 2019). 0 otherwise (d = 1, or more than 2³² cells), meaning "divide".
fn div_magic(d: usize, n: usize) -> u64 {
    let (d, n) = (d as u64, n as u64);
    if d > 1 && n <= 1 << 32 && d < 1 << 32 { u64::MAX / d + 1 } else { 0 }
}

fn traversable(c: Occupancy, policy: UnknownPolicy) -> bool {
    match c {
        Occupancy::Free => true,
        Occupancy::Occupied => false,
        Occupancy::Unknown => !matches!(policy, UnknownPolicy::Lethal),
    }
}

impl Space for GridSpace {
    fn len(&self) -> usize {
        self.cells.len()
    }

    fn centre(&self, a: AreaId) -> Point2 {
        let (i, j) = self.cell(a);
        self.at_cells(i as f64 + 0.5, j as f64 + 0.5)
    }

    fn extent(&self, _a: AreaId) -> f64 {
        self.resolution * self.resolution
    }

    fn label(&self, a: AreaId) -> Option<&str> {
        let k = self.labels[a] as usize;
        (k > 0).then(|| self.label_names[k - 1].as_str())
    }

    fn static_cost(&self, a: AreaId) -> f32 {
        match (self.cells[a], self.unknown) {
            (Occupancy::Free, _) => self.cell_cost.as_ref().map_or(0.0, |c| c[a]),
            (Occupancy::Unknown, UnknownPolicy::Free) => 0.0,
            (Occupancy::Unknown, UnknownPolicy::Cost(c)) => c,
            _ => LETHAL,
        }
    }

    #[inline]
    fn neighbours(&self, a: AreaId, out: &mut Vec<Step>) {
        out.clear();
        self.moves(a, |to, length| out.push(Step { to, length, cost: 0.0 }));
    }

    fn locate(&self, p: Point2) -> Option<AreaId> {
        self.cell_of(p).map(|(i, j)| self.id(i, j))
    }

    /// Moves are symmetric on a grid, so a cell is a corridor when it has two of them.
    #[inline]
    fn is_corridor(&self, a: AreaId) -> bool {
        self.flags[a] & CORRIDOR != 0
    }

    /// Amanatides–Woo traversal of every cell the segment touches; blocked by any
    /// untraversable cell. The walk ends where the segment does (its parameter reaches 1), not
    /// at "the end point's cell": an end point on a cell boundary belongs to several cells.
    /// Off-map points are not visible.
    fn line_of_sight(&self, from: Point2, to: Point2) -> bool {
        let (Some((mut i, mut j)), Some(_)) = (self.cell_of(from), self.cell_of(to)) else {
            return false;
        };
        // The walk runs in the grid's own (axis-aligned) frame.
        let (from, to) = (self.aligned(from), self.aligned(to));
        let res = self.resolution;
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let step_i: isize = if dx > 0.0 { 1 } else { -1 };
        let step_j: isize = if dy > 0.0 { 1 } else { -1 };
        let gx = (from.x - self.origin.x) / res;
        let gy = (from.y - self.origin.y) / res;
        let t_dx = if dx != 0.0 { (res / dx).abs() } else { f64::INFINITY };
        let t_dy = if dy != 0.0 { (res / dy).abs() } else { f64::INFINITY };
        let next_x = if dx > 0.0 { (i as f64 + 1.0 - gx) * res } else { (gx - i as f64) * res };
        let next_y = if dy > 0.0 { (j as f64 + 1.0 - gy) * res } else { (gy - j as f64) * res };
        let mut t_max_x = if dx != 0.0 { next_x / dx.abs() } else { f64::INFINITY };
        let mut t_max_y = if dy != 0.0 { next_y / dy.abs() } else { f64::INFINITY };
        const END: f64 = 1.0 - 1e-9;
        let max_steps = 2 * (self.width + self.height) + 4;
        for _ in 0..max_steps {
            if !self.passable(self.id(i, j)) {
                return false;
            }
            if t_max_x.min(t_max_y) >= END {
                return true; // the segment ends in this cell
            }
            let tie = (t_max_x - t_max_y).abs() <= 1e-9 * t_max_x.abs().max(t_max_y.abs()).max(1e-300);
            if tie && t_max_x.is_finite() && t_max_y.is_finite() {
                // Exactly through a corner: both cells beside it must be free (symmetric, and
                // consistent with the no-corner-cutting rule of the moves).
                let (ni, nj) = (i.wrapping_add_signed(step_i), j.wrapping_add_signed(step_j));
                if ni >= self.width || nj >= self.height {
                    return false;
                }
                if !self.passable(self.id(ni, j)) || !self.passable(self.id(i, nj)) {
                    return false;
                }
                t_max_x += t_dx;
                t_max_y += t_dy;
                i = ni;
                j = nj;
            } else if t_max_x < t_max_y {
                t_max_x += t_dx;
                i = i.wrapping_add_signed(step_i);
            } else {
                t_max_y += t_dy;
                j = j.wrapping_add_signed(step_j);
            }
            if i >= self.width || j >= self.height {
                return false;
            }
        }
        false
    }

    fn kind(&self) -> &'static str {
        "grid"
    }

    #[inline]
    fn heuristic(&self, a: AreaId, b: AreaId) -> f64 {
        self.octile(a, b)
    }

    fn areas_within(&self, centre: Point2, radius: f64, out: &mut Vec<AreaId>) {
        out.clear();
        if radius.is_nan() || radius < 0.0 {
            return;
        }
        let centre = self.aligned(centre);
        let res = self.resolution;
        let lo_i = ((centre.x - radius - self.origin.x) / res).floor().max(0.0) as usize;
        let lo_j = ((centre.y - radius - self.origin.y) / res).floor().max(0.0) as usize;
        let hi_i = ((centre.x + radius - self.origin.x) / res).ceil();
        let hi_j = ((centre.y + radius - self.origin.y) / res).ceil();
        if hi_i < 0.0 || hi_j < 0.0 {
            return;
        }
        let hi_i = (hi_i as usize).min(self.width);
        let hi_j = (hi_j as usize).min(self.height);
        let r2 = radius * radius;
        for j in lo_j..hi_j {
            let cy = self.origin.y + (j as f64 + 0.5) * res - centre.y;
            for i in lo_i..hi_i {
                let cx = self.origin.x + (i as f64 + 0.5) * res - centre.x;
                if cx * cx + cy * cy <= r2 {
                    out.push(j * self.width + i);
                }
            }
        }
    }

    fn as_grid(&self) -> Option<&GridSpace> {
        Some(self)
    }

    fn obstacle_distance(&self) -> Option<Vec<f64>> {
        use rayon::prelude::*;
        let res = self.resolution;
        let mut d = self.squared_distance_transform();
        d.par_iter_mut().for_each(|v| *v = v.sqrt() * res);
        Some(d)
    }

    fn bounds(&self) -> (Point2, Point2) {
        let (w, h) = (self.width as f64, self.height as f64);
        let corners =
            [self.at_cells(0.0, 0.0), self.at_cells(w, 0.0), self.at_cells(w, h), self.at_cells(0.0, h)];
        let lo = corners
            .iter()
            .fold(Point2::new(f64::INFINITY, f64::INFINITY), |a, p| Point2::new(a.x.min(p.x), a.y.min(p.y)));
        let hi = corners.iter().fold(Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |a, p| {
            Point2::new(a.x.max(p.x), a.y.max(p.y))
        });
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(rows: &[&str]) -> GridSpace {
        GridSpace::from_ascii(rows, 0.5, Point2::new(-1.0, -2.0), ".", "?").unwrap()
    }

    #[test]
    fn ros_conventions_for_centres_and_rows() {
        let g = grid(&["#..", "..."]);
        // Top text row is the top of the map: cell (0, 1) is the '#'.
        assert!(!g.passable(g.id(0, 1)));
        assert!(g.passable(g.id(0, 0)));
        let c = g.centre(g.id(2, 1));
        assert_eq!((c.x, c.y), (-1.0 + 2.5 * 0.5, -2.0 + 1.5 * 0.5));
        assert_eq!(g.locate(c), Some(g.id(2, 1)));
        assert_eq!(g.locate(Point2::new(-1.01, -1.0)), None);
        assert_eq!(g.locate(Point2::new(0.6, -1.0)), None);
    }

    #[test]
    fn cell_ids_split_exactly() {
        for w in [1usize, 3, 7, 49, 512, 1000, 4097] {
            let rows: Vec<String> = (0..5).map(|_| ".".repeat(w)).collect();
            let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
            let g = GridSpace::from_ascii(&refs, 1.0, Point2::default(), ".", "").unwrap();
            for a in 0..g.len() {
                assert_eq!(g.cell(a), (a % w, a / w), "width {w}, id {a}");
            }
        }
    }

    #[test]
    #[cfg(target_pointer_width = "64")]
    fn division_by_multiplication_is_exact_on_32_bits() {
        let top = (1usize << 32) - 1;
        for d in [2usize, 3, 7, 641, 6700417, 65535, 65536, 65537, (1 << 31) + 1, top] {
            let m = div_magic(d, 1 << 32);
            assert_ne!(m, 0);
            let mut ids = vec![0, 1, d - 1, d, d + 1, top, top - 1, top - top % d, top - top % d - 1];
            ids.extend((1..2000).map(|k| (k * 2_654_435_761usize) % (top + 1)));
            for n in ids {
                assert_eq!(((m as u128 * n as u128) >> 64) as usize, n / d, "{n} / {d}");
            }
        }
        assert_eq!(div_magic(1, 10), 0, "width 1 divides");
        assert_eq!(div_magic(3, (1 << 32) + 1), 0, "more than 2^32 cells divide");
    }

    #[test]
    fn no_corner_cutting() {
        // From the bottom-left cell the diagonal to (1,1) passes the wall at (1,0).
        let g = grid(&["..", ".#"]);
        let mut out = Vec::new();
        g.neighbours(g.id(0, 0), &mut out);
        let to: Vec<_> = out.iter().map(|s| s.to).collect();
        assert_eq!(to, vec![g.id(0, 1)]);
        let g = grid(&["..", ".."]);
        g.neighbours(g.id(0, 0), &mut out);
        assert_eq!(out.len(), 3);
        assert!(out.iter().any(|s| s.to == g.id(1, 1) && (s.length - 0.5 * SQRT_2).abs() < 1e-12));
    }

    #[test]
    fn bad_parameters_are_errors() {
        let cells = vec![Occupancy::Free; 4];
        for res in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = GridSpace::new(2, 2, res, Point2::default(), cells.clone(), UnknownPolicy::Lethal);
            assert!(matches!(e, Err(SpaceError::BadResolution(_))));
        }
        let e = GridSpace::new(3, 2, 1.0, Point2::default(), cells.clone(), UnknownPolicy::Lethal);
        assert!(matches!(e, Err(SpaceError::BadGridSize { expected: 6, got: 4, .. })));
        let e = GridSpace::new(2, 2, 1.0, Point2::new(f64::NAN, 0.0), cells, UnknownPolicy::Lethal);
        assert!(matches!(e, Err(SpaceError::NotFinite { .. })));
    }

    #[test]
    fn line_of_sight_blocked_by_walls() {
        let g = grid(&[".....", "..#..", "....."]);
        let a = g.centre(g.id(0, 1));
        let b = g.centre(g.id(4, 1));
        assert!(!g.line_of_sight(a, b));
        assert!(g.line_of_sight(g.centre(g.id(0, 0)), g.centre(g.id(4, 0))));
        assert!(g.line_of_sight(b, b));
    }

    /// Regression: a target standing exactly on a cell corner (4.5, 2.6 at 0.1 m) was visible
    /// from two quadrants only, because the walk waited for "the target's cell".
    #[test]
    fn line_of_sight_to_a_point_on_a_cell_corner_from_every_quadrant() {
        let row = ".".repeat(120);
        let rows: Vec<&str> = (0..80).map(|_| row.as_str()).collect();
        let g = GridSpace::from_ascii(&rows, 0.1, Point2::default(), ".", "").unwrap();
        let target = Point2::new(4.5, 2.6);
        for (x, y) in
            [(3.05, 3.05), (6.05, 3.05), (3.05, 1.05), (6.05, 1.05), (4.5, 5.0), (1.0, 2.6), (4.53, 2.63)]
        {
            assert!(g.line_of_sight(Point2::new(x, y), target), "from ({x}, {y})");
            assert!(g.line_of_sight(target, Point2::new(x, y)), "to ({x}, {y})");
        }
    }

    #[test]
    fn line_of_sight_is_symmetric_through_corners() {
        // The 45° segment from (0,0) to (2,2) passes the corner shared by (1,0) and (0,1).
        let g = grid(&["...", "#..", "..."]);
        let (a, b) = (g.centre(g.id(0, 0)), g.centre(g.id(2, 2)));
        assert_eq!(g.line_of_sight(a, b), g.line_of_sight(b, a));
        let c = g.centre(g.id(1, 1));
        assert!(!g.line_of_sight(g.centre(g.id(0, 2)), c), "corner next to a wall");
        assert!(!g.line_of_sight(c, g.centre(g.id(0, 2))));
        assert!(g.line_of_sight(c, g.centre(g.id(2, 0))));
    }

    #[test]
    fn distance_transform_matches_brute_force() {
        let g = grid(&["#.......", "........", "...#....", "........", ".......#"]);
        let d = g.squared_distance_transform();
        let obstacles: Vec<_> = (0..g.len()).filter(|&a| !g.passable(a)).collect();
        for (a, &da) in d.iter().enumerate() {
            let (ai, aj) = g.cell(a);
            let brute = obstacles
                .iter()
                .map(|&o| {
                    let (oi, oj) = g.cell(o);
                    let (dx, dy) = (ai as f64 - oi as f64, aj as f64 - oj as f64);
                    dx * dx + dy * dy
                })
                .fold(f64::INFINITY, f64::min);
            assert_eq!(da, brute, "cell {a}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// The row-sweep transform against a brute-force minimum over every obstacle.
        #[test]
        fn distance_transform_is_exact_on_random_grids(
            walls in proptest::collection::vec(proptest::bool::weighted(0.08), 17 * 13),
        ) {
            let rows: Vec<String> = (0..13).map(|r| (0..17).map(|c| if walls[r * 17 + c] { '#' } else { '.' }).collect()).collect();
            let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
            let g = GridSpace::from_ascii(&refs, 0.5, Point2::default(), ".", "").unwrap();
            let d = g.squared_distance_transform();
            let obstacles: Vec<_> = (0..g.len()).filter(|&a| !g.passable(a)).collect();
            for (a, &da) in d.iter().enumerate() {
                let (ai, aj) = g.cell(a);
                let brute = obstacles.iter().map(|&o| {
                    let (oi, oj) = g.cell(o);
                    let (dx, dy) = (ai as f64 - oi as f64, aj as f64 - oj as f64);
                    dx * dx + dy * dy
                }).fold(f64::INFINITY, f64::min);
                proptest::prop_assert_eq!(da, brute);
            }
        }
    }

    #[test]
    fn areas_within_matches_scan() {
        let g = grid(&["........", "........", "........", "........"]);
        let mut fast = Vec::new();
        g.areas_within(Point2::new(0.3, -1.1), 0.9, &mut fast);
        let slow: Vec<_> =
            (0..g.len()).filter(|&a| g.centre(a).dist(Point2::new(0.3, -1.1)) <= 0.9).collect();
        assert_eq!(fast, slow);
        assert!(!fast.is_empty());
    }

    #[test]
    fn labels_from_polygons() {
        let mut g = grid(&["....", "...."]);
        let poly = [
            Point2::new(-1.0, -2.0),
            Point2::new(0.0, -2.0),
            Point2::new(0.0, -1.0),
            Point2::new(-1.0, -1.0),
        ];
        g.label_polygon(&poly, "kitchen").unwrap();
        assert_eq!(g.label(g.id(0, 0)), Some("kitchen"));
        assert_eq!(g.label(g.id(3, 0)), None);
    }

    /// A grid rotated by a yaw answers every question as the unrotated grid does about the
    /// points turned back: locate, centres, discs, line of sight, field of view.
    #[test]
    fn a_rotated_grid_is_the_unrotated_one_turned() {
        let rows = ["..........", "...##.....", "...#......", "..........", "......#...", ".........."];
        let flat = GridSpace::from_ascii(&rows, 0.5, Point2::new(1.0, -2.0), ".", "?").unwrap();
        let yaw = 0.7;
        let turned = flat.clone().with_yaw(yaw).unwrap();
        let (o, (s, c)) = (flat.origin(), yaw.sin_cos());
        // World point of the turned grid for a point of the flat one.
        let turn = |p: Point2| {
            let (dx, dy) = (p.x - o.x, p.y - o.y);
            Point2::new(o.x + c * dx - s * dy, o.y + s * dx + c * dy)
        };
        for a in 0..flat.len() {
            let (p, q) = (flat.centre(a), turned.centre(a));
            assert!(turn(p).dist(q) < 1e-12);
            assert_eq!(turned.locate(q), Some(a));
        }
        let mut k = 0u64;
        let mut next = || {
            k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (k >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut fa, mut fb) = (crate::space::FieldOfView::new(), crate::space::FieldOfView::new());
        for _ in 0..200 {
            let p = Point2::new(1.0 + 5.0 * next(), -2.0 + 3.0 * next());
            let q = Point2::new(1.0 + 5.0 * next(), -2.0 + 3.0 * next());
            assert_eq!(flat.locate(p), turned.locate(turn(p)));
            assert_eq!(flat.line_of_sight(p, q), turned.line_of_sight(turn(p), turn(q)), "{p:?} {q:?}");
            let (mut x, mut y) = (Vec::new(), Vec::new());
            flat.areas_within(p, 1.3, &mut x);
            turned.areas_within(turn(p), 1.3, &mut y);
            assert_eq!(x, y);
            if flat.locate(p).is_some_and(|a| flat.passable(a)) {
                flat.field_of_view(p, 4.0, &mut fa);
                turned.field_of_view(turn(p), 4.0, &mut fb);
                assert!((0..flat.len()).all(|a| fa.visible(a) == fb.visible(a)));
            }
        }
        let (lo, hi) = turned.bounds();
        assert!(turned.centre(0).x >= lo.x && turned.centre(flat.len() - 1).y <= hi.y);
    }
}
