//! Errors of the CEINMS readers, writers and runs: each names the file, and an XML error the
//! line and column (1-based, as editors count) of the element at fault.

use std::path::PathBuf;

use thiserror::Error;

/// Result alias of `impulso-ceinms`.
pub type Result<T, E = CeinmsError> = std::result::Result<T, E>;

/// What can go wrong reading, writing or running CEINMS files.
#[derive(Debug, Error)]
pub enum CeinmsError {
    /// An XML file is malformed or does not hold what CEINMS expects there.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Xml {
        /// The file.
        path: PathBuf,
        /// Line, 1-based.
        line: u32,
        /// Column, 1-based.
        column: u32,
        /// What is wrong, naming the element and the field.
        message: String,
    },

    /// A data file (`.sto`) could not be read, or the operating system refused.
    #[error(transparent)]
    Io(#[from] impulso_io::IoError),

    /// A data file was read but does not fit the subject (a missing column, a row count that
    /// differs between the lengths and the moment arms, …).
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// What does not fit, naming the column, MTU or DOF.
        message: String,
    },

    /// The files are each valid but do not fit together (an MTU of the subject that the
    /// excitation generator does not map, a DOF with no moment-arm file, …).
    #[error("{message}")]
    Mismatch {
        /// What does not fit, naming both files' items.
        message: String,
    },

    /// A DOF to calibrate that the subject does not have.
    #[error("DOF '{dof}' to calibrate is not a DOF of the subject")]
    UnknownDof {
        /// The DOF named.
        dof: String,
    },

    /// A DOF to calibrate whose external torque is constant over the trial.
    #[error(
        "the external torque of DOF '{dof}' is constant over the trial: its variance \
         ({variance}) cannot normalise the error"
    )]
    ConstantTorque {
        /// The DOF.
        dof: String,
        /// Its variance (0 or NaN).
        variance: f64,
    },

    /// An MTU of the subject that the excitation generator does not excite.
    #[error(
        "the excitation generator has no <excitation id=\"{mtu}\"> for the subject's MTU '{mtu}'"
    )]
    MissingExcitation {
        /// The MTU.
        mtu: String,
    },

    /// The musculotendon model refused a parameter or an input (the message names the MTU).
    #[error(transparent)]
    Hill(#[from] impulso_hill::HillError),

    /// The activation model refused a parameter or an input (the message names the MTU).
    #[error(transparent)]
    Activation(#[from] impulso_activation::ActivationError),

    /// From `impulso-model` (the hybrid weights and MTU lists).
    #[error(transparent)]
    Model(#[from] impulso_model::ModelError),

    /// From `impulso-calibration` (the parameter layout, the trials' scores, the annealing).
    #[error(transparent)]
    Calibration(#[from] impulso_calibration::CalibrationError),

    /// A setting CEINMS has but Impulso does not run (hybrid mode, piecewise activation, …).
    #[error("{}: {what} is not supported: {why}", path.display())]
    Unsupported {
        /// The file that asks for it.
        path: PathBuf,
        /// The setting.
        what: String,
        /// Why, and what to use instead.
        why: String,
    },
}

impl CeinmsError {
    /// A [`CeinmsError::Data`] error.
    pub(crate) fn data(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        CeinmsError::Data {
            path: path.into(),
            message: message.into(),
        }
    }

    /// A [`CeinmsError::Mismatch`] error.
    pub(crate) fn mismatch(message: impl Into<String>) -> Self {
        CeinmsError::Mismatch {
            message: message.into(),
        }
    }
}
