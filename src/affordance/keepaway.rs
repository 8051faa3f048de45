//! Keeping away from the target: the constraint of an avoid task.
//!
//! Two things make an area unsuitable when the robot must avoid someone: being close to them
//! (within a keep-away distance: by default the edge of the personal zone of Hall's proxemics,
//! with the value rising into the social zone), and being in their way (the strip ahead of them along their motion, as far as
//! they walk in a few seconds). In the target's frame (x along the direction of motion), with
//! r the distance to the target and s its speed:
//!
//! ```text
//! near(r)    = smoothstep((r − distance) / soft)                          0 within `distance`
//! way(x, y)  = smoothstep((|y| − half_width) / soft)  if 0 ≤ x ≤ lookahead · s,  else 1
//! value      = near · way
//! ```
//!
//! The value is 1 outside a disc around the target (the support, `outside` = 1), so a map
//! holding many areas costs only the disc; cropped (`crop_below`) it keeps goals and paths out
//! of the zone altogether.

use super::{Affordance, AffordanceError, Context, Evaluator, Support, check, smoothstep};
use crate::geom::{Frame, Point2, Pose2};
use crate::space::AreaId;
use serde::{Deserialize, Serialize};

/// θ = (distance, soft, lookahead, half_width).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepAway {
    /// Within this distance of the target the value is 0, metres (> 0).
    pub distance: f64,
    /// Beyond `distance` (and beside the way) the value rises to 1 over this, metres (≥ 0).
    #[serde(default)]
    pub soft: f64,
    /// The target's way reaches as far as it walks in this time, seconds (≥ 0; 0: no way).
    #[serde(default)]
    pub lookahead: f64,
    /// Half the width of the way, metres (≥ 0).
    #[serde(default)]
    pub half_width: f64,
}

impl Default for KeepAway {
    /// Never within 1.2 m (the edge of Hall's personal zone), rising to 1 at 2.7 m (into the
    /// social zone); the way 3 s ahead and 0.6 m to either side of the target's line of motion.
    fn default() -> Self {
        Self { distance: 1.2, soft: 1.5, lookahead: 3.0, half_width: 0.6 }
    }
}

impl KeepAway {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        check("keep_away.distance", self.distance, |v| v > 0.0, "finite and > 0")?;
        check("keep_away.soft", self.soft, |v| v >= 0.0, "finite and ≥ 0")?;
        check("keep_away.lookahead", self.lookahead, |v| v >= 0.0, "finite and ≥ 0")?;
        check("keep_away.half_width", self.half_width, |v| v >= 0.0, "finite and ≥ 0")
    }
}

/// Slowest speed, m/s, at which the target is taken to have a way.
const WALKING: f64 = 0.05;

struct Eval<'a> {
    k: &'a KeepAway,
    target: Point2,
    heading: f64,
    speed: f64,
    frame: Frame,
    /// How far ahead the way reaches, metres (0: no way).
    ahead: f64,
}

/// 0 at `x ≤ 0`, 1 at `x ≥ soft` (a hard step at 0 when soft = 0).
fn rise(x: f64, soft: f64) -> f64 {
    if soft > 0.0 { smoothstep(x / soft) } else { f64::from(u8::from(x > 0.0)) }
}

impl Evaluator for Eval<'_> {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        let k = self.k;
        let near = rise(at.dist(self.target) - k.distance, k.soft);
        if self.ahead <= 0.0 || near <= 0.0 {
            return near as f32;
        }
        let p = self.frame.to_local(at);
        let way =
            if (0.0..=self.ahead).contains(&p.x) { rise(p.y.abs() - k.half_width, k.soft) } else { 1.0 };
        (near * way) as f32
    }
    fn inputs(&self) -> Option<Vec<f64>> {
        Some(vec![self.target.x, self.target.y, self.heading, self.speed])
    }
    fn support(&self) -> Option<Support> {
        let k = self.k;
        let way = self.ahead.hypot(k.half_width + k.soft);
        Some(Support { centre: self.target, radius: (k.distance + k.soft).max(way), outside: 1.0 })
    }
}

impl Affordance for KeepAway {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        let t = ctx.target()?;
        let (speed, heading) = (t.speed(), t.motion_heading());
        let target = t.pose.position();
        let ahead = if speed > WALKING { self.lookahead * speed } else { 0.0 };
        let frame = Frame::of(Pose2::new(target.x, target.y, heading));
        Ok(Box::new(Eval { k: self, target, heading, speed, frame, ahead }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{Context, evaluate};
    use super::*;
    use crate::space::Space;
    use crate::state::{Entity, EntityKind, Task, TaskKind, WorldState};

    #[test]
    fn zero_near_the_target_and_one_far_away() {
        let g = open_grid();
        let (s, t) = alice();
        let k = KeepAway { distance: 1.5, soft: 0.5, lookahead: 3.0, half_width: 0.5 };
        let m = evaluate(&k, &Context { space: &g, state: &s, task: &t }).unwrap();
        let at = |x: f64, y: f64| m[g.locate(Point2::new(x, y)).unwrap()];
        assert_eq!(at(0.05, 1.35), 0.0);
        assert_eq!(at(-1.25, 0.05), 0.0);
        assert_eq!(at(3.05, 3.05), 1.0);
        // Standing still, she has no way: 3 m ahead is as good as 3 m behind.
        assert_eq!(at(3.05, 0.05), 1.0);
        let edge = at(0.05, 1.75);
        assert!(edge > 0.0 && edge < 1.0, "soft edge {edge}");
    }

    #[test]
    fn the_way_ahead_of_a_walking_target_is_kept_clear() {
        let g = open_grid();
        let alice =
            Entity::new("alice", EntityKind::Person, Pose2::new(0.0, 0.0, 0.0)).moving(Point2::new(1.0, 0.0));
        let t = Task::new(TaskKind::Avoid, "alice");
        let s = WorldState::new(0.0, vec![alice], vec![t.clone()]).unwrap();
        let k = KeepAway { distance: 1.0, soft: 0.2, lookahead: 3.0, half_width: 0.5 };
        let m = evaluate(&k, &Context { space: &g, state: &s, task: &t }).unwrap();
        let at = |x: f64, y: f64| m[g.locate(Point2::new(x, y)).unwrap()];
        assert_eq!(at(2.55, 0.05), 0.0, "in her way");
        assert_eq!(at(-2.55, 0.05), 1.0, "behind her");
        assert_eq!(at(2.55, 1.25), 1.0, "beside her way");
        assert_eq!(at(3.45, 0.05), 1.0, "beyond 3 s of walking");
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(KeepAway { distance: 0.0, ..KeepAway::default() }.validate().is_err());
        assert!(KeepAway { soft: f64::NAN, ..KeepAway::default() }.validate().is_err());
        assert!(KeepAway { lookahead: -1.0, ..KeepAway::default() }.validate().is_err());
    }
}
