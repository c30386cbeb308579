//! Integration tests of impulso-osim: accuracy against OpenSim 4.6, the CLI-facing helpers and
//! error reporting.

use std::path::{Path, PathBuf};

use impulso_osim::Model;

mod reference;

/// The repository's `fixtures/`.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The generic gait2392 model (Thelen2003 muscles).
pub fn gait2392_model() -> Model {
    Model::from_file(fixtures().join("models/gait2392_thelen2003muscle.osim"))
        .expect("the bundled gait2392 model")
}
