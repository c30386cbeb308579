//! `cargo xtask <task>`: the project's own tasks, reached through the alias in
//! `.cargo/config.toml`.
//!
//! * `cargo xtask validate [--quick] [--write-baseline REASON] [--dataset …]`: the method of Sartori et al.
//!   (2013) end to end on the bundled real data, with the paper's tests; results under
//!   `target/validation/`.
//! * `cargo xtask bench [--filter …] [--save NAME] [--compare BASELINE] [--scaling] …`: the
//!   criterion benchmarks, a summary under `target/bench/`, baselines (`docs/performance.md`).

use anyhow::Result;
use clap::Parser;

mod bench;
mod validate;

/// The project's own tasks (`cargo xtask <task>`).
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask")]
enum Task {
    /// Run the paper's validation on the bundled fixtures.
    Validate(validate::Options),
    /// Run the criterion benchmarks, summarise, save or compare baselines.
    Bench(bench::Options),
}

fn main() -> Result<()> {
    match Task::parse() {
        Task::Validate(options) => validate::run(options),
        Task::Bench(options) => bench::run(options),
    }
}
