//! Reading and writing the file formats robotics tools already use.
//!
//! | file | format |
//! | --- | --- |
//! | `geojson.rs` | nav2 route-server graphs (GeoJSON) as topological spaces |
//! | `rosmap.rs` | ROS `map_server` / nav2 `map_io` maps: a YAML beside a PGM image; export of any map as one |
//! | `tmap.rs` | LCAS topological maps (tmap2 YAML) as topological spaces |
//! | `urdf.rs` | a robot's footprint radii from its URDF collision geometry |
//! | `yaml.rs` | YAML parsing with file:line:column errors |

pub mod geojson;
pub mod rosmap;
pub mod tmap;
pub mod urdf;
mod yaml;

pub use yaml::{FormatError, from_yaml};
