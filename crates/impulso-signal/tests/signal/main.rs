//! Integration tests of impulso-signal: agreement with scipy (numbers in `fixtures/signal/`,
//! made by `scripts/signal_reference.py`), the filters' invariants (proptest) and Winter's
//! residual analysis on a synthetic signal of known content.

mod properties;
mod residual;
mod scipy;

use std::path::PathBuf;

/// `fixtures/signal/<name>`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/signal")
        .join(name)
}

/// The largest |a − b| over the largest |b|: the relative error used throughout.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    err / scale
}
