//! The error type shared by the core types.
//!
//! Stage crates define their own `thiserror` enums and wrap this one (`#[from]`), so that
//! a problem found by a core type (a missing column, a non-finite sample, …) keeps its
//! precise description all the way up to the user.

use thiserror::Error;

/// Result alias used throughout `impulso-core`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What can go wrong when building or querying the core types.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// Two sequences that must have the same length do not.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was being compared (e.g. "column 'soleus_r'").
        what: String,
        /// The length required.
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// A time axis that is not strictly increasing.
    #[error("time is not strictly increasing at sample {index}: {previous} s then {next} s")]
    TimeNotIncreasing {
        /// Index (0-based) of the offending sample.
        index: usize,
        /// Time of the previous sample, in seconds.
        previous: f64,
        /// Time of the offending sample, in seconds.
        next: f64,
    },

    /// A NaN or an infinity where a finite number is required.
    #[error("non-finite value ({value}) in {what} at sample {index}")]
    NonFinite {
        /// Where it was found (e.g. "column 'knee_angle_r'" or "time").
        what: String,
        /// Index (0-based) of the sample.
        index: usize,
        /// The value itself (NaN or ±inf).
        value: f64,
    },

    /// A column was asked for by a name that the series does not have.
    #[error("no column named '{name}' (available: {available})")]
    MissingColumn {
        /// The name asked for.
        name: String,
        /// The names the series has, comma separated.
        available: String,
    },

    /// Two columns share a name.
    #[error("duplicate column name '{0}'")]
    DuplicateColumn(String),

    /// Two identities (DOFs, MTUs) share a name or an alias.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// "DOF" or "MTU".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },

    /// A name that is not in a set of identities.
    #[error("unknown {kind} '{name}'")]
    UnknownName {
        /// "DOF" or "MTU".
        kind: &'static str,
        /// The name that was looked up.
        name: String,
    },

    /// Data that must not be empty is.
    #[error("{0} is empty")]
    Empty(String),

    /// Too few samples for the operation.
    #[error("{what} needs at least {needed} samples, got {got}")]
    TooShort {
        /// The operation.
        what: String,
        /// The minimum number of samples.
        needed: usize,
        /// The number given.
        got: usize,
    },

    /// A curve has no spread (constant), so a normalised metric is undefined.
    #[error("{0} is constant: the metric is undefined")]
    Constant(String),

    /// A requested time lies outside the span of the data.
    #[error("time {time} s is outside the data span [{start}, {end}] s")]
    OutOfSpan {
        /// The requested time.
        time: f64,
        /// First time of the data.
        start: f64,
        /// Last time of the data.
        end: f64,
    },

    /// A parameter outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, as the user knows it.
        name: String,
        /// The rejected value, printed.
        value: String,
        /// Why it was rejected, including the valid range.
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(
        name: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

/// Checks that every value of `values` is finite; the error names `what` and the index.
pub fn ensure_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
    }
}
