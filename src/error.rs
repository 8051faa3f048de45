//! The crate's error type: one variant per area, each carrying its own typed error.

use crate::affordance::AffordanceError;
use crate::compose::ComposeError;
use crate::costmap::InflationError;
use crate::formats::FormatError;
use crate::gain::GainError;
use crate::learn::LearnError;
use crate::movingai::MovingAiError;
use crate::plan::PlanError;
use crate::select::SelectParamError;
use crate::space::SpaceError;
use crate::state::StateError;

/// Any error of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Building a space.
    #[error(transparent)]
    Space(#[from] SpaceError),
    /// The world state.
    #[error(transparent)]
    State(#[from] StateError),
    /// An affordance or its signature.
    #[error(transparent)]
    Affordance(#[from] AffordanceError),
    /// φ.
    #[error(transparent)]
    Compose(#[from] ComposeError),
    /// The gain map.
    #[error(transparent)]
    Gain(#[from] GainError),
    /// Inflation parameters.
    #[error(transparent)]
    Inflation(#[from] InflationError),
    /// Selection parameters.
    #[error(transparent)]
    Select(#[from] SelectParamError),
    /// The planner.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// Learning a signature.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// A file of a known format (ROS map, YAML).
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A MovingAI file.
    #[error(transparent)]
    MovingAi(#[from] MovingAiError),
    /// Any other parameter out of range.
    #[error("{0}")]
    Parameter(String),
}
