//! A planar TF buffer: the latest transform of every frame to its parent, from `/tf` and
//! `/tf_static` (`tf2_msgs/msg/TFMessage`), and the pose of one frame in another through their
//! common ancestor (map → odom → base_link on a nav2 robot).
//!
//! Planar: each transform keeps x, y and the yaw of its rotation, which is exact for a robot on
//! the floor (the roll and pitch of a mobile base's frames are 0). Stamps are not interpolated:
//! the latest transform of each frame serves, as a costmap does with `transform_tolerance`.

use crate::formats::msg::TfMessage;
use crate::geom::{Point2, Pose2};
use std::collections::HashMap;

/// Why a transform could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TfError {
    /// The frames are not joined by any chain of transforms received so far.
    #[error("no transform from '{from}' to '{to}' (frames known: {known})")]
    NotConnected {
        /// The source frame.
        from: String,
        /// The target frame.
        to: String,
        /// The frames the buffer has, comma separated.
        known: String,
    },
    /// A transform with NaN or infinity, or a frame that is its own parent.
    #[error("transform of '{0}' is not usable (not finite, or its own parent)")]
    Bad(String),
}

#[derive(Debug, Clone)]
struct Edge {
    parent: String,
    pose: Pose2,
}

/// The latest transform of each frame to its parent.
#[derive(Debug, Clone, Default)]
pub struct TfBuffer {
    edges: HashMap<String, Edge>,
}

/// Longest chain followed (a loop in the tree ends there).
const MAX_DEPTH: usize = 64;

/// `b` (given in `a`'s frame) in the frame `a` is given in.
fn compose(a: Pose2, b: Pose2) -> Pose2 {
    let p = a.to_world(b.position());
    Pose2::new(p.x, p.y, crate::geom::wrap_angle(a.heading + b.heading))
}

/// The inverse transform: the parent's pose in the child's frame.
fn invert(a: Pose2) -> Pose2 {
    let o = a.to_local(Point2::default());
    Pose2::new(o.x, o.y, crate::geom::wrap_angle(-a.heading))
}

impl TfBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes the transforms of a message; returns the child frames it refused (non-finite, or
    /// their own parent), which keep their previous transform.
    pub fn insert(&mut self, m: &TfMessage) -> Vec<String> {
        let mut refused = Vec::new();
        for t in &m.transforms {
            let (tr, q) = (t.transform.translation, t.transform.rotation);
            let finite = [tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w].iter().all(|v| v.is_finite());
            let parent = t.header.frame_id.trim_start_matches('/');
            let child = t.child_frame_id.trim_start_matches('/');
            if !finite || parent == child || child.is_empty() || parent.is_empty() {
                refused.push(t.child_frame_id.clone());
                continue;
            }
            let pose = Pose2::new(tr.x, tr.y, q.yaw());
            self.edges.insert(child.to_string(), Edge { parent: parent.to_string(), pose });
        }
        refused
    }

    /// The frames known (children and parents).
    pub fn frames(&self) -> Vec<String> {
        let mut f: Vec<String> = self.edges.iter().flat_map(|(c, e)| [c.clone(), e.parent.clone()]).collect();
        f.sort();
        f.dedup();
        f
    }

    /// The chain from `frame` up to its root: (ancestor, pose of `frame` in that ancestor).
    fn chain(&self, frame: &str) -> Vec<(String, Pose2)> {
        let mut out = vec![(frame.to_string(), Pose2::default())];
        let mut pose = Pose2::default();
        let mut at = frame;
        for _ in 0..MAX_DEPTH {
            let Some(e) = self.edges.get(at) else { break };
            pose = compose(e.pose, pose);
            out.push((e.parent.clone(), pose));
            at = &e.parent;
        }
        out
    }

    /// The pose of frame `from`'s origin in frame `to` (`lookup("map", "base_link")` is the
    /// robot's pose on the map).
    pub fn lookup(&self, to: &str, from: &str) -> Result<Pose2, TfError> {
        let (to, from) = (to.trim_start_matches('/'), from.trim_start_matches('/'));
        let up = self.chain(from);
        let down = self.chain(to);
        for (ancestor, from_in_ancestor) in &up {
            if let Some((_, to_in_ancestor)) = down.iter().find(|(a, _)| a == ancestor) {
                return Ok(compose(invert(*to_in_ancestor), *from_in_ancestor));
            }
        }
        Err(TfError::NotConnected { from: from.into(), to: to.into(), known: self.frames().join(", ") })
    }

    /// A point given in frame `from`, in frame `to`.
    pub fn point(&self, to: &str, from: &str, p: Point2) -> Result<Point2, TfError> {
        Ok(self.lookup(to, from)?.to_world(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::msg::{Header, Quaternion, Transform, TransformStamped, Vector3};

    fn tf(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> TransformStamped {
        TransformStamped {
            header: Header { frame_id: parent.into(), ..Default::default() },
            child_frame_id: child.into(),
            transform: Transform {
                translation: Vector3 { x, y, z: 0.0 },
                rotation: Quaternion::from_yaw(yaw),
            },
        }
    }

    #[test]
    fn chains_compose_and_invert() {
        let mut b = TfBuffer::new();
        let half = std::f64::consts::FRAC_PI_2;
        let m = TfMessage {
            transforms: vec![tf("map", "odom", 1.0, 2.0, half), tf("odom", "base_link", 3.0, 0.0, half)],
        };
        assert!(b.insert(&m).is_empty());
        // odom is turned a quarter: base_link's 3 m along odom's x is 3 m along map's y.
        let r = b.lookup("map", "base_link").unwrap();
        assert!((r.x - 1.0).abs() < 1e-12 && (r.y - 5.0).abs() < 1e-12, "{r:?}");
        assert!(
            (r.heading - std::f64::consts::PI).abs() < 1e-12
                || (r.heading + std::f64::consts::PI).abs() < 1e-12
        );
        // And back: the map's origin seen from the robot.
        let inv = b.lookup("base_link", "map").unwrap();
        let back = compose(r, inv);
        assert!(back.x.abs() < 1e-12 && back.y.abs() < 1e-12 && back.heading.abs() < 1e-12, "{back:?}");
        // A sibling: a sensor under odom, seen from base_link.
        b.insert(&TfMessage { transforms: vec![tf("odom", "laser", 3.0, 1.0, 0.0)] });
        let l = b.point("map", "laser", Point2::default()).unwrap();
        assert!((l.x - 0.0).abs() < 1e-12 && (l.y - 5.0).abs() < 1e-12, "{l:?}");
        assert!(matches!(b.lookup("map", "camera"), Err(TfError::NotConnected { .. })));
    }

    #[test]
    fn bad_transforms_are_refused_and_loops_end() {
        let mut b = TfBuffer::new();
        let mut nan = tf("map", "odom", f64::NAN, 0.0, 0.0);
        assert_eq!(b.insert(&TfMessage { transforms: vec![nan.clone()] }), vec!["odom".to_string()]);
        nan.header.frame_id = "odom".into();
        nan.transform.translation.x = 0.0;
        assert_eq!(b.insert(&TfMessage { transforms: vec![nan] }).len(), 1, "its own parent");
        b.insert(&TfMessage { transforms: vec![tf("a", "b", 1.0, 0.0, 0.0), tf("b", "a", 1.0, 0.0, 0.0)] });
        assert!(b.lookup("map", "a").is_err(), "a loop is not a chain to map");
    }
}
