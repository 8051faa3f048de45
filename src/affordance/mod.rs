//! STA functions f_{E,θ}: S × T → A_E.
//!
//! An [`Affordance`] is the function; its fields are the signature θ. Given a [`Context`]
//! (the space E, the state s_E(t), the task τ), [`Affordance::prepare`] resolves what it needs
//! from the state (the target's pose, the people around) and returns an [`Evaluator`] that
//! scores any area in [0, 1]. [`evaluate`] fills a whole [`AreaMap`];
//! [`Maps`](crate::pipeline::Maps) keeps the maps of a STAM from tick to tick and re-evaluates
//! only where a local affordance's bounded [`Support`] moved.
//!
//! Built-ins, one file each:
//!
//! | type | what it scores | support |
//! | --- | --- | --- |
//! | [`DistanceBand`] | distance to the target inside [min, max], soft edges | disc |
//! | [`BearingSector`] | bearing around the target's heading (behind, beside, in front) | none |
//! | [`PersonalSpace`] | 1 − proxemic cost of people (asymmetric Gaussian, speed-elongated) | disc |
//! | [`Visibility`] | line of sight to the target within a range | disc |
//! | [`KeepAway`] | away from the target and out of its way (avoid) | disc, 1 outside |
//! | [`SemanticLabels`] | label → likelihood, keep-out labels → 0 | none |
//! | [`Temporal`] | p(t) (or 1 − p(t)) of the area's FreMEn model at the world's time | none |
//! | [`Learned`] | a fitted mixture's density of the follower's position given the target's pose | none |
//! | [`Coverage`] | 1 where no fixed sensor of s_E(t) watches (surveillance) | none |
//! | [`Staleness`] | 1 − exp(−(t − t_seen)/τ): how long ago the robot itself saw the area | none |

mod bearing;
mod coverage;
mod distance;
mod keepaway;
mod learned;
mod proxemic;
mod semantic;
mod staleness;
mod temporal;
mod visibility;

pub use bearing::BearingSector;
pub use coverage::Coverage;
pub use distance::DistanceBand;
pub use keepaway::KeepAway;
pub use learned::Learned;
pub use proxemic::PersonalSpace;
pub use semantic::SemanticLabels;
pub use staleness::Staleness;
pub use temporal::{Temporal, TemporalScore};
pub use visibility::Visibility;

use crate::geom::Point2;
use crate::map::AreaMap;
use crate::space::{AreaId, Space};
use crate::state::{Entity, Task, WorldState};

/// What an STA function is evaluated on: E, s_E(t) and τ.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    /// The environment representation E.
    pub space: &'a dyn Space,
    /// The world state s_E(t).
    pub state: &'a WorldState,
    /// The task τ the map is for.
    pub task: &'a Task,
}

impl<'a> Context<'a> {
    /// The entity the task is about.
    pub fn target(&self) -> Result<&'a Entity, AffordanceError> {
        self.state
            .entity(&self.task.target)
            .ok_or_else(|| AffordanceError::UnknownEntity(self.task.target.clone()))
    }
}

/// A bounded support: outside the disc the affordance is the constant `outside`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Centre of the disc.
    pub centre: Point2,
    /// Radius, metres.
    pub radius: f64,
    /// Value of every area whose centre is outside the disc.
    pub outside: f32,
}

/// An STA function f_{E,θ}; its fields are the signature θ.
pub trait Affordance: Send + Sync {
    /// Resolves the state this evaluation needs and returns the per-area scorer.
    fn prepare<'a>(&'a self, ctx: &Context<'a>) -> Result<Box<dyn Evaluator + 'a>, AffordanceError>;
    /// The distances to the task's target this affordance asks for, (min, max) metres, when it
    /// is a band of distances: what a run's report measures the robot's distance against.
    /// Default: none.
    fn distance_band(&self) -> Option<(f64, f64)> {
        None
    }
}

/// An affordance bound to one state: scores areas.
pub trait Evaluator: Send + Sync {
    /// Likelihood in [0, 1] that area `area`, whose centre is `at`, affords the task.
    fn value(&self, area: AreaId, at: Point2) -> f32;
    /// The bounded support, for local affordances.
    fn support(&self) -> Option<Support> {
        None
    }
    /// The numbers of s_E(t) and τ this evaluation read (poses, speeds), so that a caller
    /// holding the previous map can tell whether it still holds: evaluators of one affordance
    /// over one space with equal inputs score every area alike. `None`, the default: unknown,
    /// so always evaluated again.
    fn inputs(&self) -> Option<Vec<f64>> {
        None
    }
    /// A promise that only areas whose centres lie within `radius` of `centre` will be asked,
    /// so that work done once for all areas (a field of view) can stop there. Default: nothing
    /// to do.
    fn restrict(&mut self, _centre: Point2, _radius: f64) {}
    /// A fast path that scores every area of `space` at once (e.g. row by row on a grid):
    /// returns `false`, the default, to be scored area by area with [`Evaluator::value`].
    fn fill(&self, _space: &dyn Space, _out: &mut [f32]) -> bool {
        false
    }
}

/// Errors of affordance evaluation and signatures.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AffordanceError {
    /// The task names an entity that is not in the state.
    #[error("the task's target '{0}' is not in the world state")]
    UnknownEntity(String),
    /// A signature parameter outside its range.
    #[error("signature parameter {what} must be {expected}, got {value}")]
    BadParameter {
        /// Which parameter.
        what: String,
        /// Its range, in words.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A learned signature that cannot be used as asked.
    #[error("learned signature: {0}")]
    Learned(String),
    /// A temporal signature that cannot be used as asked.
    #[error("temporal signature: {0}")]
    Temporal(String),
    /// An output slice whose length is not the number of areas.
    #[error("map has {got} values for {expected} areas")]
    WrongLength {
        /// Areas in the space.
        expected: usize,
        /// Values given.
        got: usize,
    },
}

/// Checks a signature parameter against a range.
pub(crate) fn check(
    what: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), AffordanceError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(AffordanceError::BadParameter { what: what.to_string(), expected, value })
    }
}

/// Smooth step from 0 (at `x ≤ 0`) to 1 (at `x ≥ 1`), C¹ continuous.
pub(crate) fn smoothstep(x: f64) -> f64 {
    let t = x.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// 1 inside [lo, hi], falling smoothly to 0 over `soft` outside it (a hard edge if soft = 0).
pub(crate) fn soft_interval(x: f64, lo: f64, hi: f64, soft: f64) -> f64 {
    if x < lo {
        if soft > 0.0 { smoothstep(1.0 - (lo - x) / soft) } else { 0.0 }
    } else if x > hi {
        if soft > 0.0 { smoothstep(1.0 - (x - hi) / soft) } else { 0.0 }
    } else {
        1.0
    }
}

/// Evaluates f_{E,θ}(s_E(t), τ) over every area: A_E^i.
pub fn evaluate(affordance: &dyn Affordance, ctx: &Context) -> Result<AreaMap, AffordanceError> {
    let mut out = AreaMap::filled(ctx.space.len(), 0.0);
    evaluate_into(affordance, ctx, &mut out)?;
    Ok(out)
}

/// [`evaluate`] into an existing map (its length must be the number of areas).
pub fn evaluate_into(
    affordance: &dyn Affordance,
    ctx: &Context,
    out: &mut [f32],
) -> Result<Option<Support>, AffordanceError> {
    let n = ctx.space.len();
    if out.len() != n {
        return Err(AffordanceError::WrongLength { expected: n, got: out.len() });
    }
    let ev = affordance.prepare(ctx)?;
    fill(&*ev, ctx.space, out);
    Ok(ev.support())
}

/// Scores every area: the evaluator's own fast path; else the support's disc and the constant
/// outside it; else all areas.
pub(crate) fn fill(ev: &dyn Evaluator, space: &dyn Space, out: &mut [f32]) {
    if ev.fill(space, out) {
        return;
    }
    match ev.support() {
        Some(s) => {
            out.fill(s.outside);
            let mut areas = Vec::new();
            space.areas_within(s.centre, s.radius, &mut areas);
            fill_areas(ev, space, &areas, out);
        }
        None => fill_all(ev, space, out),
    }
}

fn fill_all(ev: &dyn Evaluator, space: &dyn Space, out: &mut [f32]) {
    use rayon::prelude::*;
    const CHUNK: usize = 1 << 14;
    out.par_chunks_mut(CHUNK).enumerate().for_each(|(k, chunk)| {
        let base = k * CHUNK;
        for (i, v) in chunk.iter_mut().enumerate() {
            let a = base + i;
            *v = ev.value(a, space.centre(a));
        }
    });
}

/// Scores the listed areas into `out` (indexed by area).
pub(crate) fn fill_areas(ev: &dyn Evaluator, space: &dyn Space, areas: &[AreaId], out: &mut [f32]) {
    if areas.len() < PARALLEL {
        for &a in areas {
            out[a] = ev.value(a, space.centre(a));
        }
        return;
    }
    let mut values = Vec::new();
    values_at(ev, space, areas, &mut values);
    for (&a, v) in areas.iter().zip(values) {
        out[a] = v;
    }
}

/// Past this many areas a list is scored in parallel.
const PARALLEL: usize = 1 << 16;

/// The scores of the listed areas, in their order, into `out` (cleared first); in parallel for
/// long lists (each value is computed alone, so the result is the same on any number of
/// threads).
pub(crate) fn values_at(ev: &dyn Evaluator, space: &dyn Space, areas: &[AreaId], out: &mut Vec<f32>) {
    use rayon::prelude::*;
    out.clear();
    if areas.len() < PARALLEL {
        out.extend(areas.iter().map(|&a| ev.value(a, space.centre(a))));
    } else {
        out.par_extend(
            areas.par_chunks(PARALLEL / 4).flat_map_iter(|c| c.iter().map(|&a| ev.value(a, space.centre(a)))),
        );
    }
}

#[cfg(test)]
pub(crate) mod testutil {
    use crate::geom::{Point2, Pose2};
    use crate::space::GridSpace;
    use crate::state::{Entity, EntityKind, Task, TaskKind, WorldState};

    /// A 10 m × 10 m open grid at 0.1 m, origin at (−5, −5).
    pub fn open_grid() -> GridSpace {
        let row = ".".repeat(100);
        let rows: Vec<&str> = (0..100).map(|_| row.as_str()).collect();
        GridSpace::from_ascii(&rows, 0.1, Point2::new(-5.0, -5.0), ".", "").unwrap()
    }

    /// A person "alice" at the origin facing +x, followed.
    pub fn alice() -> (WorldState, Task) {
        let t = Task::new(TaskKind::Follow, "alice");
        let s = WorldState::new(
            0.0,
            vec![Entity::new("alice", EntityKind::Person, Pose2::new(0.0, 0.0, 0.0))],
            vec![t.clone()],
        )
        .unwrap();
        (s, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soft_interval_shape() {
        assert_eq!(soft_interval(1.2, 1.0, 2.0, 0.5), 1.0);
        assert_eq!(soft_interval(0.4, 1.0, 2.0, 0.5), 0.0);
        assert_eq!(soft_interval(0.75, 1.0, 2.0, 0.5), 0.5);
        assert_eq!(soft_interval(2.01, 1.0, 2.0, 0.0), 0.0);
    }
}
