//! Integration tests, compiled as one binary. Tests that read `../shared/data` are
//! `#[ignore]`d (a fresh clone has no such folder); `.ci/run` runs them with `--ignored`.

mod architecture;
mod cli;
mod doors;
mod equivalence;
mod experiment;
mod fuzz;
mod learn_reference;
mod movingai;
mod rooms;
#[cfg(feature = "ros2")]
mod ros2;
mod rosmaps;
mod scenes;
mod shared_worlds;
mod tasks;
mod team;
mod temporal;
mod urdf_corpus;
mod worlds;

use std::path::PathBuf;

/// The shared data folder: `$STAM_SHARED_DATA`, else `../shared/data` beside the crate.
pub fn shared_data() -> PathBuf {
    std::env::var_os("STAM_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
}

/// The shared reference folder (scikit-learn and gmr results): `$STAM_SHARED_REFERENCE`, else
/// `reference` beside the shared data folder.
pub fn shared_reference() -> PathBuf {
    std::env::var_os("STAM_SHARED_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| shared_data().join("../reference"))
}
