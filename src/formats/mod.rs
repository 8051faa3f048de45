//! Reading and writing the file formats robotics tools already use.
//!
//! | file | format |
//! | --- | --- |
//! | `rosmap.rs` | ROS `map_server` / nav2 `map_io` maps: a YAML beside a PGM image; export of any map as one |
//! | `urdf.rs` | a robot's footprint radii from its URDF collision geometry |
//! | `yaml.rs` | YAML parsing with file:line:column errors |

pub mod rosmap;
pub mod urdf;
mod yaml;

pub use yaml::{FormatError, from_yaml};
