//! The error type of the primitives stage.

use thiserror::Error;

/// Result alias of this crate.
pub type Result<T, E = PrimitivesError> = std::result::Result<T, E>;

/// What can go wrong when cutting factors, fitting primitives or mapping them onto MTUs.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PrimitivesError {
    /// A problem found by a core type (a non-finite sample, a stance outside the data, …).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),

    /// A problem found by the optimiser.
    #[error(transparent)]
    Anneal(#[from] impulso_anneal::AnnealError),

    /// A parameter or setting outside its valid range.
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter, as the user knows it.
        name: String,
        /// The rejected value, printed.
        value: String,
        /// Why, with the valid range.
        reason: String,
    },

    /// A segment of the factorisation that does not fit the activations.
    #[error("segment {segment} ({source_name}): {reason}")]
    Segment {
        /// Its index in the segment table.
        segment: usize,
        /// Its source file.
        source_name: String,
        /// What is wrong.
        reason: String,
    },

    /// A whole-file segment for whose source no stances were given.
    #[error(
        "segment {segment} covers the whole of '{source_name}' but no stances were given for it"
    )]
    MissingStances {
        /// Its index in the segment table.
        segment: usize,
        /// Its source file.
        source_name: String,
    },

    /// A factor with no spread, which no impulse describes.
    #[error("factor '{factor}' is flat (max {max}): there is no impulse to fit")]
    FlatFactor {
        /// The factor's name.
        factor: String,
        /// Its largest value.
        max: f64,
    },

    /// A mapping that names a primitive the set does not have.
    #[error(
        "module '{module}' uses primitive '{primitive}', which the primitive set does not have (it has: {available})"
    )]
    UnknownPrimitive {
        /// The module.
        module: String,
        /// The name looked up (a primitive name or an XP label).
        primitive: String,
        /// The names and labels the set has.
        available: String,
    },

    /// An MTU the mapping or the anatomy does not know.
    #[error("MTU '{mtu}' is not in {what}")]
    UnknownMtu {
        /// The MTU.
        mtu: String,
        /// Where it was looked for ("the mapping", "the model's MTU set", "the anatomy").
        what: &'static str,
    },

    /// An MTU given its excitation twice.
    #[error("MTU '{mtu}' is in module '{first}' and in module '{second}'")]
    DuplicateMtu {
        /// The MTU.
        mtu: String,
        /// The first module naming it.
        first: String,
        /// The second module naming it.
        second: String,
    },

    /// A module with nothing to average.
    #[error("module '{0}' has no primitive")]
    EmptyModule(String),

    /// Weights that do not describe groups × factors.
    #[error("weights: {0}")]
    Weights(String),

    /// A time outside the stance, or a stance without duration.
    #[error("time {time} s is outside the stance [0, {duration}] s")]
    OutsideStance {
        /// The time asked for, from foot strike.
        time: f64,
        /// The stance duration.
        duration: f64,
    },
}

impl PrimitivesError {
    /// Shorthand for [`PrimitivesError::InvalidParameter`].
    pub fn invalid(
        name: impl Into<String>,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        PrimitivesError::InvalidParameter {
            name: name.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }
}
