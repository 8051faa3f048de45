//! Context features: what a learned signature may condition on besides the follower's pose.
//!
//! A context-dependent signature is a mixture over [c₁ … c_m, x, y, cos α, sin α]: the context
//! features of s_E(t) and E at the target, then the follower's pose in the target's frame. At
//! query time Gaussian Mixture Regression conditions it on the current features, which leaves
//! a mixture over the pose ([`crate::affordance::Learned`]). Each feature is computed by one
//! function, [`ContextFeature::value`], for the demonstrations and for the query alike.

use super::LearnError;
use crate::geom::{Point2, Pose2};
use crate::space::Space;
use serde::{Deserialize, Serialize};

/// How far [`ContextFeature::Clearance`] looks for a wall, metres: past it a place is open.
pub const CLEARANCE_REACH: f64 = 2.0;

/// A feature of the situation around the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContextFeature {
    /// The target's speed, m/s, from its velocity in s_E(t).
    Speed,
    /// The free space around the target: the distance from its position to the nearest wall
    /// cell or the map's edge, out to [`CLEARANCE_REACH`] (grids only: elsewhere the reach).
    Clearance,
}

impl ContextFeature {
    /// Every feature, in the order of their names in [`ContextFeature::NAMES`].
    pub const ALL: [ContextFeature; 2] = [ContextFeature::Speed, ContextFeature::Clearance];
    /// The names `--features` and the signature's RON use.
    pub const NAMES: [&'static str; 2] = ["speed", "clearance"];

    /// The feature's name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The feature of a target at `pose` moving at `velocity`, in `space`.
    pub fn value(self, space: &dyn Space, pose: Pose2, velocity: Point2) -> f64 {
        match self {
            ContextFeature::Speed => velocity.norm(),
            ContextFeature::Clearance => match space.as_grid() {
                Some(g) => g.clearance(pose.position(), CLEARANCE_REACH),
                None => CLEARANCE_REACH,
            },
        }
    }

    /// The features of a comma-separated list (`"speed,clearance"`); an unknown or repeated
    /// name is an error naming it and the known ones.
    pub fn parse_list(list: &str) -> Result<Vec<ContextFeature>, LearnError> {
        let mut out = Vec::new();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let f = Self::ALL.iter().copied().find(|f| f.name() == name).ok_or_else(|| {
                LearnError::BadModel(format!(
                    "unknown context feature `{name}` (known: {})",
                    Self::NAMES.join(", ")
                ))
            })?;
            if out.contains(&f) {
                return Err(LearnError::BadModel(format!("context feature `{name}` is named twice")));
            }
            out.push(f);
        }
        Ok(out)
    }
}

/// The features of `features` for one target, in order.
pub fn context_values(features: &[ContextFeature], space: &dyn Space, pose: Pose2, velocity: Point2) -> Vec<f64> {
    features.iter().map(|f| f.value(space, pose, velocity)).collect()
}

/// Checks that no feature column of `x` (rows of `d` values whose first `features.len()` are the
/// features) is constant: a feature with zero variance cannot be conditioned on.
pub fn check_variance(x: &[f64], d: usize, features: &[ContextFeature]) -> Result<(), LearnError> {
    for (j, f) in features.iter().enumerate() {
        let mut col = x.chunks_exact(d).map(|r| r[j]);
        let first = col.next();
        if let Some(v0) = first
            && col.all(|v| v == v0)
        {
            return Err(LearnError::BadModel(format!(
                "context feature `{}` has zero variance in the training data (every value is {v0})",
                f.name()
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::GridSpace;

    #[test]
    fn features_are_read_from_the_state_and_the_map() {
        let g = GridSpace::from_ascii(&["#########", "#.......#", "#########"], 0.5, Point2::default(), ".", "")
            .unwrap();
        let pose = Pose2::new(2.25, 0.75, 0.0);
        let v = context_values(&ContextFeature::ALL, &g, pose, Point2::new(0.3, 0.4));
        assert!((v[0] - 0.5).abs() < 1e-12);
        // The corridor is one cell (0.5 m) wide: the walls are 0.25 m away.
        assert!((v[1] - 0.25).abs() < 1e-9, "{}", v[1]);
    }

    #[test]
    fn bad_lists_and_constant_features_are_refused() {
        assert_eq!(ContextFeature::parse_list("speed, clearance").unwrap(), ContextFeature::ALL.to_vec());
        let e = ContextFeature::parse_list("speed,width").unwrap_err().to_string();
        assert!(e.contains("`width`") && e.contains("clearance"), "{e}");
        assert!(ContextFeature::parse_list("speed,speed").is_err());
        let x = [0.5, 1.0, 2.0, 0.5, 1.5, 3.0];
        let e = check_variance(&x, 3, &[ContextFeature::Speed]).unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("zero variance"), "{e}");
        assert!(check_variance(&x, 3, &[ContextFeature::Speed, ContextFeature::Clearance]).is_err());
        assert!(check_variance(&[0.5, 1.0, 0.6, 1.5], 2, &[ContextFeature::Speed]).is_ok());
    }
}
