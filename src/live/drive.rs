//! The robot in the loop: standing still, or driving along its path.
//!
//! A driving robot is a unicycle (x' = v cos α, y' = v sin α, α' = ω, as the simulator's
//! [`Unicycle`](crate::sim::Unicycle)) steered by pure pursuit: it turns towards the first
//! point of its path at least a look-ahead away, at most `max_turn_rate`, and slows down as
//! the heading error grows. The path crosses only unblocked areas, so no collision test is
//! made; it stops at β.

use crate::geom::{Point2, Pose2, angle_diff, wrap_angle};
use crate::plan::Path;
use crate::space::Space;

/// What the robot does between ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotMode {
    /// Stays where it is (`--robot fixed`).
    Fixed,
    /// Drives along its path.
    Drive(Drive),
}

/// A unicycle following its path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Cruise speed, m/s.
    pub speed: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate: f64,
    /// Pure-pursuit look-ahead, metres.
    pub lookahead: f64,
}

impl Default for Drive {
    /// 0.5 m/s, 1.5 rad/s, 0.4 m look-ahead.
    fn default() -> Self {
        Self { speed: 0.5, max_turn_rate: 1.5, lookahead: 0.4 }
    }
}

impl Drive {
    /// Checks the numbers: finite, speed ≥ 0, turn rate and look-ahead > 0.
    pub fn validate(&self) -> Result<(), crate::ParamError> {
        let check = |what, ok, expected, value| crate::ParamError::check("robot", what, ok, expected, value);
        check("speed", self.speed.is_finite() && self.speed >= 0.0, "finite and ≥ 0", self.speed)?;
        check(
            "max_turn_rate",
            self.max_turn_rate.is_finite() && self.max_turn_rate > 0.0,
            "finite and > 0",
            self.max_turn_rate,
        )?;
        check(
            "lookahead",
            self.lookahead.is_finite() && self.lookahead > 0.0,
            "finite and > 0",
            self.lookahead,
        )
    }

    /// The pose after `dt` seconds along `path` (over `space`) from `pose`; at β it turns to
    /// β's heading `goal_heading` and stays.
    pub fn advance(&self, space: &dyn Space, path: &Path, pose: Pose2, goal_heading: f64, dt: f64) -> Pose2 {
        let points: Vec<Point2> = path.areas.iter().map(|&a| space.centre(a)).collect();
        let Some(&end) = points.last() else {
            return pose;
        };
        let here = pose.position();
        let mut w_limit = self.max_turn_rate * dt;
        if here.dist(end) < 0.05 {
            let turn = angle_diff(goal_heading, pose.heading).clamp(-w_limit, w_limit);
            return Pose2::new(pose.x, pose.y, wrap_angle(pose.heading + turn));
        }
        // The nearest path point, then the first one a look-ahead beyond it.
        let k = (0..points.len())
            .min_by(|&i, &j| points[i].dist2(here).total_cmp(&points[j].dist2(here)))
            .unwrap_or(0);
        let aim = points[k..].iter().copied().find(|p| p.dist(here) >= self.lookahead).unwrap_or(end);
        let bearing = (aim.y - here.y).atan2(aim.x - here.x);
        let error = angle_diff(bearing, pose.heading);
        let turn = error.clamp(-w_limit, w_limit);
        w_limit = turn;
        let v = self.speed * error.cos().max(0.0);
        let step = (v * dt).min(here.dist(end));
        let mid = pose.heading + 0.5 * w_limit;
        Pose2::new(pose.x + step * mid.cos(), pose.y + step * mid.sin(), wrap_angle(pose.heading + w_limit))
    }
}
