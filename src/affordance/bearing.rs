//! Bearing sector around the target's heading: behind, beside or in front of it.

use super::{Affordance, AffordanceError, Context, Evaluator, check, soft_interval};
use crate::geom::{Point2, angle_diff};
use crate::space::AreaId;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// θ = (centre, half_width, soft): 1 where the bearing of the area seen from the target,
/// relative to the target's heading, is within `half_width` of `centre` (0 = in front,
/// ±π = behind, +π/2 = on its left); falling smoothly to 0 over `soft` radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSector {
    /// Centre of the sector, radians relative to the target's heading.
    pub centre: f64,
    /// Half the sector's opening, radians in [0, π].
    pub half_width: f64,
    /// Soft edge, radians (≥ 0).
    #[serde(default)]
    pub soft: f64,
    /// Use the direction of motion rather than the heading when the target moves.
    #[serde(default)]
    pub use_motion: bool,
}

impl BearingSector {
    /// A checked sector.
    pub fn new(centre: f64, half_width: f64, soft: f64) -> Result<Self, AffordanceError> {
        let s = Self { centre, half_width, soft, use_motion: false };
        s.validate()?;
        Ok(s)
    }
    /// Behind the target, ±`half_width`.
    pub fn behind(half_width: f64, soft: f64) -> Result<Self, AffordanceError> {
        Self::new(PI, half_width, soft)
    }
    /// In front of the target.
    pub fn in_front(half_width: f64, soft: f64) -> Result<Self, AffordanceError> {
        Self::new(0.0, half_width, soft)
    }
    /// On the target's left (`left = true`) or right.
    pub fn beside(left: bool, half_width: f64, soft: f64) -> Result<Self, AffordanceError> {
        Self::new(if left { FRAC_PI_2 } else { -FRAC_PI_2 }, half_width, soft)
    }
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        check("bearing_sector.centre", self.centre, |_| true, "finite")?;
        check("bearing_sector.half_width", self.half_width, |v| (0.0..=PI).contains(&v), "in [0, π]")?;
        check("bearing_sector.soft", self.soft, |v| v >= 0.0, "finite and ≥ 0")
    }
}

struct Eval<'a> {
    s: &'a BearingSector,
    target: Point2,
    heading: f64,
}

impl Evaluator for Eval<'_> {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        let d = at.sub(self.target);
        if d.norm() < 1e-9 {
            return 1.0;
        }
        let rel = angle_diff(d.y.atan2(d.x), self.heading);
        let off = angle_diff(rel, self.s.centre).abs();
        soft_interval(off, 0.0, self.s.half_width, self.s.soft) as f32
    }
    fn inputs(&self) -> Option<Vec<f64>> {
        Some(vec![self.target.x, self.target.y, self.heading])
    }
}

impl Affordance for BearingSector {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        let t = ctx.target()?;
        let heading = if self.use_motion { t.motion_heading() } else { t.pose.heading };
        Ok(Box::new(Eval { s: self, target: t.pose.position(), heading }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{Context, evaluate};
    use super::*;
    use crate::space::Space;

    #[test]
    fn behind_means_opposite_the_heading() {
        let g = open_grid();
        let (s, t) = alice(); // facing +x
        let m =
            evaluate(&BearingSector::behind(0.5, 0.2).unwrap(), &Context { space: &g, state: &s, task: &t })
                .unwrap();
        let at = |x: f64, y: f64| m[g.locate(Point2::new(x, y)).unwrap()];
        assert_eq!(at(-2.05, 0.05), 1.0);
        assert_eq!(at(2.05, 0.05), 0.0);
        assert_eq!(at(0.05, 2.05), 0.0);
    }

    #[test]
    fn sector_wraps_around_pi() {
        let s = BearingSector::behind(0.3, 0.0).unwrap();
        let ev = Eval { s: &s, target: Point2::default(), heading: 0.0 };
        // Bearings just either side of ±π are both inside.
        assert_eq!(ev.value(0, Point2::new(-1.0, 0.01)), 1.0);
        assert_eq!(ev.value(0, Point2::new(-1.0, -0.01)), 1.0);
        assert!(BearingSector::new(0.0, 4.0, 0.0).is_err());
    }
}
