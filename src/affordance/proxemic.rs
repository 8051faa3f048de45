//! Personal space of people: a constraint that keeps the robot out of their proxemic zone.
//!
//! As the `social_navigation_layers` proxemic layer: around each person an asymmetric
//! Gaussian, wider in front in proportion to their speed. In the person's frame (x along
//! the direction of motion, or the heading when still), with σ_x = σ_front·(1 + k·|v|) for
//! x ≥ 0 and σ_back otherwise, σ_y = σ_side:
//!
//! g(x, y) = exp(−(x²/2σ_x² + y²/2σ_y²)),  value = 1 − amplitude · max over people of g.

use super::{Affordance, AffordanceError, Context, Evaluator, Support, check};
use crate::geom::{Frame, Point2, Pose2};
use crate::space::AreaId;
use crate::state::EntityKind;
use serde::{Deserialize, Serialize};

/// θ of the personal-space constraint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonalSpace {
    /// σ in front of a person at rest, metres.
    pub sigma_front: f64,
    /// σ to the sides, metres.
    pub sigma_side: f64,
    /// σ behind, metres.
    pub sigma_back: f64,
    /// Elongation of σ_front per m/s of speed (s/m).
    #[serde(default = "default_speed_factor")]
    pub speed_factor: f64,
    /// Peak depth of the dip in (0, 1].
    #[serde(default = "one")]
    pub amplitude: f64,
    /// Leave out the task's own target (a follower must get close to it).
    #[serde(default)]
    pub exclude_target: bool,
}

fn default_speed_factor() -> f64 {
    1.0
}
fn one() -> f64 {
    1.0
}

impl Default for PersonalSpace {
    /// σ 0.6 m in front, 0.45 m aside, 0.4 m behind; 1 s/m speed factor; full amplitude.
    fn default() -> Self {
        Self {
            sigma_front: 0.6,
            sigma_side: 0.45,
            sigma_back: 0.4,
            speed_factor: 1.0,
            amplitude: 1.0,
            exclude_target: false,
        }
    }
}

/// Beyond this many σ the Gaussian is below 1e-3 and the value is taken as 1.
const CUTOFF_SIGMAS: f64 = 3.72;

impl PersonalSpace {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), AffordanceError> {
        let pos = |v: f64| v > 0.0;
        check("personal_space.sigma_front", self.sigma_front, pos, "finite and > 0")?;
        check("personal_space.sigma_side", self.sigma_side, pos, "finite and > 0")?;
        check("personal_space.sigma_back", self.sigma_back, pos, "finite and > 0")?;
        check("personal_space.speed_factor", self.speed_factor, |v| v >= 0.0, "finite and ≥ 0")?;
        check("personal_space.amplitude", self.amplitude, |v| v > 0.0 && v <= 1.0, "in (0, 1]")
    }
}

struct Person {
    frame: Pose2,
    local: Frame,
    front: f64,
    /// Beyond this squared distance the Gaussian is below e⁻⁴⁰, which leaves 1 − g at 1 in
    /// f32: the person can be skipped without changing a value.
    negligible2: f64,
}

struct Eval<'a> {
    s: &'a PersonalSpace,
    people: Vec<Person>,
    support: Option<Support>,
}

impl Evaluator for Eval<'_> {
    fn value(&self, _a: AreaId, at: Point2) -> f32 {
        let mut g_max: f64 = 0.0;
        for p in &self.people {
            if at.dist2(p.frame.position()) > p.negligible2 {
                continue;
            }
            let l = p.local.to_local(at);
            let sx = if l.x >= 0.0 { p.front } else { self.s.sigma_back };
            let sy = self.s.sigma_side;
            let e = 0.5 * (l.x * l.x / (sx * sx) + l.y * l.y / (sy * sy));
            g_max = g_max.max((-e).exp());
        }
        (1.0 - self.s.amplitude * g_max).clamp(0.0, 1.0) as f32
    }
    fn support(&self) -> Option<Support> {
        self.support
    }
    fn inputs(&self) -> Option<Vec<f64>> {
        Some(self.people.iter().flat_map(|p| [p.frame.x, p.frame.y, p.frame.heading, p.front]).collect())
    }
}

impl Affordance for PersonalSpace {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        self.validate()?;
        let skip = if self.exclude_target { Some(ctx.target()?.id.as_str()) } else { None };
        let people: Vec<Person> = ctx
            .state
            .of_kind(EntityKind::Person)
            .filter(|e| Some(e.id.as_str()) != skip)
            .map(|e| {
                let p = e.pose.position();
                let front = self.sigma_front * (1.0 + self.speed_factor * e.speed());
                let sigma = front.max(self.sigma_side).max(self.sigma_back);
                let frame = Pose2::new(p.x, p.y, e.motion_heading());
                Person { frame, local: Frame::of(frame), front, negligible2: 80.0 * sigma * sigma }
            })
            .collect();
        // One disc holding every person's cut-off zone.
        let support = if people.is_empty() {
            Some(Support { centre: Point2::default(), radius: 0.0, outside: 1.0 })
        } else {
            let n = people.len() as f64;
            let c = people.iter().fold(Point2::default(), |s, p| s.add(p.frame.position())).scale(1.0 / n);
            let r = people
                .iter()
                .map(|p| {
                    let reach = p.front.max(self.sigma_side).max(self.sigma_back) * CUTOFF_SIGMAS;
                    c.dist(p.frame.position()) + reach
                })
                .fold(0.0, f64::max);
            Some(Support { centre: c, radius: r, outside: 1.0 })
        };
        Ok(Box::new(Eval { s: self, people, support }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{Context, evaluate};
    use super::*;
    use crate::space::Space;
    use crate::state::{Entity, WorldState};

    #[test]
    fn dip_at_person_is_elongated_by_speed() {
        let g = open_grid();
        let (_, t) = alice();
        let walker =
            Entity::new("alice", EntityKind::Person, Pose2::new(0.0, 0.0, 0.0)).moving(Point2::new(1.0, 0.0));
        let s = WorldState::new(0.0, vec![walker], vec![t.clone()]).unwrap();
        let ps = PersonalSpace::default();
        let m = evaluate(&ps, &Context { space: &g, state: &s, task: &t }).unwrap();
        let at = |x: f64, y: f64| m[g.locate(Point2::new(x, y)).unwrap()];
        assert!(at(0.05, 0.05) < 0.05);
        // 0.85 m ahead is inside the stretched front zone, 0.85 m behind is well clear.
        assert!(at(0.85, 0.05) < at(-0.85, 0.05));
        assert!(at(-4.0, -4.0) > 0.999);
        let excluded = PersonalSpace { exclude_target: true, ..ps };
        let m = evaluate(&excluded, &Context { space: &g, state: &s, task: &t }).unwrap();
        assert!(m.iter().all(|&v| v == 1.0));
    }
}
