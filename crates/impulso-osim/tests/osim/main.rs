//! Integration tests of impulso-osim: accuracy against OpenSim 4.6, invariants of the
//! kinematics, and error reporting.

// Helpers of a test binary: a failed unwrap is a failed test.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use impulso_osim::Model;

mod curves;
mod errors;
mod invariants;
mod models;
mod reference;
mod wrapping;

/// The repository's `fixtures/`.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The text of the generic gait2392 model (Thelen2003 muscles).
pub fn gait2392_text() -> String {
    std::fs::read_to_string(fixtures().join("models/gait2392_thelen2003muscle.osim")).unwrap()
}

/// The generic gait2392 model.
pub fn gait2392_model() -> Model {
    Model::parse(&gait2392_text(), "gait2392_thelen2003muscle.osim").unwrap()
}
