//! The ROS 2 messages stam reads and writes, as serde structs laid out field by field like
//! their `.msg` definitions (CDR is the fields in order), and their conversions: bags
//! ([`super::bag`]) and the live node ([`crate::ros`]) share them.

use crate::geom::Pose2;
use crate::space::{GridSpace, Occupancy};
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds in the second.
    pub nanosec: u32,
}
/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Header {
    /// The stamp.
    pub stamp: Time,
    /// The frame.
    pub frame_id: String,
}
/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Point {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}
/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}
/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}
/// `nav_msgs/msg/MapMetaData`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct MapMetaData {
    /// When the map was loaded.
    pub map_load_time: Time,
    /// Metres per cell.
    pub resolution: f32,
    /// Cells.
    pub width: u32,
    /// Cells.
    pub height: u32,
    /// Pose of cell (0, 0)'s lower-left corner.
    pub origin: Pose,
}
/// `nav_msgs/msg/OccupancyGrid`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct OccupancyGrid {
    /// Header.
    pub header: Header,
    /// Geometry.
    pub info: MapMetaData,
    /// Row-major from cell (0, 0), 0–100, −1 unknown.
    pub data: Vec<i8>,
}
/// `nav_msgs/msg/Path`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Path {
    /// Header.
    pub header: Header,
    /// The poses.
    pub poses: Vec<PoseStamped>,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}
/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Transform {
    /// Translation.
    pub translation: Vector3,
    /// Rotation.
    pub rotation: Quaternion,
}
/// `geometry_msgs/msg/TransformStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TransformStamped {
    /// Header: the parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child's pose in the parent frame.
    pub transform: Transform,
}
/// `tf2_msgs/msg/TFMessage` (on `/tf` and `/tf_static`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
/// `people_msgs/msg/Person`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Person {
    /// The person's id.
    pub name: String,
    /// Position in the header's frame.
    pub position: Point,
    /// Velocity in the header's frame.
    pub velocity: Point,
    /// How sure the tracker is, [0, 1].
    pub reliability: f64,
    /// Tag names.
    pub tagnames: Vec<String>,
    /// Tag values.
    pub tags: Vec<String>,
}
/// `people_msgs/msg/People`: what a people tracker publishes, the input of ROS social layers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct People {
    /// Header: the frame of the positions.
    pub header: Header,
    /// The people.
    pub people: Vec<Person>,
}
/// `std_msgs/msg/String`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
/// `rosgraph_msgs/msg/Clock`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Clock {
    /// The simulated time.
    pub clock: Time,
}
/// `nav2_msgs/msg/CostmapFilterInfo`: tells nav2's costmap filters which mask to use.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CostmapFilterInfo {
    /// Header.
    pub header: Header,
    /// 0 keepout (or preferred lanes), 1 speed limit in %, 2 in m/s.
    #[serde(rename = "type")]
    pub filter_type: u8,
    /// The mask's topic.
    pub filter_mask_topic: String,
    /// Value = base + multiplier · mask.
    pub base: f32,
    /// Value = base + multiplier · mask.
    pub multiplier: f32,
}

impl Time {
    /// Seconds as a ROS time (negative times clamp to 0).
    pub fn from_seconds(t: f64) -> Self {
        let t = t.max(0.0);
        let sec = t.floor();
        let nanosec = (((t - sec) * 1e9).round() as u32).min(999_999_999);
        Self { sec: sec.min(i32::MAX as f64) as i32, nanosec }
    }
    /// The time in seconds.
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// Seconds as nanoseconds (for MCAP records).
pub fn nanoseconds(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

impl Quaternion {
    /// A rotation by `yaw` about z.
    pub fn from_yaw(yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Self { x: 0.0, y: 0.0, z: s, w: c }
    }
    /// The yaw of the rotation (about z, for a planar robot).
    pub fn yaw(&self) -> f64 {
        let (x, y, z, w) = (self.x, self.y, self.z, self.w);
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

/// A planar pose as a Pose.
pub fn pose(p: Pose2) -> Pose {
    Pose { position: Point { x: p.x, y: p.y, z: 0.0 }, orientation: Quaternion::from_yaw(p.heading) }
}

/// A planar pose as a PoseStamped at time `t` in `frame`.
pub fn pose_stamped(p: Pose2, t: f64, frame: &str) -> PoseStamped {
    PoseStamped { header: Header { stamp: Time::from_seconds(t), frame_id: frame.into() }, pose: pose(p) }
}

/// Poses along a path as a Path at time `t` in `frame`.
pub fn path(poses: &[Pose2], t: f64, frame: &str) -> Path {
    let header = Header { stamp: Time::from_seconds(t), frame_id: frame.into() };
    Path {
        header: header.clone(),
        poses: poses.iter().map(|&p| PoseStamped { header: header.clone(), pose: pose(p) }).collect(),
    }
}

/// `values` (one per cell, in [0, 1]; NaN unknown) over `grid` as an OccupancyGrid:
/// round(100·value), −1 where the value is NaN or the cell unknown.
pub fn occupancy_grid(grid: &GridSpace, values: &[f32], t: f64, frame: &str) -> OccupancyGrid {
    let data = values.iter().zip(grid.cells()).map(|(&v, &c)| occupancy(v, c)).collect();
    grid_message(grid, data, t, frame)
}

/// A mask over `grid` as an OccupancyGrid: 100 where `mask` holds, 0 elsewhere, −1 where the
/// map is unknown; encoded straight from the mask, with no map of floats in between.
pub fn occupancy_mask(grid: &GridSpace, mask: &[bool], t: f64, frame: &str) -> OccupancyGrid {
    let data = mask
        .iter()
        .zip(grid.cells())
        .map(|(&m, &c)| {
            if c == Occupancy::Unknown {
                -1
            } else if m {
                100
            } else {
                0
            }
        })
        .collect();
    grid_message(grid, data, t, frame)
}

/// An OccupancyGrid over `grid` with cell values `data`.
fn grid_message(grid: &GridSpace, data: Vec<i8>, t: f64, frame: &str) -> OccupancyGrid {
    let time = Time::from_seconds(t);
    let o = grid.origin();
    OccupancyGrid {
        header: Header { stamp: time, frame_id: frame.into() },
        info: MapMetaData {
            map_load_time: time,
            resolution: grid.resolution() as f32,
            width: grid.width() as u32,
            height: grid.height() as u32,
            origin: pose(Pose2::new(o.x, o.y, grid.yaw())),
        },
        data,
    }
}

/// The 0–100 value of a grid cell, −1 where the map does not know.
fn occupancy(v: f32, cell: Occupancy) -> i8 {
    if v.is_nan() || cell == Occupancy::Unknown { -1 } else { (v.clamp(0.0, 1.0) * 100.0).round() as i8 }
}

/// A message from its serialized form on the wire (and in bags): the 4-byte encapsulation
/// header (CDR, big- or little-endian), then the CDR fields.
pub fn from_cdr<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let (head, body) = bytes.split_at_checked(4).ok_or("shorter than the 4-byte encapsulation header")?;
    match head[..2] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body).map(|(m, _)| m),
        [0x00, 0x00] => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body).map(|(m, _)| m),
        _ => return Err(format!("encapsulation {:02x}{:02x} is not plain CDR", head[0], head[1])),
    }
    .map_err(|e| e.to_string())
}

/// A message in its serialized form: little-endian CDR after the encapsulation header.
pub fn to_cdr<T: Serialize>(m: &T) -> Result<Vec<u8>, String> {
    let mut data = vec![0x00, 0x01, 0x00, 0x00];
    data.extend(cdr_encoding::to_vec::<T, byteorder::LittleEndian>(m).map_err(|e| e.to_string())?);
    Ok(data)
}
