//! Reproducible experiments of the paper.
//!
//! | file | what |
//! | --- | --- |
//! | `following.rs` | section 5: learning the following affordance from 1..n expert demonstrations, the error of the chosen pose against the expert over repeated random splits |
//! | `seeds.rs` | the experiment over several seeds: how often the error falls with more demonstrations |
//! | `stats.rs` | means and standard deviations, seeds derived from one seed |
//!
//! `stam experiment following` runs it from the command line and draws its figures; the
//! results and how they compare with the paper are in `docs/experiments.md`.

mod following;
mod seeds;
mod stats;

pub use following::{
    ByDemos, FollowingSetup, FollowingWorld, Method, MethodResult, Report, record_demonstrations,
    run_following,
};
pub use seeds::{SeedSummary, summarise_seeds};
pub use stats::{mean_std, sub_seed};
