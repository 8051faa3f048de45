//! Learning signatures θ from demonstrations (paper, section 5.1).
//!
//! θ = ⟨π_i, μ_i, Σ_i⟩ of a Gaussian mixture fitted by EM ([`Gmm::fit`]), initialised by k-means
//! ([`kmeans`]), over candidates of 1 to 8 components chosen by BIC ([`select_by_bic`]); the
//! distribution of good follower poses given the target's pose comes from Gaussian Mixture
//! Regression ([`Gmm::condition`]). The conventions are scikit-learn's `GaussianMixture`
//! (full covariances, `reg_covar`, `tol` on the mean log-likelihood per sample, `n_init`
//! restarts, its BIC and free-parameter count) and gmr's conditioning, and the tests hold the
//! results to theirs.
//!
//! | file | what |
//! | --- | --- |
//! | `gmm.rs` | the mixture, EM, scoring, BIC / AIC, sampling |
//! | `kmeans.rs` | k-means++ seeding and Lloyd iterations |
//! | `bic.rs` | fitting k = 1..k_max with restarts, in parallel, and choosing k |
//! | `gmr.rs` | conditioning a joint mixture on some of its dimensions |
//! | `grid.rs` | a 2-D mixture's density over a regular grid, fast |
//! | `pose.rs` | demonstrations as features: the target's frame or the paper's absolute poses |
//! | `context.rs` | features of the situation a signature may condition on: speed, clearance, width |
//! | `csv.rs` | reading demonstration CSV files |
//! | `vexp.rs` | the E-step's `exp`, vectorised and the same bits on every CPU |

mod bic;
mod columns;
mod context;
mod csv;
mod gmm;
mod gmr;
mod grid;
pub mod kmeans;
mod pose;
mod vexp;

pub use bic::{Candidate, Selection, select_by_bic};
pub use context::{
    CLEARANCE_REACH, ContextFeature, WIDTH_REACH, check_variance, constant_feature, context_values,
};
pub use csv::{Table, read_csv, read_csv_str};
pub use gmm::{FitOptions, FitReport, Gmm, GmmParams, Init};
pub use grid::GridSpec;
pub use pose::{DEMO_COLUMNS, Frame, PoseFeatures, demo_context_features, demo_features, feature_names};

/// Errors of the learning side.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    /// Fewer samples than components.
    #[error("{n} samples are too few for {k} components (need n ≥ k)")]
    TooFewSamples {
        /// Samples.
        n: usize,
        /// Components.
        k: usize,
    },
    /// A NaN or infinite value in the data.
    #[error("sample {row}, dimension {col} is {value}: data must be finite")]
    NotFinite {
        /// 0-based sample.
        row: usize,
        /// 0-based dimension.
        col: usize,
        /// The value.
        value: f64,
    },
    /// Data whose length is not a multiple of its dimension, or of dimension 0.
    #[error("data of {len} values cannot be split into samples of dimension {d}")]
    BadShape {
        /// Values.
        len: usize,
        /// Dimension.
        d: usize,
    },
    /// A covariance that is not positive definite.
    #[error(
        "covariance of component {component} is not positive definite (reg_covar = {reg_covar}); \
         increase reg_covar, or use fewer components"
    )]
    NotPositiveDefinite {
        /// The component.
        component: usize,
        /// The regularisation in use.
        reg_covar: f64,
    },
    /// A parameter outside its range.
    #[error("{what} must be {expected}, got {value}")]
    BadParameter {
        /// Which parameter.
        what: String,
        /// Its range.
        expected: &'static str,
        /// The value.
        value: f64,
    },
    /// A model whose parts do not fit together.
    #[error("invalid mixture: {0}")]
    BadModel(String),
    /// A context feature that cannot be used: an unknown or repeated name, or a feature that is
    /// constant in the training data.
    #[error("{0}")]
    BadFeature(String),
    /// A file that could not be read.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// What failed.
        message: String,
    },
    /// A CSV file with a problem at a place.
    #[error("{file}:{line}:{column}: {message}")]
    Csv {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (field number).
        column: usize,
        /// What was expected.
        message: String,
    },
}
