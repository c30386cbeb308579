//! What the subcommands' tests share: `impulso …` parsed and run as the binary does, and the
//! bundled fixtures.

use std::path::{Path, PathBuf};

use clap::Parser;

use crate::{Cli, Command};

/// The repository's `fixtures/` folder.
pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A path as a command-line argument.
pub fn path(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

/// `impulso ARGS…` parsed as the binary parses it (`args` without the program name).
pub fn parse(args: &[&str]) -> Result<Command, clap::Error> {
    Cli::try_parse_from(std::iter::once("impulso").chain(args.iter().copied())).map(|c| c.command)
}

/// `impulso ARGS…` parsed and run as the binary runs it (without its exit-code handling).
pub fn exec(args: &[&str]) -> anyhow::Result<()> {
    crate::dispatch(parse(args)?)
}
