//! Visibility of the target: can the robot see it from the area?

use super::{Affordance, AffordanceError, Context, Evaluator, Support, check};
use crate::geom::Point2;
use crate::space::{AreaId, Space};
use serde::{Deserialize, Serialize};

/// θ = (max_range, soft): 1 where the target is in line of sight (as the space answers it)
/// and within `max_range − soft`, fading to 0 at `max_range`; 0 where it is hidden.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Visibility {
    /// Sensor range, metres (> 0).
    pub max_range: f64,
    /// Fade before the range limit, metres (≥ 0, ≤ max_range).
    #[serde(default)]
    pub soft: f64,
}

impl Visibility {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        check("visibility.max_range", self.max_range, |v| v > 0.0, "finite and > 0")?;
        check("visibility.soft", self.soft, |v| (0.0..=self.max_range).contains(&v), "in [0, max_range]")
    }
}

struct Eval<'a> {
    v: &'a Visibility,
    space: &'a dyn Space,
    target: Point2,
}

impl Evaluator for Eval<'_> {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        let d = at.dist(self.target);
        if d > self.v.max_range || !self.space.line_of_sight(at, self.target) {
            return 0.0;
        }
        super::soft_interval(d, 0.0, self.v.max_range - self.v.soft, self.v.soft) as f32
    }
    fn support(&self) -> Option<Support> {
        Some(Support { centre: self.target, radius: self.v.max_range, outside: 0.0 })
    }
}

impl Affordance for Visibility {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        Ok(Box::new(Eval { v: self, space: ctx.space, target: ctx.target()?.pose.position() }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Context, evaluate};
    use super::*;
    use crate::geom::Pose2;
    use crate::space::GridSpace;
    use crate::state::{Entity, EntityKind, Task, TaskKind, WorldState};

    #[test]
    fn walls_hide_the_target() {
        let rows = ["..........", "....#.....", "....#.....", "....#.....", ".........."];
        let g = GridSpace::from_ascii(&rows, 1.0, Point2::new(0.0, 0.0), ".", "").unwrap();
        let t = Task::new(TaskKind::Follow, "bob");
        let s = WorldState::new(
            0.0,
            vec![Entity::new("bob", EntityKind::Person, Pose2::new(7.5, 2.5, 0.0))],
            vec![t.clone()],
        )
        .unwrap();
        let v = Visibility { max_range: 6.0, soft: 0.0 };
        let m = evaluate(&v, &Context { space: &g, state: &s, task: &t }).unwrap();
        let at = |x: f64, y: f64| m[g.locate(Point2::new(x, y)).unwrap()];
        assert_eq!(at(2.5, 2.5), 0.0, "behind the wall");
        assert_eq!(at(6.5, 3.5), 1.0);
        assert_eq!(at(0.5, 0.5), 0.0, "out of range");
        assert!(Visibility { max_range: 1.0, soft: 2.0 }.validate().is_err());
    }
}
