//! Reading and writing the file formats robotics tools already use.
//!
//! | file | format |
//! | --- | --- |
//! | `geojson.rs` | nav2 route-server graphs (GeoJSON) as topological spaces |
//! | `msg.rs` | the ROS 2 messages of bags and of the live node (CDR serde structs) |
//! | `labels.rs` | label images: a 16-bit grey PNG of region ids (room segmentation) |
//! | `rosmap.rs` | ROS `map_server` / nav2 `map_io` maps: a YAML beside a PGM image; export of any map as one |
//! | `tmap.rs` | LCAS topological maps (tmap2 YAML) as topological spaces |
//! | `urdf.rs` | a robot's footprint radii from its URDF collision geometry |
//! | `yaml.rs` | YAML parsing with file:line:column errors |
//!
//! [`write_atomically`] serves every file stam writes: a temporary file, then a rename.

pub mod bag;
pub mod geojson;
pub mod labels;
pub mod msg;
pub mod rosmap;
pub mod tmap;
pub mod urdf;
mod yaml;

pub use yaml::{FormatError, from_yaml};

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so the
/// file is either the old one or the whole new one, never half-written.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
