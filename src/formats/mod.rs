//! Reading and writing the file formats robotics tools already use.
//!
//! | file | format |
//! | --- | --- |
//! | `rosmap.rs` | ROS `map_server` / nav2 `map_io` maps: a YAML beside a PGM image; export of any map as one |
//! | `yaml.rs` | YAML parsing with file:line:column errors |

pub mod rosmap;
mod yaml;

pub use yaml::{FormatError, from_yaml};
