//! Reading and writing the file formats robotics tools already use.
//!
//! | file | format |
//! | --- | --- |
//! | `geojson.rs` | nav2 route-server graphs (GeoJSON) as topological spaces |
//! | `bag.rs` | MCAP bags as rosbag2 writes them: a sink of the topic tree |
//! | `msg.rs` | the ROS 2 messages of bags and of the live node (CDR serde structs) |
//! | `occupancy.rs` | a grid from `nav_msgs/OccupancyGrid` values |
//! | `people.rs` | people from `people_msgs/People`, in the global frame |
//! | `labels.rs` | label images: a 16-bit grey PNG of region ids (room segmentation) |
//! | `rosmap.rs` | ROS `map_server` / nav2 `map_io` maps: a YAML beside a PGM image; export of any map as one |
//! | `tf.rs` | a planar TF buffer (`/tf`, `/tf_static`) |
//! | `tmap.rs` | LCAS topological maps (tmap2 YAML) as topological spaces |
//! | `topics.rs` | the `/stam` topic tree that bags and the node write |
//! | `urdf.rs` | a robot's footprint radii from its URDF collision geometry |
//! | `yaml.rs` | YAML parsing with file:line:column errors |
//!
//! [`write_atomically`] serves every file stam writes: a temporary file, then a rename.

pub mod bag;
pub mod geojson;
pub mod labels;
pub mod msg;
pub mod occupancy;
pub mod people;
pub mod rosmap;
pub mod tf;
pub mod tmap;
pub mod topics;
pub mod urdf;
pub mod urdf_model;
mod yaml;

pub use yaml::{FormatError, from_yaml};

/// Removes the temporaries `.<name>.<pid>.tmp` beside `name` that a writer killed before its
/// rename left behind: those whose process is gone (on Linux, no `/proc/<pid>`; elsewhere none
/// is removed). Called before writing `name` again.
pub fn sweep_stale_temporaries(dir: &std::path::Path, name: &str) {
    if !cfg!(target_os = "linux") {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!(".{name}.");
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) =
            file.to_str().and_then(|f| f.strip_prefix(&prefix)).and_then(|r| r.strip_suffix(".tmp"))
        else {
            continue;
        };
        let alive = pid.parse::<u32>().is_ok_and(|p| std::path::Path::new(&format!("/proc/{p}")).exists());
        if pid.parse::<u32>().is_ok() && !alive {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Reads a text file (a world, a map YAML, a URDF, a CSV …) as `what`, with errors that say
/// where: a file that cannot be read; an image given where text belongs (and what to give
/// instead); bytes that are not UTF-8, at their line and column.
pub fn read_text(path: &std::path::Path, what: &str) -> Result<String, FormatError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| FormatError::new(&file, format!("cannot read: {e}")))?;
    let image = [
        (&b"\x89PNG"[..], "a PNG image"),
        (b"P5", "a PGM image"),
        (b"P2", "a PGM image"),
        (b"BM", "a BMP image"),
        (b"\xFF\xD8\xFF", "a JPEG image"),
    ]
    .into_iter()
    .find(|(magic, _)| bytes.starts_with(magic));
    if let Some((_, kind)) = image {
        return Err(FormatError::new(
            &file,
            format!(
                "this is {kind}, not {what}: give the map_server YAML that names it, or (`stam map`) the image with --resolution"
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = String::from_utf8_lossy(&good[start..]).chars().count() + 1;
        FormatError {
            file: file.clone(),
            line,
            column,
            message: format!("{what} must be UTF-8 text: a byte here is not"),
        }
    })
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so the
/// file is either the old one or the whole new one, never half-written.
pub fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    sweep_stale_temporaries(dir, &name);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_files_say_where_they_are_not_text() {
        let dir = std::env::temp_dir().join(format!("stam-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let img = dir.join("map.yaml");
        std::fs::write(&img, b"\x89PNG\r\n\x1a\n....").unwrap();
        let e = read_text(&img, "a map_server YAML").unwrap_err();
        assert!(e.to_string().contains("this is a PNG image, not a map_server YAML"), "{e}");
        assert!(e.to_string().contains("--resolution"), "{e}");
        let bad = dir.join("w.ron");
        std::fs::write(&bad, b"World(\n  name: \"a\xffb\",\n)").unwrap();
        let e = read_text(&bad, "a world file (RON)").unwrap_err();
        assert_eq!((e.line, e.column), (2, 11), "{e}");
        assert!(e.message.contains("must be UTF-8"), "{e}");
        // A temporary of a writer that died (pid 1 is alive; a pid beyond pid_max is not).
        std::fs::write(dir.join(".out.bin.4294967.tmp"), b"half").unwrap();
        std::fs::write(dir.join(".out.bin.1.tmp"), b"live").unwrap();
        write_atomically(&dir.join("out.bin"), b"whole").unwrap();
        assert!(!dir.join(".out.bin.4294967.tmp").exists(), "the dead writer's temporary stays");
        assert!(dir.join(".out.bin.1.tmp").exists(), "a live writer's temporary was removed");
        std::fs::write(&bad, "World(name: \"é\")").unwrap();
        assert_eq!(read_text(&bad, "a world").unwrap(), "World(name: \"é\")");
        std::fs::remove_dir_all(&dir).ok();
    }
}
