//! Visibility of the target: can the robot see it from the area?

use super::{Affordance, AffordanceError, Context, Evaluator, Support, check};
use crate::geom::Point2;
use crate::space::{AreaId, FieldOfView, Space};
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
    /// On a grid, the cells seen from the target, swept once on first use
    /// ([`crate::space::GridSpace::field_of_view`]) out to `reach`; elsewhere a segment per area.
    grid: Option<&'a crate::space::GridSpace>,
    fov: std::sync::OnceLock<FieldOfView>,
    reach: f64,
    /// The disc of the areas that will be asked ([`Evaluator::restrict`]), if promised.
    towards: Option<(Point2, f64)>,
}

impl Evaluator for Eval<'_> {
    fn value(&self, a: AreaId, at: Point2) -> f32 {
        let d = at.dist(self.target);
        if d > self.v.max_range {
            return 0.0;
        }
        let seen = match self.grid {
            Some(g) => self
                .fov
                .get_or_init(|| {
                    let mut fov = FieldOfView::new();
                    g.field_of_view_towards(self.target, self.reach, self.towards, &mut fov);
                    fov
                })
                .visible(a),
            None => self.space.line_of_sight(at, self.target),
        };
        if !seen {
            return 0.0;
        }
        super::soft_interval(d, 0.0, self.v.max_range - self.v.soft, self.v.soft) as f32
    }
    fn inputs(&self) -> Option<Vec<f64>> {
        Some(vec![self.target.x, self.target.y])
    }
    /// The field of view need only reach the far side of the disc.
    fn restrict(&mut self, centre: Point2, radius: f64) {
        self.reach = self.reach.min(centre.dist(self.target) + radius);
        if self.towards.is_none_or(|(_, r)| radius < r) {
            self.towards = Some((centre, radius));
        }
    }
    fn support(&self) -> Option<Support> {
        Some(Support { centre: self.target, radius: self.v.max_range, outside: 0.0 })
    }
}

impl Affordance for Visibility {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        let target = ctx.target()?.pose.position();
        Ok(Box::new(Eval {
            v: self,
            space: ctx.space,
            target,
            grid: ctx.space.as_grid(),
            fov: std::sync::OnceLock::new(),
            reach: self.max_range,
            towards: None,
        }))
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
