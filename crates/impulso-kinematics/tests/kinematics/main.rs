//! Integration tests of impulso-kinematics, one binary (areas as modules).

// Test helpers outside `#[test]` functions unwrap as freely as the tests do.
#![allow(clippy::unwrap_used)]

mod analytic;
mod ceinms_rt;
mod common;
mod lanes;
mod muscle_analysis;
mod osim;
