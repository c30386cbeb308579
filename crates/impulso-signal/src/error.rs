//! The error type of the signal stage.
//!
//! Every variant says what was wrong in the terms a biomechanist uses (the setting's name and
//! valid range, the channel, the sample index), so that the message alone tells what to fix.

use thiserror::Error;

/// Result alias of `impulso-signal`.
pub type Result<T, E = SignalError> = std::result::Result<T, E>;

/// What can go wrong designing or applying a filter, or processing EMG.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SignalError {
    /// A setting outside its valid range (rejected when the settings are built).
    #[error("invalid {name} = {value}: {reason}")]
    InvalidSetting {
        /// The setting's name, as the user knows it (e.g. "low-pass cut-off").
        name: String,
        /// The rejected value, printed.
        value: String,
        /// Why it was rejected, including the valid range.
        reason: String,
    },

    /// A cut-off frequency at or above the Nyquist frequency (half the sample rate).
    #[error(
        "{name} {cutoff_hz} Hz is at or above the Nyquist frequency {nyquist_hz} Hz \
         (half the sample rate {sample_rate_hz} Hz): lower it below {nyquist_hz} Hz or use \
         data sampled faster"
    )]
    AboveNyquist {
        /// Which cut-off (e.g. "band-pass upper cut-off").
        name: String,
        /// The cut-off asked for, Hz.
        cutoff_hz: f64,
        /// Half the sample rate, Hz.
        nyquist_hz: f64,
        /// The sample rate, Hz.
        sample_rate_hz: f64,
    },

    /// A NaN or infinity in the input.
    #[error(
        "non-finite sample ({value}) at index {index}: remove or interpolate it before filtering"
    )]
    NonFinite {
        /// Index (0-based) of the sample.
        index: usize,
        /// The value (NaN or ±inf).
        value: f64,
    },

    /// The filter produced a non-finite value (overflow of an extreme input).
    #[error("the filter output overflowed at sample {index} (input too large for f64 arithmetic)")]
    Overflow {
        /// Index (0-based) of the first non-finite output.
        index: usize,
    },

    /// A signal too short for zero-phase filtering with the padding used.
    #[error(
        "signal has {len} samples but zero-phase filtering pads {padding} samples at each end \
         and needs more than {padding}: use a longer recording, a lower filter order, or a \
         shorter padding"
    )]
    TooShort {
        /// Number of samples given.
        len: usize,
        /// Padding length at each end.
        padding: usize,
    },

    /// Samples that are not equally spaced in time (filters need a constant sample rate).
    #[error(
        "samples are not equally spaced in time (first irregular interval at sample {index}: \
         {interval_s} s instead of {expected_s} s): resample onto a uniform time base first"
    )]
    NonUniform {
        /// Index (0-based) of the sample that ends the first irregular interval.
        index: usize,
        /// That interval, seconds.
        interval_s: f64,
        /// The mean interval, seconds.
        expected_s: f64,
    },

    /// A second-order section that is not a valid, stable digital filter.
    #[error("second-order section {section}: {reason}")]
    InvalidSection {
        /// Index (0-based) of the section.
        section: usize,
        /// What is wrong.
        reason: String,
    },

    /// Initial conditions of the wrong shape.
    #[error("initial conditions: expected {expected} values (2 per section), got {found}")]
    InitialConditions {
        /// 2 × number of sections.
        expected: usize,
        /// Number given.
        found: usize,
    },

    /// A channel whose peak is zero cannot be normalised to its peak.
    #[error(
        "channel '{channel}' is zero over all the trials given: it cannot be normalised to its peak"
    )]
    ZeroPeak {
        /// The channel's name.
        channel: String,
    },

    /// A channel needed for normalisation is missing from a trial.
    #[error("trial {trial} has no channel '{channel}' (it has: {available})")]
    MissingChannel {
        /// Index (0-based) of the trial in the set given.
        trial: usize,
        /// The channel's name.
        channel: String,
        /// The channels the trial has, comma separated.
        available: String,
    },

    /// Residual analysis could not find a cut-off.
    #[error("residual analysis: {0}")]
    Residual(String),

    /// An error about one channel of a multi-channel series.
    #[error("channel '{channel}': {source}")]
    InChannel {
        /// The channel's name.
        channel: String,
        /// What went wrong with it.
        #[source]
        source: Box<SignalError>,
    },

    /// An error from a core type (time series, spline).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}

impl SignalError {
    /// Shorthand for [`SignalError::InvalidSetting`].
    pub fn invalid(
        name: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        SignalError::InvalidSetting {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Wraps the error with the name of the channel it is about.
    pub fn in_channel(self, channel: impl Into<String>) -> Self {
        SignalError::InChannel {
            channel: channel.into(),
            source: Box::new(self),
        }
    }
}

/// Checks that every sample is finite.
pub(crate) fn ensure_finite(values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SignalError::NonFinite {
            index,
            value: values[index],
        }),
    }
}

/// Checks that every output sample is finite.
pub(crate) fn ensure_finite_output(values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SignalError::Overflow { index }),
    }
}
