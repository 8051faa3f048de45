//! Planar geometry: points, poses, angles and polygons.
//!
//! Everything is in metres and radians, in the map frame (x right, y up, as in ROS `map`).
//! Headings are angles: use [`wrap_angle`] and [`angle_diff`], never plain arithmetic means.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A point (or vector) in the plane, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Point2 {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
}

impl Point2 {
    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Euclidean distance to `o`.
    pub fn dist(self, o: Point2) -> f64 {
        // √(dx² + dy²), not `hypot`: map coordinates are far from overflow, and libm's hypot
        // costs several times as much in the per-area loops.
        self.dist2(o).sqrt()
    }
    /// Squared Euclidean distance to `o`.
    pub fn dist2(self, o: Point2) -> f64 {
        let (dx, dy) = (self.x - o.x, self.y - o.y);
        dx * dx + dy * dy
    }
    /// Length of the vector.
    pub fn norm(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }
    /// `self − o` (also `self - o`).
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, o: Point2) -> Point2 {
        Point2::new(self.x - o.x, self.y - o.y)
    }
    /// `self + o` (also `self + o` with the operator).
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, o: Point2) -> Point2 {
        Point2::new(self.x + o.x, self.y + o.y)
    }
    /// `k · self`.
    pub fn scale(self, k: f64) -> Point2 {
        Point2::new(self.x * k, self.y * k)
    }
    /// Dot product.
    pub fn dot(self, o: Point2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the cross product.
    pub fn cross(self, o: Point2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    /// True when both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

impl std::ops::Sub for Point2 {
    type Output = Point2;
    fn sub(self, o: Point2) -> Point2 {
        Point2::sub(self, o)
    }
}

impl std::ops::Add for Point2 {
    type Output = Point2;
    fn add(self, o: Point2) -> Point2 {
        Point2::add(self, o)
    }
}

/// A planar pose: position and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose2 {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading α, radians.
    #[serde(default)]
    pub heading: f64,
}

impl Pose2 {
    /// A pose from x, y and heading.
    pub const fn new(x: f64, y: f64, heading: f64) -> Self {
        Self { x, y, heading }
    }
    /// The position part.
    pub fn position(self) -> Point2 {
        Point2::new(self.x, self.y)
    }
    /// True when x, y and heading are all finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.heading.is_finite()
    }
    /// Expresses the world point `p` in this pose's frame (x forward, y to the left).
    pub fn to_local(self, p: Point2) -> Point2 {
        Frame::of(self).to_local(p)
    }
    /// Maps the point `p`, given in this pose's frame, to the world frame.
    pub fn to_world(self, p: Point2) -> Point2 {
        let (s, c) = self.heading.sin_cos();
        Point2::new(self.x + c * p.x - s * p.y, self.y + s * p.x + c * p.y)
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// The signed difference `a − b`, wrapped to (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b)
}

/// Shoelace area of a simple polygon (positive whatever the winding).
pub fn polygon_area(poly: &[Point2]) -> f64 {
    signed_area(poly).abs()
}

fn signed_area(poly: &[Point2]) -> f64 {
    let n = poly.len();
    let mut s = 0.0;
    for i in 0..n {
        s += poly[i].cross(poly[(i + 1) % n]);
    }
    0.5 * s
}

/// Area centroid of a simple polygon; the vertex mean for a degenerate one.
pub fn polygon_centroid(poly: &[Point2]) -> Point2 {
    let a = signed_area(poly);
    let n = poly.len();
    if a.abs() < 1e-12 {
        let s = poly.iter().fold(Point2::default(), |acc, p| acc.add(*p));
        return s.scale(1.0 / n.max(1) as f64);
    }
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let w = p.cross(q);
        cx += (p.x + q.x) * w;
        cy += (p.y + q.y) * w;
    }
    Point2::new(cx / (6.0 * a), cy / (6.0 * a))
}

/// Even-odd point-in-polygon test (points on the boundary may fall either way).
pub fn point_in_polygon(p: Point2, poly: &[Point2]) -> bool {
    let n = poly.len();
    let mut inside = false;
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Parameter `t ∈ [0, 1]` along `p0→p1` where it properly crosses segment `q0→q1`, if it does.
pub fn segment_intersection(p0: Point2, p1: Point2, q0: Point2, q1: Point2) -> Option<f64> {
    let r = p1.sub(p0);
    let s = q1.sub(q0);
    let denom = r.cross(s);
    if denom.abs() < 1e-15 {
        return None;
    }
    let qp = q0.sub(p0);
    let t = qp.cross(s) / denom;
    let u = qp.cross(r) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Distance from `p` to the segment `a→b`.
pub fn point_segment_distance(p: Point2, a: Point2, b: Point2) -> f64 {
    let ab = b.sub(a);
    let l2 = ab.dot(ab);
    if l2 == 0.0 {
        return p.dist(a);
    }
    let t = (p.sub(a).dot(ab) / l2).clamp(0.0, 1.0);
    p.dist(a.add(ab.scale(t)))
}

/// A pose's frame with its heading's sine and cosine worked out once, for mapping many points
/// into it ([`Pose2::to_local`] gives the same bits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The frame's origin.
    pub origin: Point2,
    sin: f64,
    cos: f64,
}

impl Frame {
    /// The frame of `pose`.
    pub fn of(pose: Pose2) -> Self {
        let (sin, cos) = pose.heading.sin_cos();
        Self { origin: pose.position(), sin, cos }
    }

    /// `p` in this frame: x along the heading, y to its left.
    #[inline]
    pub fn to_local(&self, p: Point2) -> Point2 {
        let (s, c) = (self.sin, self.cos);
        let d = p.sub(self.origin);
        Point2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn wrap_is_half_open_at_minus_pi() {
        assert_relative_eq!(wrap_angle(PI), PI);
        assert_relative_eq!(wrap_angle(-PI), PI);
        assert_relative_eq!(wrap_angle(3.0 * PI / 2.0), -PI / 2.0);
        assert_relative_eq!(angle_diff(0.1, -0.1 + 2.0 * PI), 0.2, epsilon = 1e-12);
    }

    #[test]
    fn local_and_world_frames_are_inverse() {
        let pose = Pose2::new(1.0, 2.0, 0.7);
        let p = Point2::new(-3.0, 0.5);
        let back = pose.to_world(pose.to_local(p));
        assert_relative_eq!(back.x, p.x, epsilon = 1e-12);
        assert_relative_eq!(back.y, p.y, epsilon = 1e-12);
        // A point straight ahead of a pose facing +y is at local (d, 0).
        let l = Pose2::new(0.0, 0.0, PI / 2.0).to_local(Point2::new(0.0, 2.0));
        assert_relative_eq!(l.x, 2.0, epsilon = 1e-12);
        assert_relative_eq!(l.y, 0.0, epsilon = 1e-12);
    }

    #[test]
    fn polygon_measures() {
        let sq = [Point2::new(0.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 2.0), Point2::new(0.0, 2.0)];
        assert_relative_eq!(polygon_area(&sq), 4.0);
        let c = polygon_centroid(&sq);
        assert_relative_eq!(c.x, 1.0);
        assert!(point_in_polygon(Point2::new(1.0, 1.5), &sq));
        assert!(!point_in_polygon(Point2::new(2.5, 1.0), &sq));
        let t = segment_intersection(Point2::new(-1.0, 1.0), Point2::new(3.0, 1.0), sq[0], sq[3]);
        assert_relative_eq!(t.unwrap_or(f64::NAN), 0.25);
    }
}
