//! Temporal models: *when* a state holds, learned from long-term observations.
//!
//! The paper's STA functions take the time t through s_E(t); the models here make an affordance
//! depend on t itself, A_E^i(t), through what was observed before: a door open on weekday
//! mornings, a kitchen busy at lunch. The model is FreMEn (Frequency Map Enhancement, Krajník
//! et al., IEEE T-RO 2017), the standard of long-term robot autonomy (STRANDS, L-CAS):
//!
//! - the probability of a binary state is p(t) = p0 + Σ_{j ≤ m} 2·A_j·cos(ω_j t − φ_j), its mean
//!   plus its m strongest periodic components, clamped to [0.01, 0.99];
//! - the candidate periods are a harmonic grid P_k = T/k, k = 1..K (T = 7 days, K = 84 by
//!   default: a week down to two hours) and each component is the Fourier coefficient
//!   X_k = Σ (s − p0)·e^{iω_k t}, A_k = |X_k| / N, φ_k = arg X_k.
//!
//! | file | what |
//! | --- | --- |
//! | `fremen.rs` | [`Fremen`]: the incremental sums, the spectrum, p(t) |
//! | `baseline.rs` | [`DailyHistogram`]: the 24-bin baseline (the static mean is p0) |
//! | `model.rs` | [`TemporalModel`]: FreMEn and its baselines, the order chosen on a validation tail; [`ModelSet`], the model file |
//! | `observe.rs` | observation files: `t state`, `t,state`, `t,area,state`, location-per-minute files |
//! | `metrics.rs` | mean squared error and ROC AUC |
//! | `evaluate.rs` | [`evaluate`]: a model and its baselines scored on held-out sets |
//!
//! The models serve the [`Temporal`](crate::affordance::Temporal) signature (one model per
//! room, place or label) and the traversability of topological edges
//! ([`TopoSpace::apply_edge_models`](crate::space::TopoSpace::apply_edge_models)).
//! `docs/temporal.md` reproduces the door benchmark.

/// Largest |time| of a keyframe, a task window, a CSV track row or a model's epoch, seconds
/// (about 31 700 years): beyond it, times lose the millisecond in an f64 and spans overflow
/// tick counts.
pub const MAX_TIME: f64 = 1e12;

mod baseline;
mod evaluate;
mod fremen;
mod metrics;
mod model;
mod observe;

pub use baseline::DailyHistogram;
pub use evaluate::{Evaluation, HeldOut, OrderScores, SetScores, evaluate};
pub use fremen::{Component, Fremen, P_MAX, P_MIN, PeriodGrid, Predictor};
pub use metrics::{Scores, auc, mse};
pub use model::{
    MAX_AUTO_ORDER, MODELS_VERSION, ModelSet, Order, OrderSelection, TemporalModel, VALIDATION_TAIL,
};
pub use observe::{SINGLE_AREA, parse_observations, read_column, read_locations, read_observations};

/// Errors of temporal models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TemporalError {
    /// A parameter or an observation outside its range.
    #[error("{0}")]
    Parameter(String),
    /// A file that cannot be read, written or parsed; it names the place.
    #[error(transparent)]
    File(#[from] crate::formats::FormatError),
}
