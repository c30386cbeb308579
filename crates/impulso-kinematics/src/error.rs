//! The error type of the kinematics stage.

use thiserror::Error;

/// Result alias of this crate.
pub type Result<T, E = KinematicsError> = std::result::Result<T, E>;

/// The error a [`crate::LengthSampler`] may return, boxed.
pub type SamplerError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// What can go wrong while fitting, loading or evaluating musculotendon kinematics.
#[derive(Debug, Error)]
pub enum KinematicsError {
    /// A setting or a spline parameter outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// What it is, with its context (e.g. "intervals of DOF 'knee_angle_r'").
        name: String,
        /// The rejected value, printed.
        value: String,
        /// Why, including the valid range.
        reason: String,
    },

    /// A NaN or an infinity in an input or an output.
    #[error("non-finite value ({value}) in {what}")]
    NonFinite {
        /// Where (e.g. "pose, DOF 'knee_angle_r'", "MTU 'soleus_r' length at frame 12").
        what: String,
        /// The value.
        value: f64,
    },

    /// Two things that must have the same length do not.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was compared.
        what: String,
        /// Length required.
        expected: usize,
        /// Length found.
        found: usize,
    },

    /// A length sampler (e.g. the `.osim` path computation) failed at a pose.
    #[error("length sampler failed at pose [{pose}]")]
    Sampler {
        /// The pose, "dof=value rad" pairs.
        pose: String,
        /// What the sampler said.
        #[source]
        source: SamplerError,
    },

    /// A text file (CEINMS-RT coefficients) that does not parse.
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        /// The file name (for messages only: this crate reads no files).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },

    /// A linear system that has no unique solution.
    #[error("cannot fit MTU '{mtu}': {reason}")]
    Fit {
        /// The MTU being fitted.
        mtu: String,
        /// Why.
        reason: String,
    },

    /// A JSON kinematics file that does not deserialise (the JSON error, with its line and
    /// column, is in the message and not chained as a source, which would repeat it).
    #[cfg(feature = "serde")]
    #[error("kinematics JSON: {0}")]
    Json(serde_json::Error),

    /// An error from a core type (unknown DOF or MTU, a missing column, …).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}

#[cfg(feature = "serde")]
impl From<serde_json::Error> for KinematicsError {
    fn from(e: serde_json::Error) -> Self {
        KinematicsError::Json(e)
    }
}

impl KinematicsError {
    /// Shorthand for [`KinematicsError::InvalidParameter`].
    pub fn invalid(
        name: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        KinematicsError::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Fails with [`KinematicsError::NonFinite`] naming `what` when `value` is not finite.
pub(crate) fn ensure_finite(value: f64, what: impl FnOnce() -> String) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(KinematicsError::NonFinite {
            what: what(),
            value,
        })
    }
}
