//! The floor the bodies drive on: discs of the robot's radius against the occupancy grid, and
//! the conservative "blocked" map both planners use.
//!
//! Collisions are continuous: a pose collides when the disc of radius r around it overlaps an
//! untraversable cell (the cell as a square, not its centre) or leaves the map. Planning is on
//! cells: a cell is blocked when its centre is closer than r + resolution/√2 to an obstacle's
//! edge. The clearance changes by at most the distance moved, and no point of a step between
//! two neighbouring cell centres is farther than resolution/√2 from both, so the disc can drive
//! every path of unblocked cells, diagonal steps included.

use crate::geom::Point2;
use crate::space::{GridSpace, Space};

/// An occupancy grid seen by a disc-shaped body.
#[derive(Debug, Clone)]
pub struct Floor {
    grid: GridSpace,
    radius: f64,
    blocked: Vec<bool>,
}

impl Floor {
    /// The floor of `grid` for bodies of `radius` metres (finite, ≥ 0).
    pub fn new(grid: GridSpace, radius: f64) -> Self {
        let res = grid.resolution();
        let need = radius + std::f64::consts::FRAC_1_SQRT_2 * res;
        // The distance transform (centre to centre, d) brackets the clearance c of a centre:
        // d − res/√2 ≤ c ≤ d. Only cells in between need the exact look.
        let edt = grid.obstacle_distance().unwrap_or_else(|| vec![f64::INFINITY; grid.len()]);
        let mut floor = Self { grid, radius, blocked: Vec::new() };
        let blocked = (0..floor.grid.len())
            .map(|a| {
                let d = edt[a];
                if !floor.grid.passable(a) || d < need {
                    return true;
                }
                let c = floor.grid.centre(a);
                let surely_free =
                    d - std::f64::consts::FRAC_1_SQRT_2 * res >= need && floor.grid.edge_distance(c) >= need;
                !surely_free && floor.clearance(c, need) < need
            })
            .collect();
        floor.blocked = blocked;
        floor
    }

    /// The grid.
    pub fn grid(&self) -> &GridSpace {
        &self.grid
    }

    /// Cells a planner must not enter (walls and their inflation).
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }

    /// Whether a planner may enter the cell holding `p`.
    pub fn plannable(&self, p: Point2) -> bool {
        self.grid.locate(p).is_some_and(|a| !self.blocked[a])
    }

    /// Distance from `p` to the nearest untraversable cell or the map's edge, out to `reach`
    /// ([`GridSpace::clearance`]).
    pub fn clearance(&self, p: Point2, reach: f64) -> f64 {
        self.grid.clearance(p, reach)
    }

    /// Whether the body fits at `p`: its disc touches no untraversable cell.
    pub fn fits(&self, p: Point2) -> bool {
        self.clearance(p, self.radius) >= self.radius
    }

    /// Whether the body may move from `from` to `to`: it fits there, or it was already touching
    /// a wall and moves away from it (so a body that starts too close can get out).
    pub fn may_move(&self, from: Point2, to: Point2) -> bool {
        self.fits(to) || self.clearance(to, self.radius) > self.clearance(from, self.radius)
    }

    /// Whether the body can drive the straight segment from `a` to `b` (checked every quarter
    /// cell, after the start).
    pub fn clear_segment(&self, a: Point2, b: Point2) -> bool {
        let steps = (a.dist(b) / (0.25 * self.grid.resolution())).ceil().max(1.0) as usize;
        (1..=steps).all(|k| {
            let t = k as f64 / steps as f64;
            self.fits(Point2::new(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Floor {
        // 2 m × 1 m at 10 cm, walls around and a pillar at column 10, rows 4..6.
        let mut rows = vec!["#".repeat(20)];
        for j in 1..9 {
            let mut r: Vec<char> = format!("#{}#", ".".repeat(18)).chars().collect();
            if (3..6).contains(&j) {
                r[10] = '#';
            }
            rows.push(r.into_iter().collect());
        }
        rows.push("#".repeat(20));
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        Floor::new(GridSpace::from_ascii(&rows, 0.1, Point2::new(0.0, 0.0), ".", "").unwrap(), 0.15)
    }

    #[test]
    fn clearance_is_the_distance_to_the_nearest_wall_edge() {
        let f = room();
        // The left wall's inner edge is x = 0.1; the bottom wall's is y = 0.1.
        assert!((f.clearance(Point2::new(0.3, 0.5), 1.0) - 0.2).abs() < 1e-12);
        // Diagonal to the pillar's corner (1.0, 0.4) from (0.7, 0.0 + …).
        let p = Point2::new(0.7, 0.25);
        let want = (0.3f64).hypot(0.15).min(0.15);
        assert!((f.clearance(p, 1.0) - want).abs() < 1e-12, "{}", f.clearance(p, 1.0));
        assert!(f.fits(Point2::new(0.5, 0.5)));
        assert!(!f.fits(Point2::new(0.2, 0.5)));
        // Out of the map is no room at all.
        assert_eq!(f.clearance(Point2::new(-0.1, 0.5), 1.0), 0.0);
    }

    #[test]
    fn a_body_against_a_wall_may_only_move_away() {
        let f = room();
        let (stuck, away, closer) = (Point2::new(0.2, 0.5), Point2::new(0.22, 0.5), Point2::new(0.18, 0.5));
        assert!(f.may_move(stuck, away));
        assert!(!f.may_move(stuck, closer));
    }

    #[test]
    fn planned_cells_are_drivable() {
        let f = room();
        let g = f.grid();
        let mut steps = Vec::new();
        for a in 0..g.len() {
            if f.blocked()[a] {
                continue;
            }
            assert!(f.fits(g.centre(a)), "cell {a} is plannable but the body does not fit");
            // Every step between unblocked cells, diagonals through blocked corners included.
            g.neighbours(a, &mut steps);
            for s in steps.iter().filter(|s| !f.blocked()[s.to]) {
                assert!(f.clear_segment(g.centre(a), g.centre(s.to)), "step {a} → {} hits a wall", s.to);
            }
        }
        assert!(
            f.clear_segment(Point2::new(0.45, 0.25), Point2::new(1.55, 0.25))
                == f.fits(Point2::new(1.05, 0.25))
        );
        assert!(!f.clear_segment(Point2::new(0.45, 0.45), Point2::new(1.55, 0.45)), "through the pillar");
    }
}
