//! The error type of the annealer and the polish.

use thiserror::Error;

/// Result alias of this crate.
pub type Result<T, E = AnnealError> = std::result::Result<T, E>;

/// What can go wrong when setting up or running an optimisation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnnealError {
    /// A setting outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting, as named in [`crate::AnnealParams`] or [`crate::NelderMeadParams`].
        name: &'static str,
        /// The rejected value, printed.
        value: String,
        /// The valid range.
        reason: String,
    },

    /// Bounds that do not describe a box.
    #[error("invalid bounds of coordinate {coordinate}: [{lower}, {upper}] ({reason})")]
    InvalidBounds {
        /// Index (0-based) of the coordinate.
        coordinate: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
        /// What is wrong.
        reason: &'static str,
    },

    /// Two vectors that must have one entry per coordinate do not.
    #[error("{what} has {found} entries, the problem has {expected} coordinates")]
    DimensionMismatch {
        /// The vector (e.g. "starting point").
        what: &'static str,
        /// The number of coordinates of the bounds.
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// A starting point outside the bounds (Goffe's IER = 3).
    #[error(
        "starting point coordinate {coordinate} = {value} is outside its bounds [{lower}, {upper}]"
    )]
    StartOutOfBounds {
        /// Index (0-based) of the coordinate.
        coordinate: usize,
        /// Its value.
        value: f64,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },

    /// The objective returned NaN or an infinity.
    #[error(
        "the objective returned {value} at evaluation {evaluation}{}",
        changed.map(|c| format!(" (after a move of coordinate {c})")).unwrap_or_default()
    )]
    NonFiniteObjective {
        /// The value returned.
        value: f64,
        /// Number (1-based) of the evaluation.
        evaluation: u64,
        /// The coordinate the move changed, if it was a single-coordinate move.
        changed: Option<usize>,
    },

    /// A saved optimiser state that is not self-consistent.
    #[error("invalid saved annealer state: {0}")]
    InvalidState(String),
}

impl AnnealError {
    pub(crate) fn setting(
        name: &'static str,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        AnnealError::InvalidSetting {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
