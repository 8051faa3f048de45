//! Unicycle kinematics: x' = v cos α, y' = v sin α, α' = ω, integrated at a fixed step.

use super::Floor;
use crate::geom::{Point2, Pose2, wrap_angle};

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

    /// Moves one step with speeds (v, ω). A move that would make the disc touch a wall (or
    /// touch it more) is cancelled and the body stops; it may always turn. Returns whether it
    /// moved.
    pub fn step(&mut self, floor: &Floor, v: f64, w: f64, dt: f64) -> bool {
        let heading = wrap_angle(self.pose.heading + w * dt);
        let mid = self.pose.heading + 0.5 * w * dt;
        let next = Point2::new(self.pose.x + v * dt * mid.cos(), self.pose.y + v * dt * mid.sin());
        self.w = w;
        if v.abs() < 1e-12 || floor.may_move(self.pose.position(), next) {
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
