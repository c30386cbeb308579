//! Paths of the fixtures.

use std::path::PathBuf;

pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

pub fn inputs() -> PathBuf {
    fixtures().join("ceinms-reference/inputs")
}

pub fn outputs_stiff() -> PathBuf {
    fixtures().join("ceinms-reference/outputs-stiff")
}

pub fn outputs_mode(mode: &str) -> PathBuf {
    fixtures().join("ceinms-reference/outputs-modes").join(mode)
}

pub fn ceinms_rt() -> PathBuf {
    fixtures().join("ceinmsrt-lowerlimb")
}
