//! A grid from `nav_msgs/msg/OccupancyGrid` (the node's `/map`, a bag's `/map`, a numpy
//! array from Python): occupancy values in the ROS convention, the origin's yaw rotating the
//! grid.

use crate::formats::msg::OccupancyGrid;
use crate::geom::Pose2;
use crate::space::{GridSpace, Occupancy, UnknownPolicy};

/// Cells of a received map at or above this occupancy are occupied (map_server's
/// `occupied_thresh` of 0.65 on the 0–100 scale).
pub const OCCUPIED: i8 = 65;

/// A grid space from an `OccupancyGrid`: −1 unknown, ≥ [`OCCUPIED`] occupied, 0 free, 1–64
/// free with that cost (÷ 100); the origin's yaw rotates the grid. Refuses a map whose data
/// is not width × height long, or whose resolution or origin is not finite and positive.
pub fn grid_from_msg(m: &OccupancyGrid, unknown: UnknownPolicy) -> Result<GridSpace, String> {
    let o = m.info.origin;
    let q = o.orientation;
    if ![q.x, q.y, q.z, q.w].iter().all(|v| v.is_finite()) {
        return Err("map origin is not finite".into());
    }
    let origin = Pose2::new(o.position.x, o.position.y, q.yaw());
    grid_from_values(
        m.info.width as usize,
        m.info.height as usize,
        &m.data,
        m.info.resolution as f64,
        origin,
        unknown,
    )
}

/// A grid space from occupancy values in the ROS convention (`data` row-major, row 0 at the
/// bottom, as `nav_msgs/OccupancyGrid` holds them): −1 (any negative) unknown, ≥ [`OCCUPIED`]
/// occupied, 0 free, 1–64 free with that cost (÷ 100). `origin` is the pose of cell (0, 0)'s
/// lower-left corner; its heading rotates the grid.
pub fn grid_from_values(
    width: usize,
    height: usize,
    data: &[i8],
    resolution: f64,
    origin: Pose2,
    unknown: UnknownPolicy,
) -> Result<GridSpace, String> {
    let (w, h) = (width, height);
    if w.checked_mul(h) != Some(data.len()) || w == 0 || h == 0 {
        return Err(format!("map of {w} × {h} cells has {} values", data.len()));
    }
    let res = resolution;
    if !(res.is_finite() && res > 0.0) {
        return Err(format!("map resolution must be finite and > 0, got {res}"));
    }
    if !origin.is_finite() {
        return Err("map origin is not finite".into());
    }
    let mut costs = vec![0.0f32; w * h];
    let cells: Vec<Occupancy> = data
        .iter()
        .zip(costs.iter_mut())
        .map(|(&v, c)| match v {
            v if v < 0 => Occupancy::Unknown,
            v if v >= OCCUPIED => Occupancy::Occupied,
            v => {
                *c = v as f32 / 100.0;
                Occupancy::Free
            }
        })
        .collect();
    let g = GridSpace::new(w, h, res, origin.position(), cells, unknown)
        .and_then(|g| g.with_costs(costs))
        .and_then(|g| g.with_yaw(origin.heading))
        .map_err(|e| e.to_string())?;
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::msg::{Header, MapMetaData, Point, Pose, Quaternion};
    use crate::geom::Point2;
    use crate::space::Space;

    #[test]
    fn maps_are_read_as_nav2_publishes_them_and_bad_ones_refused() {
        let mut m = OccupancyGrid {
            header: Header::default(),
            info: MapMetaData {
                resolution: 0.5,
                width: 3,
                height: 2,
                origin: Pose {
                    position: Point { x: 1.0, y: 2.0, z: 0.0 },
                    orientation: Quaternion::from_yaw(0.0),
                },
                ..Default::default()
            },
            data: vec![0, 100, -1, 30, 65, 0],
        };
        let g = grid_from_msg(&m, UnknownPolicy::Lethal).unwrap();
        assert_eq!(g.cells()[1], Occupancy::Occupied);
        assert_eq!(g.cells()[2], Occupancy::Unknown);
        assert_eq!((g.cells()[3], g.static_cost(3)), (Occupancy::Free, 0.3));
        assert_eq!(g.cells()[4], Occupancy::Occupied);
        assert_eq!(g.locate(Point2::new(1.25, 2.25)), Some(0));
        m.data.pop();
        assert!(grid_from_msg(&m, UnknownPolicy::Lethal).unwrap_err().contains("3 × 2 cells has 5 values"));
        m.data.push(0);
        m.info.resolution = f32::NAN;
        assert!(grid_from_msg(&m, UnknownPolicy::Lethal).is_err());
    }
}
