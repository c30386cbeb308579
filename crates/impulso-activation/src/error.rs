//! The error type of `impulso-activation`: every error names the MTU (and the parameter or
//! sample) it is about.

use thiserror::Error;

/// Result alias of `impulso-activation`.
pub type Result<T, E = ActivationError> = std::result::Result<T, E>;

/// What can go wrong building or running an activation model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ActivationError {
    /// A parameter outside its valid range.
    #[error("MTU '{mtu}': invalid {field} = {value}: must be in {range}")]
    InvalidParameter {
        /// The MTU the parameter belongs to.
        mtu: String,
        /// The parameter's name (`c1`, `c2`, `shape_factor`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The valid range, written as an interval.
        range: &'static str,
    },

    /// An electromechanical delay that cannot be used at the given sample rate.
    #[error("invalid electromechanical delay {seconds} s at {rate} Hz: {reason}")]
    InvalidDelay {
        /// The delay asked for, in seconds.
        seconds: f64,
        /// The sample rate, in Hz.
        rate: f64,
        /// Why it was rejected.
        reason: String,
    },

    /// A NaN or infinite excitation.
    #[error("MTU '{mtu}': non-finite excitation ({value}) at sample {index}")]
    NonFiniteExcitation {
        /// The MTU.
        mtu: String,
        /// Index (0-based) of the sample since the filter started.
        index: usize,
        /// The value.
        value: f64,
    },

    /// An excitation series without a column for an MTU of the model.
    #[error("no excitation for MTU '{mtu}' (columns: {available})")]
    MissingExcitation {
        /// The MTU.
        mtu: String,
        /// The columns the series has, comma separated.
        available: String,
    },

    /// Excitations not uniformly sampled at the rate the delay was defined for.
    #[error(
        "excitations must be uniformly sampled at the model rate {model_rate} Hz (found {found}): \
         resample them first"
    )]
    RateMismatch {
        /// The rate of the model (and of the delay), in Hz.
        model_rate: f64,
        /// What the series has: its rate, or "non-uniform sampling".
        found: String,
    },

    /// Two slices that must have the same length do not.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was being compared.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// A problem found by a core type (time axis, series construction).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}
