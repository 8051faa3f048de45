//! Demonstrations as features for learning the following affordance.
//!
//! A demonstration step is (t, target pose ⟨x_T, y_T, α_T⟩, follower pose ⟨x_F, y_F, α_F⟩).
//!
//! - [`Frame::Target`] (the default) learns the follower's pose *in the target's frame*:
//!   [x, y, cos α, sin α] with (x, y) the follower's position relative to the target (x along the
//!   target's heading) and α its heading relative to the target's. It does not depend on where
//!   the target stands, so a few demonstrations cover the whole map, and the heading is a point
//!   on the circle: no jump at ±π.
//! - [`Frame::Absolute`] is the paper's formulation, [x_T, y_T, α_T, x_F, y_F, α_F] with raw
//!   angles. The joint density must cover every target position it will be queried at, so BIC
//!   keeps asking for more components as demonstrations cover more of the map, and a heading
//!   near ±π is split into two far-apart clusters, which breaks the regression there.
//! - [`Frame::Polar`] is the target frame in range and bearing, [r, cos β, sin β, cos α, sin α]:
//!   the coordinates of the designed following signature. A follower who swings round the
//!   target at one distance is one band of range, where in (x, y) it is an arc that ellipses
//!   fit badly (their mean falls inside the arc, closer than the follower ever was).

use crate::geom::{Pose2, wrap_angle};
use serde::{Deserialize, Serialize};

/// The columns of a demonstration CSV (as `stam simulate` writes it), besides `t`.
pub const DEMO_COLUMNS: [&str; 6] =
    ["target_x", "target_y", "target_heading", "follower_x", "follower_y", "follower_heading"];

/// Names of a frame's feature dimensions.
pub fn feature_names(frame: Frame) -> Vec<String> {
    match frame {
        Frame::Target => ["x", "y", "cos_heading", "sin_heading"].iter().map(|s| s.to_string()).collect(),
        Frame::Absolute => DEMO_COLUMNS.iter().map(|s| s.to_string()).collect(),
        Frame::Polar => ["range", "cos_bearing", "sin_bearing", "cos_heading", "sin_heading"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
    }
}

/// The feature rows of a demonstration table (which must have [`DEMO_COLUMNS`]).
pub fn demo_features(table: &super::Table, frame: Frame, file: &str) -> Result<Vec<f64>, super::LearnError> {
    let names: Vec<String> = DEMO_COLUMNS.iter().map(|s| s.to_string()).collect();
    let t = table.select(&names, file)?;
    Ok(t.values
        .chunks_exact(6)
        .flat_map(|r| frame.features(Pose2::new(r[0], r[1], r[2]), Pose2::new(r[3], r[4], r[5])))
        .collect())
}

/// The rows [c₁ … c_m, pose features] of a demonstration table for a signature with context:
/// the columns named after `context` (as `stam simulate` writes them), then
/// [`demo_features`]. A feature missing from the table, or constant in it, is an error naming
/// `file` and the feature.
pub fn demo_context_features(
    table: &super::Table,
    frame: Frame,
    context: &[super::ContextFeature],
    file: &str,
) -> Result<Vec<f64>, super::LearnError> {
    let pose = demo_features(table, frame, file)?;
    if context.is_empty() {
        return Ok(pose);
    }
    let names: Vec<String> = context.iter().map(|f| f.name().to_string()).collect();
    let c = table.select(&names, file)?;
    let d = context.len() + frame.dim();
    let x: Vec<f64> = c
        .values
        .chunks_exact(context.len())
        .zip(pose.chunks_exact(frame.dim()))
        .flat_map(|(c, p)| c.iter().chain(p).copied())
        .collect();
    if let Some((j, v0)) = super::context::constant_feature(&x, d, context) {
        return Err(super::LearnError::Csv {
            file: file.into(),
            line: 1,
            column: 1 + table.columns.iter().position(|n| n == context[j].name()).unwrap_or(0),
            message: super::context::zero_variance(context[j], v0),
        });
    }
    Ok(x)
}

/// Which features to learn from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Frame {
    /// Follower relative to the target: [x, y, cos α, sin α].
    #[default]
    Target,
    /// The paper's [x_T, y_T, α_T, x_F, y_F, α_F].
    Absolute,
    /// Follower relative to the target in range and bearing: [r, cos β, sin β, cos α, sin α],
    /// r the distance to the target and β the bearing from its heading, as the designed
    /// following signature (a distance band × a bearing sector) measures them. A component is
    /// a band of ranges at a bearing, not an ellipse of positions, so a mixture over it keeps
    /// the distance of a follower who swings round the target.
    Polar,
}

/// Turning poses into feature rows and back.
pub trait PoseFeatures {
    /// Feature dimension.
    fn dim(self) -> usize;
    /// The feature row of one demonstration step.
    fn features(self, target: Pose2, follower: Pose2) -> Vec<f64>;
}

impl PoseFeatures for Frame {
    fn dim(self) -> usize {
        match self {
            Frame::Target => 4,
            Frame::Absolute => 6,
            Frame::Polar => 5,
        }
    }
    fn features(self, target: Pose2, follower: Pose2) -> Vec<f64> {
        match self {
            Frame::Polar => {
                let p = target.to_local(follower.position());
                let (b, a) = (p.y.atan2(p.x), wrap_angle(follower.heading - target.heading));
                vec![p.norm(), b.cos(), b.sin(), a.cos(), a.sin()]
            }
            Frame::Target => {
                let p = target.to_local(follower.position());
                let a = wrap_angle(follower.heading - target.heading);
                vec![p.x, p.y, a.cos(), a.sin()]
            }
            Frame::Absolute => {
                vec![target.x, target.y, target.heading, follower.x, follower.y, follower.heading]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point2;

    #[test]
    fn target_frame_is_invariant_to_where_the_target_stands() {
        let f = Pose2::new(-1.5, 0.0, 0.0);
        let a = Frame::Target.features(Pose2::new(0.0, 0.0, 0.0), f);
        let moved = Pose2::new(3.0, 4.0, 1.0);
        let b = Frame::Target.features(moved, moved.to_world(Point2::new(-1.5, 0.0)).into_pose(1.0));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
        }
        assert_eq!(Frame::Absolute.features(moved, f).len(), 6);
    }

    trait IntoPose {
        fn into_pose(self, h: f64) -> Pose2;
    }
    impl IntoPose for Point2 {
        fn into_pose(self, h: f64) -> Pose2 {
            Pose2::new(self.x, self.y, h)
        }
    }
}
