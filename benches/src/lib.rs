//! Shared helpers of the criterion benchmarks in `benches/benches/`: where the fixtures are.
//!
//! Each stage has one bench file (`benches/benches/<stage>.rs`), sizes as `BenchmarkId`
//! parameters, fixed seeds, data built outside the timed closure. Run them all with
//! `cargo bench -p impulso-benches`.

use std::path::PathBuf;

/// The repository's `fixtures/` folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}
