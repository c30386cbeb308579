//! The error type of `impulso-model`: every error names what it is about (the subject field,
//! the MTU, the DOF, the frame), and errors of the stages below keep their own description.

use thiserror::Error;

/// Result alias of `impulso-model`.
pub type Result<T, E = ModelError> = std::result::Result<T, E>;

/// What can go wrong building a subject, preparing a trial or running the model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// A subject field with an invalid value (MTU parameters, DOF lists, groups, …).
    #[error("{context}: {reason}")]
    Invalid {
        /// Where: `MTU 'soleus_r', field 'dofs'`, `strength group 'biarticular calf'`, …
        context: String,
        /// What is wrong and what is expected.
        reason: String,
    },

    /// A subject file that is not valid JSON or misses a field; `context` says where.
    #[error("{context}: {cause}")]
    Json {
        /// `subject file`, `MTU 'soleus_r'`, `EMG mapping`, …
        context: String,
        /// The JSON error (with its line and column; shown in the message, so not also
        /// chained as a source, which would print the location twice).
        cause: serde_json::Error,
    },

    /// Inputs that do not fit the model or the trial (lengths, columns, rates).
    #[error("{what}: {reason}")]
    Input {
        /// Which input.
        what: String,
        /// Why it does not fit.
        reason: String,
    },

    /// A slice of the wrong length.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was being compared.
        what: String,
        /// The length required.
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// From `impulso-core` (time series, stances, metrics).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),

    /// From `impulso-activation` (activation parameters, delay, excitations).
    #[error(transparent)]
    Activation(#[from] impulso_activation::ActivationError),

    /// From `impulso-hill` (MTU parameters, curves, frames).
    #[error(transparent)]
    Hill(#[from] impulso_hill::HillError),

    /// From `impulso-kinematics` (splines, poses).
    #[error(transparent)]
    Kinematics(#[from] impulso_kinematics::KinematicsError),

    /// From `impulso-primitives` (primitive sets, XP mappings, stance phases).
    #[error(transparent)]
    Primitives(#[from] impulso_primitives::PrimitivesError),

    /// From `impulso-osim` (the `.osim` model and its paths; the `osim` feature).
    #[cfg(feature = "osim")]
    #[error(transparent)]
    Osim(#[from] impulso_osim::OsimError),
}

impl ModelError {
    /// An [`ModelError::Invalid`] error.
    pub fn invalid(context: impl Into<String>, reason: impl Into<String>) -> Self {
        ModelError::Invalid {
            context: context.into(),
            reason: reason.into(),
        }
    }

    /// An [`ModelError::Input`] error.
    pub fn input(what: impl Into<String>, reason: impl Into<String>) -> Self {
        ModelError::Input {
            what: what.into(),
            reason: reason.into(),
        }
    }

    /// A [`ModelError::Json`] error.
    pub fn json(context: impl Into<String>, source: serde_json::Error) -> Self {
        ModelError::Json {
            context: context.into(),
            cause: source,
        }
    }
}

/// Checks that `found` equals `expected`, naming `what`.
pub(crate) fn check_len(what: &str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(ModelError::LengthMismatch {
            what: what.into(),
            expected,
            found,
        })
    }
}
