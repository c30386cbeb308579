//! # impulso-calibration
//!
//! (crate docs written once the API is complete)

#![deny(missing_docs)]

mod error;
mod layout;
mod model_trial;
mod objective;
mod parameters;
mod run;
mod score;
#[cfg(test)]
mod toy;

pub use error::{CalibrationError, Result};
pub use layout::{Coordinate, CoordinateReport, Layout, MtuEntry, QuantityValues, SubjectTable};
pub use model_trial::{ModelScratch, ModelTrial, Window, window_trial};
pub use objective::{Caching, CalibrationObjective, Parallelism, TrialModel};
pub use parameters::{Assignment, MtuGroup, ParameterSet, ParameterSpec, Quantity, Range};
pub use run::{
    Calibration, CalibrationOutcome, CalibrationSettings, Checkpoint, RunControl, RunProgress,
};
pub use score::{ObjectiveKind, ObjectiveSettings, TrialScore};
