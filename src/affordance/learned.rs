//! A learned STA: θ is a Gaussian mixture fitted to demonstrations.
//!
//! For the target's pose in s_E(t), the map scores each area by the density of the follower's
//! position there (in the polar frame, of its range and bearing), given the target's pose:
//!
//! - [`Frame::Target`]: the model is p(x, y, cos α, sin α) of the follower in the target's
//!   frame; the position marginal p(x, y) is rotated and moved onto the target's pose.
//! - [`Frame::Absolute`]: the model is the paper's p(x_T, y_T, α_T, x_F, y_F, α_F); Gaussian
//!   Mixture Regression conditions it on the target's pose and takes the (x_F, y_F) marginal.
//!
//! **Normalisation to [0, 1]:** the density divided by its largest value over the areas of the
//! map, so the best area scores 1 (all 0 if the density vanishes everywhere). Dividing by the
//! mixture's own peak instead fails when a component is narrower than the areas: its peak falls
//! between cell centres and no area comes near it. The whole map is computed when the
//! affordance is prepared (row by row on a grid, area by area elsewhere).
//!
//! - **Polar frame** ([`Frame::Polar`]): the (r, cos β, sin β) marginal is evaluated at each
//!   area's range and bearing from the target: the likelihood of that range and bearing, so
//!   the top area is at the model's most likely (r, β). It is *not* divided by r (the area
//!   element of r dr dβ), which would make it a density over positions: that moves the top
//!   area inwards by about σ_r²/r and grows without bound at the target. In the following
//!   experiment (docs/experiments.md) it left the context signature 13 % below a constant in
//!   the apartment, where the (r, β) likelihood gets it 24 % below. On a grid each component
//!   is widened by a cell's extent first, and areas past every component's mean range + 6 σ
//!   score 0.
//! - **With context** ([`Learned::context`], target or polar frame): the model is
//!   p(c₁ … c_m, pose features), the context features of the situation first
//!   ([`ContextFeature`]); GMR conditions it on the features of s_E(t) and E at the target, and
//!   the rest is the case without context.
//!
//! [`Learned::preferred_heading`] gives the heading to hold at a point: the conditional mean of
//! the heading given the target's pose and the position.

use super::{Affordance, AffordanceError, Context, Evaluator};
use crate::geom::{Point2, Pose2, wrap_angle};
use crate::learn::{ContextFeature, Frame, Gmm, GridSpec};
use crate::space::{AreaId, Space};
use serde::{Deserialize, Serialize};

/// θ of a learned affordance: the mixture, what its dimensions are, and in which frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Learned {
    /// How the dimensions relate to poses; `None` for a model of arbitrary columns, which can be
    /// queried but is not an affordance.
    pub frame: Option<Frame>,
    /// Names of the model's dimensions, in order.
    pub columns: Vec<String>,
    /// The mixture θ = ⟨π_i, μ_i, Σ_i⟩.
    pub model: Gmm,
    /// Context features the model's first dimensions hold, conditioned on at query time
    /// (target or polar frame); empty: none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub context: Vec<ContextFeature>,
}

impl Learned {
    fn frame(&self) -> Result<Frame, AffordanceError> {
        use crate::learn::PoseFeatures;
        let f = self.frame.ok_or_else(|| {
            AffordanceError::Learned(
                "a model of raw columns is not an affordance: fit it with a pose frame".into(),
            )
        })?;
        if !self.context.is_empty() && f == Frame::Absolute {
            return Err(AffordanceError::Learned(
                "context features need the target or the polar frame".into(),
            ));
        }
        let need = f.dim() + self.context.len();
        if self.model.dim() != need {
            return Err(AffordanceError::Learned(format!(
                "a {f:?}-frame model with {} context features needs {need} dimensions, this one has {}",
                self.context.len(),
                self.model.dim()
            )));
        }
        Ok(f)
    }

    /// The pose part of the model given the context `values` (one per [`Learned::context`]):
    /// the model itself without context.
    fn given(&self, values: &[f64]) -> Result<std::borrow::Cow<'_, Gmm>, AffordanceError> {
        if self.context.is_empty() {
            return Ok(std::borrow::Cow::Borrowed(&self.model));
        }
        if values.len() != self.context.len() {
            return Err(AffordanceError::Learned(format!(
                "{} context values for {} context features",
                values.len(),
                self.context.len()
            )));
        }
        let dims: Vec<usize> = (0..values.len()).collect();
        self.model
            .condition(&dims, values)
            .map(std::borrow::Cow::Owned)
            .map_err(|e| AffordanceError::Learned(e.to_string()))
    }

    /// The density of the follower's position, in the world frame, for a target at `target`.
    pub fn position_density(&self, target: Pose2) -> Result<Gmm, AffordanceError> {
        self.position_density_in(target, &[])
    }

    /// [`Learned::position_density`] in a situation: `context` holds one value per
    /// [`Learned::context`] feature (none for a model without context).
    pub fn position_density_in(&self, target: Pose2, context: &[f64]) -> Result<Gmm, AffordanceError> {
        let bad = |e: crate::learn::LearnError| AffordanceError::Learned(e.to_string());
        match self.frame()? {
            Frame::Target => {
                let local = self.given(context)?.marginal(&[0, 1]).map_err(bad)?;
                let (s, c) = target.heading.sin_cos();
                let means = local
                    .means()
                    .iter()
                    .map(|m| {
                        let p = target.to_world(Point2::new(m[0], m[1]));
                        vec![p.x, p.y]
                    })
                    .collect();
                // Σ_world = R Σ Rᵀ.
                let covs = local
                    .covariances()
                    .iter()
                    .map(|v| {
                        let (a, b, d) = (v[0], v[1], v[3]);
                        let xx = c * c * a - 2.0 * c * s * b + s * s * d;
                        let xy = c * s * a + (c * c - s * s) * b - c * s * d;
                        let yy = s * s * a + 2.0 * c * s * b + c * c * d;
                        vec![xx, xy, xy, yy]
                    })
                    .collect();
                Gmm::new(local.weights().to_vec(), means, covs).map_err(bad)
            }
            Frame::Absolute => self
                .model
                .condition(&[0, 1, 2], &[target.x, target.y, target.heading])
                .and_then(|c| c.marginal(&[0, 1]))
                .map_err(bad),
            Frame::Polar => Err(AffordanceError::Learned(
                "a polar-frame model is a density over range and bearing, not a Gaussian mixture over \
                 positions: use Learned::scores"
                    .into(),
            )),
        }
    }

    /// The signature's score at every area of `space` for a target at `target` in a situation
    /// (`context` as for [`Learned::position_density_in`]), unnormalised: the position density
    /// in the target and absolute frames; in the polar frame the density of (r, cos β, sin β)
    /// at each area's range and bearing from the target.
    pub fn scores(
        &self,
        target: Pose2,
        context: &[f64],
        space: &dyn Space,
    ) -> Result<Vec<f64>, AffordanceError> {
        if self.frame()? != Frame::Polar {
            return densities(&self.position_density_in(target, context)?, space);
        }
        let bad = |e: crate::learn::LearnError| AffordanceError::Learned(e.to_string());
        let polar = self.given(context)?.marginal(&[0, 1, 2]).map_err(bad)?;
        // An area is not a point: on a grid each component is widened by a cell's extent
        // (variance h²/12 in range, (h/r)²/12 in cos β and sin β at its mean range r), so a
        // component narrower than a cell still scores the cells it falls in.
        let polar = match space.as_grid() {
            Some(g) => {
                let h2 = g.resolution() * g.resolution() / 12.0;
                let covs = polar
                    .means()
                    .iter()
                    .zip(polar.covariances())
                    .map(|(m, c)| {
                        let a = h2 / m[0].max(g.resolution()).powi(2);
                        let mut c = c.clone();
                        c[0] += h2;
                        c[4] += a;
                        c[8] += a;
                        c
                    })
                    .collect();
                Gmm::new(polar.weights().to_vec(), polar.means().to_vec(), covs).map_err(bad)?
            }
            None => polar,
        };
        // Past every component's mean range + 6 σ the density is under e⁻¹⁸ of that
        // component's peak: those areas score 0 and are not evaluated.
        let reach = polar
            .means()
            .iter()
            .zip(polar.covariances())
            .map(|(m, c)| m[0] + 6.0 * c[0].sqrt())
            .fold(0.0, f64::max);
        let mut near = Vec::new();
        space.areas_within(target.position(), reach, &mut near);
        let pts: Vec<f64> = near.iter().flat_map(|&a| range_bearing(target, space.centre(a))).collect();
        // The likelihood of each area's (r, β), not divided by r: see the module docs.
        let mut out = vec![0.0; space.len()];
        for (&a, v) in near.iter().zip(polar.score_samples(&pts).map_err(bad)?) {
            out[a] = v.exp();
        }
        Ok(out)
    }

    /// The heading the follower should hold at `p` for a target at `target`.
    pub fn preferred_heading(&self, target: Pose2, p: Point2) -> Result<f64, AffordanceError> {
        self.preferred_heading_in(target, p, &[])
    }

    /// [`Learned::preferred_heading`] in a situation (`context` as for
    /// [`Learned::position_density_in`]).
    pub fn preferred_heading_in(
        &self,
        target: Pose2,
        p: Point2,
        context: &[f64],
    ) -> Result<f64, AffordanceError> {
        let bad = |e: crate::learn::LearnError| AffordanceError::Learned(e.to_string());
        match self.frame()? {
            Frame::Target => {
                let l = target.to_local(p);
                let m = self.given(context)?.condition(&[0, 1], &[l.x, l.y]).map_err(bad)?.mean();
                Ok(wrap_angle(m[1].atan2(m[0]) + target.heading))
            }
            Frame::Absolute => {
                let c =
                    self.model.condition(&[0, 1, 2, 3, 4], &[target.x, target.y, target.heading, p.x, p.y]);
                Ok(wrap_angle(c.map_err(bad)?.mean()[0]))
            }
            Frame::Polar => {
                let m = self
                    .given(context)?
                    .condition(&[0, 1, 2], &range_bearing(target, p))
                    .map_err(bad)?
                    .mean();
                Ok(wrap_angle(m[1].atan2(m[0]) + target.heading))
            }
        }
    }
}

/// [r, cos β, sin β] of `p` seen from `target`: its range and its bearing from the target's
/// heading (straight ahead at the target itself).
fn range_bearing(target: Pose2, p: Point2) -> [f64; 3] {
    let l = target.to_local(p);
    let r = l.norm();
    if r > 0.0 { [r, l.x / r, l.y / r] } else { [0.0, 1.0, 0.0] }
}

struct Eval {
    values: Vec<f32>,
    target: crate::geom::Pose2,
    context: Vec<f64>,
}

impl Evaluator for Eval {
    fn value(&self, a: AreaId, _at: Point2) -> f32 {
        self.values.get(a).copied().unwrap_or(0.0)
    }
    fn inputs(&self) -> Option<Vec<f64>> {
        let mut v = vec![self.target.x, self.target.y, self.target.heading];
        v.extend_from_slice(&self.context);
        Some(v)
    }
    fn fill(&self, _space: &dyn Space, out: &mut [f32]) -> bool {
        if out.len() != self.values.len() {
            return false;
        }
        out.copy_from_slice(&self.values);
        true
    }
}

/// The density at every area: row by row on a grid, area by area elsewhere.
fn densities(density: &Gmm, space: &dyn Space) -> Result<Vec<f64>, AffordanceError> {
    let bad = |e: crate::learn::LearnError| AffordanceError::Learned(e.to_string());
    if let Some(g) = space.as_grid().filter(|g| g.yaw() == 0.0) {
        let spec = GridSpec {
            x_min: g.origin().x,
            y_min: g.origin().y,
            cell: g.resolution(),
            cols: g.width(),
            rows: g.height(),
        };
        let mut out = vec![0.0; space.len()];
        density.density_grid(&spec, &mut out).map_err(bad)?;
        return Ok(out);
    }
    let pts: Vec<f64> = (0..space.len())
        .flat_map(|a| {
            let c = space.centre(a);
            [c.x, c.y]
        })
        .collect();
    Ok(density.score_samples(&pts).map_err(bad)?.into_iter().map(f64::exp).collect())
}

impl Affordance for Learned {
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError> {
        let entity = ctx.target()?;
        let target = entity.pose;
        let context = crate::learn::context_values(&self.context, ctx.space, entity, ctx.state.time());
        let d = self.scores(target, &context, ctx.space)?;
        let max = d.iter().copied().fold(0.0, f64::max);
        let inv = if max > 0.0 { 1.0 / max } else { 0.0 };
        Ok(Box::new(Eval {
            values: d.iter().map(|v| (v * inv).clamp(0.0, 1.0) as f32).collect(),
            target,
            context,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::*;
    use super::super::{Context, evaluate};
    use super::*;
    use crate::learn::{FitOptions, PoseFeatures};
    use crate::state::{Entity, EntityKind, WorldState};

    /// Demonstrations: the follower 1.5 m behind the target, facing it, with some spread.
    fn learned(frame: Frame) -> Learned {
        let mut rows = Vec::new();
        for i in 0..400 {
            let t = i as f64;
            let target = Pose2::new((t * 0.37).sin() * 3.0, (t * 0.21).cos() * 3.0, (t * 0.13).sin() * 2.5);
            let local = Point2::new(-1.5 + 0.2 * (t * 1.7).sin(), 0.25 * (t * 2.3).cos());
            let p = target.to_world(local);
            let follower = Pose2::new(p.x, p.y, target.heading + 0.1 * (t * 0.9).sin());
            rows.extend(frame.features(target, follower));
        }
        let (model, _) = Gmm::fit(&rows, frame.dim(), &FitOptions::new(2)).unwrap();
        let columns = (0..frame.dim()).map(|i| format!("f{i}")).collect();
        Learned { frame: Some(frame), columns, model, context: Vec::new() }
    }

    #[test]
    fn learned_following_puts_the_follower_behind_the_target() {
        let g = open_grid();
        let (s, t) = alice(); // at the origin facing +x
        let l = learned(Frame::Target);
        let ctx = Context { space: &g, state: &s, task: &t };
        let m = evaluate(&l, &ctx).unwrap();
        let best = g.centre(m.argmax().unwrap());
        assert!((best.x + 1.5).abs() < 0.3 && best.y.abs() < 0.3, "best at {best:?}");
        assert!(m.iter().all(|v| (0.0..=1.0).contains(v)));
        assert_eq!(m[m.argmax().unwrap()], 1.0, "the best area scores 1");
        // The grid fast path equals area-by-area evaluation of the same density.
        let dens = l.position_density(s.entity("alice").unwrap().pose).unwrap();
        let peak = m.argmax().unwrap();
        let at = |a: usize| dens.score_samples(&[g.centre(a).x, g.centre(a).y]).unwrap()[0].exp();
        for a in (0..g.len()).step_by(997) {
            assert!((at(a) / at(peak) - m[a] as f64).abs() < 1e-6);
        }
        let h = l.preferred_heading(s.entity("alice").unwrap().pose, best).unwrap();
        assert!(h.abs() < 0.2, "heading {h}");
    }

    /// A polar signature with the target's speed as context, from demonstrations where the
    /// follower keeps 1 m behind a standing target and 3 m behind a walking one: conditioned on
    /// the speed at query time, its best area is at the distance of that situation.
    #[test]
    fn a_polar_signature_with_context_follows_the_situation() {
        let frame = Frame::Polar;
        let mut rows = Vec::new();
        for i in 0..600 {
            let t = i as f64;
            let speed = if i % 2 == 0 { 0.0 } else { 1.0 };
            let target = Pose2::new((t * 0.37).sin() * 3.0, (t * 0.21).cos() * 3.0, (t * 0.13).sin() * 2.5);
            let r = 1.0 + 2.0 * speed + 0.1 * (t * 1.7).sin();
            let b = std::f64::consts::PI + 0.2 * (t * 2.3).cos();
            let p = target.to_world(Point2::new(r * b.cos(), r * b.sin()));
            let follower = Pose2::new(p.x, p.y, target.heading + 0.1 * (t * 0.9).sin());
            rows.push(speed + 0.01 * (t * 0.7).sin());
            rows.extend(frame.features(target, follower));
        }
        let (model, _) = Gmm::fit(&rows, 1 + frame.dim(), &FitOptions::new(2)).unwrap();
        let columns = (0..=frame.dim()).map(|i| format!("f{i}")).collect();
        let l = Learned { frame: Some(frame), columns, model, context: vec![ContextFeature::Speed] };
        let g = open_grid();
        let (_, task) = alice();
        for (speed, want) in [(0.0, 1.0), (1.0, 3.0)] {
            let alice =
                Entity::new("alice", EntityKind::Person, Pose2::default()).moving(Point2::new(speed, 0.0));
            let state = WorldState::new(0.0, vec![alice], vec![task.clone()]).unwrap();
            let m = evaluate(&l, &Context { space: &g, state: &state, task: &task }).unwrap();
            let best = g.centre(m.argmax().unwrap());
            assert!((best.x + want).abs() < 0.3 && best.y.abs() < 0.3, "speed {speed}: best at {best:?}");
            let h = l.preferred_heading_in(Pose2::default(), best, &[speed]).unwrap();
            assert!(h.abs() < 0.2, "heading {h}");
        }
        // A polar model has no Gaussian over positions to hand out.
        assert!(l.position_density_in(Pose2::default(), &[0.0]).is_err());
        assert!(l.position_density_in(Pose2::default(), &[]).is_err());
    }

    /// One component at r = 1.5 m (σ_r = 0.5 m) straight behind: the top area is at the most
    /// likely range, not σ_r²/r ≈ 0.17 m inwards as the position density p(r, β)/r would put it.
    #[test]
    fn the_polar_map_peaks_at_the_most_likely_range() {
        let diag = |v: [f64; 5]| {
            let mut c = vec![0.0; 25];
            for (i, x) in v.into_iter().enumerate() {
                c[i * 6] = x;
            }
            c
        };
        let model = Gmm::new(
            vec![1.0],
            vec![vec![1.5, -1.0, 0.0, 1.0, 0.0]],
            vec![diag([0.25, 0.04, 0.04, 0.04, 0.04])],
        )
        .unwrap();
        let columns = (0..5).map(|i| format!("f{i}")).collect();
        let l = Learned { frame: Some(Frame::Polar), columns, model, context: Vec::new() };
        let g = open_grid();
        let (s, t) = alice();
        let m = evaluate(&l, &Context { space: &g, state: &s, task: &t }).unwrap();
        let best = g.centre(m.argmax().unwrap());
        assert!((best.x + 1.5).abs() <= 0.05 + 1e-9 && best.y.abs() <= 0.05 + 1e-9, "best at {best:?}");
        // Nearer than the mean range the score falls as the Gaussian in r says.
        // (The bearing adds under 2 % at these two cells, the division by r would add 48 %.)
        let at = |x: f64| m[g.locate(Point2::new(x, 0.05)).unwrap()] as f64;
        let gauss = |x: f64| (-(x.hypot(0.05) - 1.5).powi(2) / (2.0 * (0.25 + 0.01 / 12.0))).exp();
        let (got, want) = (at(-1.05) / at(-1.55), gauss(1.05) / gauss(1.55));
        assert!((got - want).abs() < 0.03, "{got} vs {want}");
    }

    #[test]
    fn raw_models_are_not_affordances() {
        let mut l = learned(Frame::Target);
        l.frame = None;
        let g = open_grid();
        let (s, t) = alice();
        assert!(matches!(
            l.prepare(&Context { space: &g, state: &s, task: &t }),
            Err(AffordanceError::Learned(_))
        ));
    }
}
