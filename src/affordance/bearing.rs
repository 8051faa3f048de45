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
    /// The sector's axis as a unit vector, and the cosines of the angles from it within which
    /// the value is surely 1 and beyond which surely 0 (`None` where the test would be too
    /// close to call in rounding): most areas skip the arctangent.
    axis: Point2,
    cos_inside: Option<f64>,
    cos_outside: Option<f64>,
}

/// An angle margin, far above the rounding of atan2 and of a dot product.
const MARGIN: f64 = 1e-6;

impl<'a> Eval<'a> {
    fn new(s: &'a BearingSector, target: Point2, heading: f64) -> Self {
        let a = heading + s.centre;
        let usable = |angle: f64| (1e-4..=PI - 1e-4).contains(&angle).then(|| angle.cos());
        Self {
            s,
            target,
            heading,
            axis: Point2::new(a.cos(), a.sin()),
            cos_inside: usable(s.half_width - MARGIN),
            cos_outside: usable(s.half_width + s.soft + MARGIN),
        }
    }
}

impl Evaluator for Eval<'_> {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        let d = at.sub(self.target);
        let r = d.norm();
        if r < 1e-9 {
            return 1.0;
        }
        let along = d.x * self.axis.x + d.y * self.axis.y;
        if self.cos_inside.is_some_and(|c| along > r * c) {
            return 1.0;
        }
        if self.cos_outside.is_some_and(|c| along < r * c) {
            return 0.0;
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
        Ok(Box::new(Eval::new(self, t.pose.position(), heading)))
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
        let ev = Eval::new(&s, Point2::default(), 0.0);
        // Bearings just either side of ±π are both inside.
        assert_eq!(ev.value(0, Point2::new(-1.0, 0.01)), 1.0);
        assert_eq!(ev.value(0, Point2::new(-1.0, -0.01)), 1.0);
        assert!(BearingSector::new(0.0, 4.0, 0.0).is_err());
    }

    proptest::proptest! {
        /// The shortcut by dot product gives the arctangent's value bit for bit.
        #[test]
        fn the_dot_product_shortcut_changes_no_value(
            centre in -7.0f64..7.0,
            half_width in 0.0f64..=PI,
            soft in proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0f64..3.0],
            heading in -7.0f64..7.0,
            x in -5.0f64..5.0,
            y in -5.0f64..5.0,
        ) {
            let s = BearingSector { centre, half_width, soft, use_motion: false };
            let ev = Eval::new(&s, Point2::new(0.3, -0.2), heading);
            let at = Point2::new(x, y);
            let d = at.sub(ev.target);
            let slow = if d.norm() < 1e-9 {
                1.0
            } else {
                let rel = angle_diff(d.y.atan2(d.x), heading);
                soft_interval(angle_diff(rel, centre).abs(), 0.0, half_width, soft) as f32
            };
            proptest::prop_assert_eq!(ev.value(0, at).to_bits(), slow.to_bits());
        }
    }
}
