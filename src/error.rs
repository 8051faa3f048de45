//! The crate's error type: one variant per area, each carrying its own typed error.

use crate::affordance::AffordanceError;
use crate::compose::ComposeError;
use crate::formats::FormatError;
use crate::gain::GainError;
use crate::learn::LearnError;
use crate::movingai::MovingAiError;
use crate::plan::PlanError;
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
    /// A numeric parameter of inflation, selection or the simulator.
    #[error(transparent)]
    Param(#[from] ParamError),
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
    /// A timeline: its tracks, task windows, or the state at some time.
    #[error(transparent)]
    Timeline(#[from] crate::timeline::TimelineError),
    /// The ticks of a run.
    #[error(transparent)]
    Schedule(#[from] crate::live::ScheduleError),
    /// Any other parameter out of range.
    #[error("{0}")]
    Parameter(String),
}

/// A numeric parameter out of its range: which group (`of`: "inflation", "selection",
/// "simulation"), which parameter, its range and the value given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{of} parameter {what} must be {expected}, got {value}")]
pub struct ParamError {
    /// The group of parameters.
    pub of: &'static str,
    /// Which parameter.
    pub what: &'static str,
    /// Its range.
    pub expected: &'static str,
    /// The value given.
    pub value: f64,
}

impl ParamError {
    /// `Ok` when `ok`, else the error for `what` of group `of`.
    pub fn check(
        of: &'static str,
        what: &'static str,
        ok: bool,
        expected: &'static str,
        value: f64,
    ) -> Result<(), Self> {
        if ok { Ok(()) } else { Err(Self { of, what, expected, value }) }
    }
}
