//! Unicycle kinematics: x' = v cos α, y' = v sin α, α' = ω, integrated at a fixed step.

use super::free_at;
use crate::geom::{Point2, Pose2, wrap_angle};
use crate::space::{GridSpace, Space};

/// A robot body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unicycle {
    /// Pose.
    pub pose: Pose2,
    /// Forward speed, m/s.
    pub v: f64,
    /// Turn rate, rad/s.
    pub w: f64,
}

impl Unicycle {
    /// At rest at `pose`.
    pub fn new(pose: Pose2) -> Self {
        Self { pose, v: 0.0, w: 0.0 }
    }

    /// Moves one step with speeds (v, ω). A move into an obstacle, or deeper into the inflated
    /// zone, is cancelled and the body stops (it may always turn, and leave an inflated zone).
    /// Returns whether it moved.
    pub fn step(&mut self, grid: &GridSpace, cost: &[f32], v: f64, w: f64, dt: f64) -> bool {
        let heading = wrap_angle(self.pose.heading + w * dt);
        let mid = self.pose.heading + 0.5 * w * dt;
        let next = Point2::new(self.pose.x + v * dt * mid.cos(), self.pose.y + v * dt * mid.sin());
        self.w = w;
        let deeper = || match (grid.locate(self.pose.position()), grid.locate(next)) {
            (Some(a), Some(b)) => !grid.passable(b) || cost[b] > cost[a],
            _ => true,
        };
        if v.abs() < 1e-12 || free_at(grid, cost, next) || !deeper() {
            self.pose = Pose2::new(next.x, next.y, heading);
            self.v = v;
            true
        } else {
            self.pose.heading = heading;
            self.v = 0.0;
            false
        }
    }
}
