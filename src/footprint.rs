//! The robot's footprint: the polygon it covers on the floor, in its base frame, and the two
//! radii costmap_2d derives from it.
//!
//! As nav2's `footprint` parameter and costmap_2d's `calculateMinAndMaxDistances`: the
//! **inscribed** radius is the distance from the base frame's origin to the nearest edge of the
//! polygon (0 when the origin lies outside it), the **circumscribed** radius the distance to its
//! farthest vertex. Inflation treats every cell within the inscribed radius of an obstacle as
//! unreachable for the robot's centre (`INSCRIBED`), as costmap_2d's inflation layer does; the
//! circumscribed radius is where a footprint might touch an obstacle, reported for controllers
//! that check the whole polygon.

use crate::geom::{Point2, point_in_polygon, point_segment_distance, polygon_area};
use crate::space::SpaceError;
use serde::Serialize;

/// A footprint polygon and its radii.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Footprint {
    /// Where it came from: the links whose collision geometry made it, or `["world"]`.
    pub links: Vec<String>,
    /// The polygon, counter-clockwise, in the base frame, metres.
    pub polygon: Vec<Point2>,
    /// Distance from the origin to the nearest edge (0 if the origin is outside), metres.
    pub inscribed_radius: f64,
    /// Distance from the origin to the farthest vertex, metres.
    pub circumscribed_radius: f64,
}

impl Footprint {
    /// A footprint from a polygon as given (nav2's `footprint: [[x, y], …]`): at least three
    /// finite vertices enclosing a non-zero area. The polygon is kept as given (made
    /// counter-clockwise); it need not be convex.
    pub fn from_polygon(polygon: Vec<Point2>, links: Vec<String>) -> Result<Self, SpaceError> {
        crate::space::check_polygon("the footprint", &polygon)?;
        let mut polygon = polygon;
        if signed_area(&polygon) < 0.0 {
            polygon.reverse();
        }
        let (inscribed_radius, circumscribed_radius) = radii(&polygon);
        Ok(Self { links, polygon, inscribed_radius, circumscribed_radius })
    }

    /// The footprint of a set of points (projected geometry): their convex hull.
    pub fn hull_of(points: &[Point2], links: Vec<String>) -> Result<Self, SpaceError> {
        Self::from_polygon(convex_hull(points), links)
    }

    /// A circle of `radius` about the origin (a robot given by its radius), as a 32-gon whose
    /// radii are set to the circle's.
    pub fn circle(radius: f64) -> Self {
        let polygon = (0..32)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 32.0;
                Point2::new(radius * a.cos(), radius * a.sin())
            })
            .collect();
        Self { links: Vec::new(), polygon, inscribed_radius: radius, circumscribed_radius: radius }
    }
}

fn signed_area(p: &[Point2]) -> f64 {
    let n = p.len();
    (0..n).map(|i| p[i].cross(p[(i + 1) % n])).sum::<f64>() / 2.0
}

/// (inscribed, circumscribed) radii about the origin, as costmap_2d computes them.
fn radii(poly: &[Point2]) -> (f64, f64) {
    let o = Point2::default();
    let far = poly.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let n = poly.len();
    let near =
        (0..n).map(|i| point_segment_distance(o, poly[i], poly[(i + 1) % n])).fold(f64::INFINITY, f64::min);
    let inside = point_in_polygon(o, poly) && polygon_area(poly) > 0.0;
    (if inside { near } else { 0.0 }, far)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points.
pub fn convex_hull(points: &[Point2]) -> Vec<Point2> {
    let mut p: Vec<Point2> = points.iter().copied().filter(|q| q.x.is_finite() && q.y.is_finite()).collect();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let turn = |o: Point2, a: Point2, b: Point2| a.sub(o).cross(b.sub(o));
    let mut hull: Vec<Point2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2>> =
            if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 && turn(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 1e-15 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_husky_rectangle_has_costmap_2d_radii() {
        // 0.9874 × 0.5709 m, centred: inscribed = half the width, circumscribed = half the diagonal.
        let (hx, hy) = (0.4937, 0.28545);
        let f = Footprint::from_polygon(
            vec![Point2::new(hx, hy), Point2::new(hx, -hy), Point2::new(-hx, -hy), Point2::new(-hx, hy)],
            vec!["world".into()],
        )
        .unwrap();
        assert!((f.inscribed_radius - hy).abs() < 1e-12);
        assert!((f.circumscribed_radius - hx.hypot(hy)).abs() < 1e-12);
        assert!(signed_area(&f.polygon) > 0.0, "made counter-clockwise");
    }

    #[test]
    fn hulls_and_bad_polygons() {
        let pts: Vec<Point2> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5), (0.5, 0.0)]
            .iter()
            .map(|&(x, y)| Point2::new(x - 0.25, y - 0.5))
            .collect();
        let f = Footprint::hull_of(&pts, vec![]).unwrap();
        assert_eq!(f.polygon.len(), 4, "{:?}", f.polygon);
        assert!((f.inscribed_radius - 0.25).abs() < 1e-12);
        // The origin outside the polygon: inscribed 0.
        let off = Footprint::from_polygon(
            vec![Point2::new(1.0, 0.0), Point2::new(2.0, 0.0), Point2::new(2.0, 1.0)],
            vec![],
        )
        .unwrap();
        assert_eq!(off.inscribed_radius, 0.0);
        assert!(Footprint::from_polygon(vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0)], vec![]).is_err());
        let flat = vec![Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(2.0, 0.0)];
        assert!(Footprint::from_polygon(flat, vec![]).is_err());
    }
}
