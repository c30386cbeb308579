//! The error type of the factorisation stage: every variant says where the problem is (which
//! source, muscle group, sample, parameter).

use thiserror::Error;

/// Result alias of `impulso-nmf`.
pub type Result<T, E = NmfError> = std::result::Result<T, E>;

/// What can go wrong building the matrix of envelopes or factorising it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum NmfError {
    /// A setting outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The setting's name, as the user knows it.
        name: &'static str,
        /// The rejected value, printed.
        value: String,
        /// Why, including the valid range.
        reason: String,
    },

    /// An envelope below zero: NMF needs V ≥ 0.
    #[error(
        "{source_name}: column '{group}' is negative ({value}) at {place}; envelopes must be \
         >= 0 (rectified and low-pass filtered EMG)",
        place = describe_row(.row, .time)
    )]
    Negative {
        /// The file or segment the value came from.
        source_name: String,
        /// The muscle group (column).
        group: String,
        /// The data row (0-based sample index) in that source.
        row: usize,
        /// Its time, s, when known.
        time: Option<f64>,
        /// The value.
        value: f64,
    },

    /// A NaN or an infinity in the data or produced by a computation.
    #[error("{what}: non-finite value ({value}) at muscle group {group}, sample {sample}")]
    NonFinite {
        /// Where (the source, or the matrix and step that produced it).
        what: String,
        /// Row of V (muscle group), 0-based.
        group: usize,
        /// Column of V (sample), 0-based.
        sample: usize,
        /// The value.
        value: f64,
    },

    /// Two sources do not have the same muscle groups, in the same order.
    #[error(
        "{source_name} has columns [{found}] but the first source has [{expected}]: every \
         file must hold the same muscle groups in the same order"
    )]
    ChannelMismatch {
        /// The source that differs.
        source_name: String,
        /// The groups of the first source, comma separated.
        expected: String,
        /// The groups of this source, comma separated.
        found: String,
    },

    /// Shapes that do not fit together.
    #[error("{what}: expected {expected}, found {found}")]
    Shape {
        /// What was being built or compared.
        what: String,
        /// The shape required.
        expected: String,
        /// The shape found.
        found: String,
    },

    /// Data that must not be empty is.
    #[error("{0} is empty")]
    Empty(String),

    /// The matrix is all zeros: there is nothing to factorise and VAF is undefined.
    #[error("the matrix of envelopes is all zeros: VAF is undefined")]
    AllZero,

    /// A linear-algebra step (the SVD of the initialisation) failed.
    #[error("{0}")]
    Numerical(String),

    /// An error from the core types (a missing column, a stance outside the data, …).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}

impl NmfError {
    /// Shorthand for [`NmfError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        NmfError::InvalidParameter {
            name,
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}

fn describe_row(row: &usize, time: &Option<f64>) -> String {
    match time {
        Some(t) => format!("data row {} (t = {t} s)", row + 1),
        None => format!("sample {row}"),
    }
}
