//! The error type of the calibration stage.

use thiserror::Error;

/// Result alias of this crate.
pub type Result<T, E = CalibrationError> = std::result::Result<T, E>;

/// What can go wrong when setting up or running a calibration.
#[derive(Debug, Error)]
pub enum CalibrationError {
    /// A problem found by a core type (a constant curve, a non-finite sample, …).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),

    /// A problem found by the optimiser (its settings, bounds, a saved state).
    #[error(transparent)]
    Anneal(#[from] impulso_anneal::AnnealError),

    /// A problem found by the model (an invalid parameter, a trial it cannot run, …).
    #[error(transparent)]
    Model(#[from] impulso_model::ModelError),

    /// A setting outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting, as named in the settings types.
        name: &'static str,
        /// The rejected value, printed.
        value: String,
        /// The valid range.
        reason: String,
    },

    /// An entry of a parameter set that cannot be applied to the subject.
    #[error("parameter set entry {entry} ({quantity}): {reason}")]
    InvalidParameter {
        /// Index (0-based) of the entry in the parameter set.
        entry: usize,
        /// The quantity it calibrates.
        quantity: &'static str,
        /// What is wrong.
        reason: String,
    },

    /// Two entries of a parameter set that both set one quantity of one MTU.
    #[error(
        "{quantity} of MTU '{mtu}' is set by two entries of the parameter set ({first} and {second})"
    )]
    Conflict {
        /// The quantity.
        quantity: &'static str,
        /// The MTU.
        mtu: String,
        /// The first entry (0-based).
        first: usize,
        /// The second entry (0-based).
        second: usize,
    },

    /// An MTU name the subject does not have.
    #[error("MTU '{mtu}' named in {what} is not in the subject (it has: {available})")]
    UnknownMtu {
        /// The name looked up.
        mtu: String,
        /// Where it was named.
        what: String,
        /// The names the subject has.
        available: String,
    },

    /// A DOF name the subject or a trial does not have.
    #[error("DOF '{dof}' is not in {what} (it has: {available})")]
    UnknownDof {
        /// The name looked up.
        dof: String,
        /// Where it was looked for.
        what: String,
        /// The names there.
        available: String,
    },

    /// A calibration trial that cannot be scored.
    #[error("calibration trial '{trial}': {reason}")]
    InvalidTrial {
        /// The trial's name.
        trial: String,
        /// What is wrong.
        reason: String,
    },

    /// Nothing to calibrate: the parameter set resolves to no coordinate.
    #[error("the parameter set calibrates nothing on DOFs {dofs}: no MTU spans them")]
    NothingToCalibrate {
        /// The DOFs asked for.
        dofs: String,
    },

    /// A corner of the search box where the subject is implausible
    /// ([`crate::Layout::check_plausible`]).
    #[error(
        "the {corner} bounds of the parameter set reach implausible values: narrow them \
         (docs/calibration.md): {reason}"
    )]
    ImplausibleBounds {
        /// `lower` or `upper`.
        corner: &'static str,
        /// The first implausible parameter, with its MTU.
        reason: String,
    },

    /// A checkpoint made for another calibration problem.
    #[error("checkpoint refused: {reason}")]
    CheckpointMismatch {
        /// What differs.
        reason: String,
    },
}

impl CalibrationError {
    pub(crate) fn setting(
        name: &'static str,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        CalibrationError::InvalidSetting {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
