//! Errors of `.osim` reading and musculotendon evaluation.
//!
//! A problem in a model file names the file, the line and the column of the XML element
//! concerned (1-based, as editors count) and the muscle, joint or coordinate it belongs to.

use std::path::PathBuf;

use thiserror::Error;

/// Result alias of `impulso-osim`.
pub type Result<T, E = OsimError> = std::result::Result<T, E>;

/// What can go wrong reading an OpenSim model or evaluating its musculotendon paths.
#[derive(Debug, Error)]
pub enum OsimError {
    /// The operating system refused to read the file.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },

    /// The file is not well-formed XML.
    #[error("{}:{line}:{column}: not valid XML: {message}", path.display())]
    Xml {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: u32,
        /// Column, 1-based.
        column: u32,
        /// The XML parser's description.
        message: String,
    },

    /// The XML is well formed but is not a model Impulso can use; the message names the
    /// element, the muscle, joint or coordinate concerned, and what is wrong.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Model {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: u32,
        /// Column, 1-based.
        column: u32,
        /// What is wrong.
        message: String,
    },

    /// A muscle name that is not in the model.
    #[error("{}: no muscle named '{name}' (the model has {count} muscles, e.g. {examples})", path.display())]
    UnknownMuscle {
        /// The model file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// How many muscles the model has.
        count: usize,
        /// A few of their names.
        examples: String,
    },

    /// A coordinate name that is not in the model.
    #[error("{}: no coordinate named '{name}' (coordinates: {available})", path.display())]
    UnknownCoordinate {
        /// The model file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The model's coordinates, comma separated.
        available: String,
    },

    /// A muscle path that cannot be evaluated: an unsupported joint or path type on its way
    /// to ground, or a body that no joint connects to ground.
    #[error("{}: muscle '{muscle}': {reason}", path.display())]
    UnsupportedPath {
        /// The model file.
        path: PathBuf,
        /// The muscle.
        muscle: String,
        /// Why it cannot be evaluated.
        reason: String,
    },

    /// A coordinate value (or a computed length) that is NaN or infinite.
    #[error("non-finite value {value} for {what}")]
    NonFinite {
        /// What the value is (e.g. "coordinate 'knee_angle_r'").
        what: String,
        /// The value.
        value: f64,
    },

    /// A path with fewer than two active points at the given pose.
    #[error("muscle '{muscle}' has {active} active path point(s) at this pose; a path needs two")]
    TooFewActivePoints {
        /// The muscle.
        muscle: String,
        /// How many of its points are active.
        active: usize,
    },

    /// A slice of the wrong length was given.
    #[error("{what}: expected {expected} values, found {found}")]
    LengthMismatch {
        /// What was given.
        what: String,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },

    /// An evaluation failed at one frame of a motion.
    #[error("at t = {time} s: {cause}")]
    AtFrame {
        /// Time of the frame, s.
        time: f64,
        /// What went wrong.
        cause: Box<OsimError>,
    },

    /// An error from the core types (e.g. building a time series).
    #[error(transparent)]
    Core(#[from] impulso_core::Error),
}

impl OsimError {
    /// Wraps an OS error with the file it came from.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        OsimError::Io {
            path: path.into(),
            cause,
        }
    }
}
