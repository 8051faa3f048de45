//! Context features: what a learned signature may condition on besides the follower's pose.
//!
//! A context-dependent signature is a mixture over [c₁ … c_m, x, y, cos α, sin α]: the context
//! features of s_E(t) and E at the target, then the follower's pose in the target's frame. At
//! query time Gaussian Mixture Regression conditions it on the current features, which leaves
//! a mixture over the pose ([`crate::affordance::Learned`]). Each feature is computed by one
//! function, [`ContextFeature::value`], for the demonstrations and for the query alike.

use super::LearnError;
use crate::space::Space;
use crate::state::Entity;
use serde::{Deserialize, Serialize};

/// How far [`ContextFeature::Clearance`] looks for a wall, metres: past it a place is open.
pub const CLEARANCE_REACH: f64 = 2.0;
/// How far [`ContextFeature::Width`] looks to each side, metres.
pub const WIDTH_REACH: f64 = 3.0;

/// A feature of the situation around the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContextFeature {
    /// The target's speed, m/s, from its velocity in s_E(t).
    Speed,
    /// The free space around the target: the distance from its position to the nearest wall
    /// cell or the map's edge, out to [`CLEARANCE_REACH`] (grids only: elsewhere the reach).
    Clearance,
    /// The width of the way across the target's heading: how far the floor runs to its left
    /// plus to its right, each out to [`WIDTH_REACH`] ([`GridSpace::way_across`]; grids only,
    /// elsewhere twice the reach). A corridor's width in a corridor, a door's in a doorway.
    ///
    /// [`GridSpace::way_across`]: crate::space::GridSpace::way_across
    Width,
    /// How far the target is from where it was 2 s ago, in a straight line, m
    /// ([`Entity::trail`]): a follower walks the leader's path, so this says where it is.
    #[serde(rename = "trail_2s")]
    Trail2,
    /// The same 4 s back.
    #[serde(rename = "trail_4s")]
    Trail4,
    /// The same 6 s back.
    #[serde(rename = "trail_6s")]
    Trail6,
    /// Where the target was 2 s ago, in its own frame now: metres ahead of it (negative
    /// behind; [`Entity::past_position`]). With [`ContextFeature::From2Y`], the direction the
    /// target came from, which a follower walking its path is on.
    #[serde(rename = "from_2s_x")]
    From2X,
    /// Where the target was 2 s ago, in its own frame now: metres to its left.
    #[serde(rename = "from_2s_y")]
    From2Y,
    /// The same as [`ContextFeature::From2X`], 4 s back.
    #[serde(rename = "from_4s_x")]
    From4X,
    /// The same as [`ContextFeature::From2Y`], 4 s back.
    #[serde(rename = "from_4s_y")]
    From4Y,
}

impl ContextFeature {
    /// Every feature, in the order of their names in [`ContextFeature::NAMES`].
    pub const ALL: [ContextFeature; 10] = [
        ContextFeature::Speed,
        ContextFeature::Clearance,
        ContextFeature::Width,
        ContextFeature::Trail2,
        ContextFeature::Trail4,
        ContextFeature::Trail6,
        ContextFeature::From2X,
        ContextFeature::From2Y,
        ContextFeature::From4X,
        ContextFeature::From4Y,
    ];
    /// The features a context signature uses unless told otherwise: the first six of
    /// [`ContextFeature::ALL`] (speed, clearance, width and the three trails).
    pub const DEFAULT: &'static [ContextFeature] = Self::ALL.split_at(6).0;
    /// The names `--features` and the signature's RON use.
    pub const NAMES: [&'static str; 10] = [
        "speed",
        "clearance",
        "width",
        "trail_2s",
        "trail_4s",
        "trail_6s",
        "from_2s_x",
        "from_2s_y",
        "from_4s_x",
        "from_4s_y",
    ];
    /// How far back the trail features look, seconds: the history a query needs.
    pub const HORIZON: f64 = 6.0;

    /// The feature's name.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The feature of `target` at time `now` (the state's clock), in `space`.
    pub fn value(self, space: &dyn Space, target: &Entity, now: f64) -> f64 {
        let pose = target.pose;
        match self {
            ContextFeature::Speed => target.speed(),
            ContextFeature::Trail2 => target.trail(now, 2.0),
            ContextFeature::Trail4 => target.trail(now, 4.0),
            ContextFeature::Trail6 => target.trail(now, 6.0),
            ContextFeature::From2X => pose.to_local(target.past_position(now, 2.0)).x,
            ContextFeature::From2Y => pose.to_local(target.past_position(now, 2.0)).y,
            ContextFeature::From4X => pose.to_local(target.past_position(now, 4.0)).x,
            ContextFeature::From4Y => pose.to_local(target.past_position(now, 4.0)).y,
            ContextFeature::Clearance => match space.as_grid() {
                Some(g) => g.clearance(pose.position(), CLEARANCE_REACH),
                None => CLEARANCE_REACH,
            },
            ContextFeature::Width => match space.as_grid() {
                Some(g) => {
                    let (left, right) = g.way_across(pose, WIDTH_REACH);
                    left + right
                }
                None => 2.0 * WIDTH_REACH,
            },
        }
    }

    /// The features of a comma-separated list (`"speed,clearance"`); an unknown or repeated
    /// name is an error naming it and the known ones.
    pub fn parse_list(list: &str) -> Result<Vec<ContextFeature>, LearnError> {
        let mut out = Vec::new();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let f = Self::ALL.iter().copied().find(|f| f.name() == name).ok_or_else(|| {
                LearnError::BadFeature(format!(
                    "unknown context feature `{name}` (known: {})",
                    Self::NAMES.join(", ")
                ))
            })?;
            if out.contains(&f) {
                return Err(LearnError::BadFeature(format!("context feature `{name}` is named twice")));
            }
            out.push(f);
        }
        Ok(out)
    }
}

/// The features of `features` for one target at time `now`, in order.
pub fn context_values(features: &[ContextFeature], space: &dyn Space, target: &Entity, now: f64) -> Vec<f64> {
    features.iter().map(|f| f.value(space, target, now)).collect()
}

/// The first feature of `features` whose column of `x` (rows of `d` values whose first
/// `features.len()` are the features) is constant, with its position and value.
pub fn constant_feature(x: &[f64], d: usize, features: &[ContextFeature]) -> Option<(usize, f64)> {
    (0..features.len()).find_map(|j| {
        let mut col = x.chunks_exact(d).map(|r| r[j]);
        let v0 = col.next()?;
        col.all(|v| v == v0).then_some((j, v0))
    })
}

/// Checks that no feature column of `x` (as for [`constant_feature`]) is constant: a feature
/// with zero variance cannot be conditioned on.
pub fn check_variance(x: &[f64], d: usize, features: &[ContextFeature]) -> Result<(), LearnError> {
    match constant_feature(x, d, features) {
        Some((j, v0)) => Err(LearnError::BadFeature(zero_variance(features[j], v0))),
        None => Ok(()),
    }
}

/// The message for a feature of zero variance.
pub(crate) fn zero_variance(f: ContextFeature, value: f64) -> String {
    format!("context feature `{}` has zero variance in the training data (every value is {value})", f.name())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Point2, Pose2};
    use crate::space::GridSpace;
    use crate::state::EntityKind;

    #[test]
    fn features_are_read_from_the_state_and_the_map() {
        let g =
            GridSpace::from_ascii(&["#########", "#.......#", "#########"], 0.5, Point2::default(), ".", "")
                .unwrap();
        let target = Entity {
            history: vec![
                (1.0, Point2::new(0.75, 0.75)),
                (4.0, Point2::new(1.25, 0.75)),
                (5.0, Point2::new(2.0, 0.75)),
            ],
            ..Entity::new("t", EntityKind::Robot, Pose2::new(2.25, 0.75, 0.0)).moving(Point2::new(0.3, 0.4))
        };
        let v = context_values(&ContextFeature::ALL, &g, &target, 6.0);
        assert!((v[0] - 0.5).abs() < 1e-12);
        // The corridor is one cell (0.5 m) wide: the walls are 0.25 m away, and the way across
        // it is the cell itself.
        assert!((v[1] - 0.25).abs() < 1e-9, "{}", v[1]);
        assert!(v[2] < 0.5, "{}", v[2]);
        // 2 s back is the entry at t = 4; 4 s back at t = 1; 6 s back is before the history,
        // so its oldest entry.
        assert!(
            (v[3] - 1.0).abs() < 1e-12 && (v[4] - 1.5).abs() < 1e-12 && (v[5] - 1.5).abs() < 1e-12,
            "{v:?}"
        );
        // Where it was, in its frame: 1 m and 1.5 m straight behind, …
        assert!((v[6] + 1.0).abs() < 1e-12 && v[7].abs() < 1e-12, "{v:?}");
        assert!((v[8] + 1.5).abs() < 1e-12 && v[9].abs() < 1e-12, "{v:?}");
        // … and to its left once it has turned to face +y.
        let turned = Entity { pose: Pose2::new(2.25, 0.75, std::f64::consts::FRAC_PI_2), ..target.clone() };
        assert!(ContextFeature::From2X.value(&g, &turned, 6.0).abs() < 1e-12);
        assert!((ContextFeature::From2Y.value(&g, &turned, 6.0) - 1.0).abs() < 1e-12);
        // Without a history, the trail is the speed times the time, and the past position is
        // back along the velocity.
        let bare = Entity { history: Vec::new(), ..target };
        assert!((ContextFeature::Trail4.value(&g, &bare, 6.0) - 2.0).abs() < 1e-12);
        assert!((ContextFeature::From2X.value(&g, &bare, 6.0) + 0.6).abs() < 1e-12);
        assert!((ContextFeature::From2Y.value(&g, &bare, 6.0) + 0.8).abs() < 1e-12);
    }

    #[test]
    fn a_signature_names_its_features_as_the_command_line_does() {
        for f in ContextFeature::ALL {
            assert_eq!(ron::to_string(&f).unwrap(), f.name());
            assert_eq!(ron::from_str::<ContextFeature>(f.name()).unwrap(), f);
        }
    }

    #[test]
    fn bad_lists_and_constant_features_are_refused() {
        assert_eq!(
            ContextFeature::parse_list("speed, clearance,trail_4s").unwrap(),
            vec![ContextFeature::Speed, ContextFeature::Clearance, ContextFeature::Trail4]
        );
        let e = ContextFeature::parse_list("speed,depth").unwrap_err().to_string();
        assert!(e.contains("`depth`") && e.contains("trail_6s") && !e.contains("mixture"), "{e}");
        assert!(ContextFeature::parse_list("speed,speed").is_err());
        let x = [0.5, 1.0, 2.0, 0.5, 1.5, 3.0];
        let e = check_variance(&x, 3, &[ContextFeature::Speed]).unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("zero variance") && !e.contains("mixture"), "{e}");
        assert!(check_variance(&x, 3, &[ContextFeature::Speed, ContextFeature::Clearance]).is_err());
        assert!(check_variance(&[0.5, 1.0, 0.6, 1.5], 2, &[ContextFeature::Speed]).is_ok());
    }
}
