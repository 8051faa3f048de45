//! Results back to ROS 2: an MCAP file as rosbag2 records it.
//!
//! Profile `ros2`; one channel per topic, message encoding `cdr`, schemas in `ros2msg` encoding
//! (the `.msg` text of the type followed by the definitions it uses, separated as rosbag2
//! separates them), so that `ros2 bag play`, RViz (through play) and Foxglove open it. Messages
//! are CDR, little-endian, after the 4-byte encapsulation header `00 01 00 00`. Log and publish
//! times are the world time in nanoseconds; headers are stamped with it, frame `map`.
//!
//! | what | type |
//! | --- | --- |
//! | each A_E^i, A_E, cost, gain | `nav_msgs/msg/OccupancyGrid`: round(100·value), −1 where unknown or NaN |
//! | β | `geometry_msgs/msg/PoseStamped` |
//! | the path | `nav_msgs/msg/Path` |
//!
//! The file is written to a temporary name and renamed by [`Bag::finish`]: a bag that was not
//! finished never replaces the user's file. Chunks are not compressed (`mcap compress` can do it
//! afterwards).

use super::FormatError;
use crate::geom::Pose2;
use crate::space::GridSpace;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use super::msg;

const SEP: &str = "================================================================================\n";
const TIME: &str = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const HEADER: &str = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const POSE: &str = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n";
const POINT: &str = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str =
    "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";

/// The `ros2msg` schema text of a type: its own fields, then every type it uses.
fn schema(fields: &str, deps: &[&str]) -> String {
    let mut s = fields.to_string();
    for d in deps {
        s.push_str(SEP);
        s.push_str(d);
    }
    s
}

/// A bag being written.
pub struct Bag {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<mcap::Writer<std::io::BufWriter<std::fs::File>>>,
    schemas: BTreeMap<&'static str, u16>,
    channels: BTreeMap<String, (u16, u32)>,
}

fn io(path: &Path, e: impl std::fmt::Display) -> FormatError {
    FormatError::new(path.display().to_string(), e.to_string())
}

/// A ROS topic name from free text: letters, digits and `_`, not starting with a digit.
pub fn topic_part(s: &str) -> String {
    let mut t: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect();
    if t.is_empty() || t.starts_with(|c: char| c.is_ascii_digit()) {
        t.insert(0, '_');
    }
    t
}

impl Bag {
    /// Starts a bag at `path` (written under a temporary name until [`Bag::finish`]).
    pub fn create(path: &Path) -> Result<Self, FormatError> {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "bag".into());
        super::sweep_stale_temporaries(dir, &name);
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let file = std::fs::File::create(&tmp).map_err(|e| io(path, format!("cannot create: {e}")))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(concat!("stam ", env!("CARGO_PKG_VERSION")))
            .compression(None)
            .create(std::io::BufWriter::new(file))
            .map_err(|e| io(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(writer),
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
        })
    }

    fn channel(
        &mut self,
        topic: &str,
        type_name: &'static str,
        text: fn() -> String,
    ) -> Result<(u16, u32), FormatError> {
        if let Some(&(id, seq)) = self.channels.get(topic) {
            self.channels.insert(topic.to_string(), (id, seq + 1));
            return Ok((id, seq + 1));
        }
        let path = self.path.clone();
        let w = self.writer.as_mut().ok_or_else(|| io(&path, "the bag is finished"))?;
        let schema_id = match self.schemas.get(type_name) {
            Some(&id) => id,
            None => {
                let id = w.add_schema(type_name, "ros2msg", text().as_bytes()).map_err(|e| io(&path, e))?;
                self.schemas.insert(type_name, id);
                id
            }
        };
        let id = w.add_channel(schema_id, topic, "cdr", &BTreeMap::new()).map_err(|e| io(&path, e))?;
        self.channels.insert(topic.to_string(), (id, 0));
        Ok((id, 0))
    }

    fn write<T: Serialize>(
        &mut self,
        topic: &str,
        ty: &'static str,
        text: fn() -> String,
        t: f64,
        m: &T,
    ) -> Result<(), FormatError> {
        let (channel_id, sequence) = self.channel(topic, ty, text)?;
        let data = msg::to_cdr(m).map_err(|e| io(&self.path, e))?;
        let ns = msg::nanoseconds(t);
        let header = mcap::records::MessageHeader { channel_id, sequence, log_time: ns, publish_time: ns };
        let path = self.path.clone();
        let w = self.writer.as_mut().ok_or_else(|| io(&path, "the bag is finished"))?;
        w.write_to_known_channel(&header, &data).map_err(|e| io(&path, e))
    }

    /// Writes `values` (one per cell, in [0, 1]; NaN unknown) over `grid` as an OccupancyGrid.
    pub fn grid(&mut self, topic: &str, t: f64, grid: &GridSpace, values: &[f32]) -> Result<(), FormatError> {
        let m = msg::occupancy_grid(grid, values, t, "map");
        fn text() -> String {
            schema(
                "std_msgs/Header header\nMapMetaData info\nint8[] data\n",
                &[
                    HEADER,
                    TIME,
                    "MSG: nav_msgs/MapMetaData\nbuiltin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
                    POSE,
                    POINT,
                    QUATERNION,
                ],
            )
        }
        self.write(topic, "nav_msgs/msg/OccupancyGrid", text, t, &m)
    }

    /// Writes a pose as a PoseStamped.
    pub fn pose(&mut self, topic: &str, t: f64, p: Pose2) -> Result<(), FormatError> {
        let m = msg::pose_stamped(p, t, "map");
        self.write(topic, "geometry_msgs/msg/PoseStamped", pose_stamped_text, t, &m)
    }

    /// Writes a path (poses along it) as a Path.
    pub fn path(&mut self, topic: &str, t: f64, poses: &[Pose2]) -> Result<(), FormatError> {
        let m = msg::path(poses, t, "map");
        fn text() -> String {
            let ps = format!(
                "MSG: geometry_msgs/PoseStamped\n{}",
                pose_stamped_text().split(SEP).next().unwrap_or_default()
            );
            schema(
                "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
                &[HEADER, TIME, &ps, POSE, POINT, QUATERNION],
            )
        }
        self.write(topic, "nav_msgs/msg/Path", text, t, &m)
    }

    /// Finishes the file (its summary and index) and moves it to its name.
    pub fn finish(mut self) -> Result<(), FormatError> {
        let path = self.path.clone();
        let mut w = self.writer.take().ok_or_else(|| io(&path, "the bag is finished"))?;
        w.finish().map_err(|e| io(&path, e))?;
        let file = w.into_inner().into_inner().map_err(|e| io(&path, e.error()))?;
        file.sync_all().map_err(|e| io(&path, e))?;
        std::fs::rename(&self.tmp, &path).map_err(|e| io(&path, format!("cannot write: {e}")))
    }
}

fn pose_stamped_text() -> String {
    schema("std_msgs/Header header\nPose pose\n", &[HEADER, TIME, POSE, POINT, QUATERNION])
}

impl Drop for Bag {
    /// An unfinished bag leaves no file behind.
    fn drop(&mut self) {
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Reads back every OccupancyGrid of topic `topic` in a bag (for tests and checks).
pub fn read_grids(bytes: &[u8], topic: &str) -> Result<Vec<msg::OccupancyGrid>, String> {
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(bytes).map_err(|e| e.to_string())? {
        let m = m.map_err(|e| e.to_string())?;
        if m.channel.topic != topic {
            continue;
        }
        out.push(msg::from_cdr::<msg::OccupancyGrid>(&m.data).map_err(|e| format!("{topic}: {e}"))?);
    }
    Ok(out)
}
