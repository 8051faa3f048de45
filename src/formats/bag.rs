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
//! | β, the robot | `geometry_msgs/msg/PoseStamped` |
//! | the path | `nav_msgs/msg/Path` |
//! | the keepout filter's info | `nav2_msgs/msg/CostmapFilterInfo` |
//!
//! What is written, under which topic and when, is the topic tree's ([`super::topics`]): the
//! bag is one of its sinks, as the ROS 2 node's publishers are.
//!
//! The file is written to a temporary name and renamed by [`Bag::finish`]: a bag that was not
//! finished never replaces the user's file. Chunks are not compressed (`mcap compress` can do it
//! afterwards).

use super::FormatError;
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
        stamp: &msg::Time,
        m: &T,
    ) -> Result<(), FormatError> {
        let (channel_id, sequence) = self.channel(topic, ty, text)?;
        let data = msg::to_cdr(m).map_err(|e| io(&self.path, e))?;
        let ns = stamp_ns(stamp);
        let header = mcap::records::MessageHeader { channel_id, sequence, log_time: ns, publish_time: ns };
        let path = self.path.clone();
        let w = self.writer.as_mut().ok_or_else(|| io(&path, "the bag is finished"))?;
        w.write_to_known_channel(&header, &data).map_err(|e| io(&path, e))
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

/// A message's stamp as the bag's log and publish time, nanoseconds (0 before the epoch).
fn stamp_ns(t: &msg::Time) -> u64 {
    if t.sec < 0 { 0 } else { t.sec as u64 * 1_000_000_000 + t.nanosec as u64 }
}

fn grid_text() -> String {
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

fn path_text() -> String {
    let ps = format!(
        "MSG: geometry_msgs/PoseStamped\n{}",
        pose_stamped_text().split(SEP).next().unwrap_or_default()
    );
    schema(
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
        &[HEADER, TIME, &ps, POSE, POINT, QUATERNION],
    )
}

fn filter_info_text() -> String {
    schema(
        "std_msgs/Header header\nuint8 type\nstring filter_mask_topic\nfloat32 base\nfloat32 multiplier\n",
        &[HEADER, TIME],
    )
}

/// The bag takes the topic tree ([`super::topics::TopicTree`]) as the node's publishers do,
/// each message logged at its header's stamp.
impl super::topics::Sink for Bag {
    type Error = FormatError;
    fn grid(&mut self, topic: &str, m: msg::OccupancyGrid) -> Result<(), FormatError> {
        self.write(topic, "nav_msgs/msg/OccupancyGrid", grid_text, &m.header.stamp, &m)
    }
    fn pose(&mut self, topic: &str, m: msg::PoseStamped) -> Result<(), FormatError> {
        self.write(topic, "geometry_msgs/msg/PoseStamped", pose_stamped_text, &m.header.stamp, &m)
    }
    fn path(&mut self, topic: &str, m: msg::Path) -> Result<(), FormatError> {
        self.write(topic, "nav_msgs/msg/Path", path_text, &m.header.stamp, &m)
    }
    fn filter_info(&mut self, topic: &str, m: msg::CostmapFilterInfo) -> Result<(), FormatError> {
        self.write(topic, "nav2_msgs/msg/CostmapFilterInfo", filter_info_text, &m.header.stamp, &m)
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

/// Every topic of a bag with its type and how many messages it holds, in the order the
/// messages come (for tests and checks).
pub fn topics(bytes: &[u8]) -> Result<Vec<(String, String, usize)>, String> {
    let mut out: Vec<(String, String, usize)> = Vec::new();
    for m in mcap::MessageStream::new(bytes).map_err(|e| e.to_string())? {
        let m = m.map_err(|e| e.to_string())?;
        match out.iter_mut().find(|(t, ..)| *t == m.channel.topic) {
            Some(e) => e.2 += 1,
            None => {
                let ty = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
                out.push((m.channel.topic.clone(), ty, 1));
            }
        }
    }
    Ok(out)
}
