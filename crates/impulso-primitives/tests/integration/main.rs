//! Integration tests of impulso-primitives: planted Gaussians recovered, the mapping as data,
//! and the real fixture against scikit-learn's factorisation and the paper.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod fixture;
mod mapping;
mod planted;

use std::path::PathBuf;

/// The repository's `fixtures/` folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// 0, 1, …, 100 % of stance.
pub fn percent() -> Vec<f64> {
    (0..=100).map(f64::from).collect()
}
