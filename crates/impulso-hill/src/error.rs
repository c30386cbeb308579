//! The error type of `impulso-hill`: every error names the MTU, the curve or the option it is
//! about, and the valid range.

use thiserror::Error;

/// Result alias of `impulso-hill`.
pub type Result<T, E = HillError> = std::result::Result<T, E>;

/// What can go wrong building or running a musculotendon model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HillError {
    /// A musculotendon parameter outside its valid range.
    #[error("MTU '{mtu}': invalid {field} = {value}: must be {range}")]
    InvalidParameter {
        /// The MTU.
        mtu: String,
        /// The parameter's name (e.g. `tendon_slack_length`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The valid range, in words.
        range: &'static str,
    },

    /// A parameter outside the plausibility limits of [`crate::limits`] (physiological
    /// ranges): computable, but not a human muscle.
    #[error(
        "MTU '{mtu}': {field} = {} is outside the plausible range {range} (the limits are \
         listed in docs/reliability.md)",
        crate::limits::short(*value)
    )]
    Implausible {
        /// The MTU.
        mtu: String,
        /// The parameter's name.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The plausible range, with its unit.
        range: String,
    },

    /// A curve that cannot be built from the points or constants given.
    #[error("curve '{curve}': {reason}")]
    InvalidCurve {
        /// Which curve (e.g. `activeForceLength`, `thelen2003.Flen`).
        curve: &'static str,
        /// Why.
        reason: String,
    },

    /// A model option outside its valid range.
    #[error("invalid option {option} = {value}: {reason}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// The rejected value, printed.
        value: String,
        /// Why, with the valid range.
        reason: &'static str,
    },

    /// A frame input (MTU length, activation, time step) that is not usable.
    #[error("MTU '{mtu}': invalid {input} = {value} at frame {frame}: {reason}")]
    InvalidInput {
        /// The MTU.
        mtu: String,
        /// `mtu_length`, `activation`, `dt` or `time`.
        input: &'static str,
        /// The value.
        value: f64,
        /// Frame index (0-based) since the state was created or reset.
        frame: usize,
        /// Why.
        reason: &'static str,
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

    /// A problem found by a core type (e.g. a time axis that does not increase).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}
