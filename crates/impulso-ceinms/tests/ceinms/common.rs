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

pub fn ceinms_rt() -> PathBuf {
    fixtures().join("ceinmsrt-lowerlimb")
}
