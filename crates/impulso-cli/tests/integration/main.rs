//! End-to-end tests of the `impulso` command on the bundled fixtures.

#![allow(clippy::unwrap_used)]

mod foundation;
mod hybrid;
mod mutation;
mod presets;
mod primitives;
mod robustness;
mod trials;

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `impulso` with `args` from the repository root.
pub fn impulso(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_impulso"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Standard output as text.
pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}
