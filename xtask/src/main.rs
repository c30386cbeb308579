//! `cargo xtask <task>`: the project's own tasks, reached through the alias in
//! `.cargo/config.toml`.
//!
//! * `cargo xtask validate [--quick] [--write-baseline REASON]`: the method of Sartori et al.
//!   (2013) end to end on the bundled real data, with the paper's tests; results under
//!   `target/validation/`.
//! * `cargo xtask bench [--filter …] [--save NAME] [--compare BASELINE] [--scaling] …`: the
//!   criterion benchmarks, a summary under `target/bench/`, baselines (`docs/performance.md`).

use anyhow::{Result, bail};

mod bench;
mod validate;

const USAGE: &str = "\
usage: cargo xtask <task> [options]

tasks:
  validate [--quick] [--write-baseline REASON] [--dataset ceinmsrt06|rajagopal-walk|all]
        run the paper's validation on the bundled fixtures; results under
        target/validation/ (report.html, summary.json, tables, figures)
        --quick: reduced calibration budget, 6 validation stances per task,
                 checked against fixtures/validation-baseline.json (CI)
        --write-baseline REASON: with --quick, move the baseline to this
                 run's figures, recording why
        --dataset: ceinmsrt06 (the CEINMS-RT subject), rajagopal-walk (the
                 scaled Rajagopal subject, two-fold) or all (default)
  bench [options]
        run the criterion benchmarks, summarise, save or compare baselines
        (cargo xtask bench --help)
";

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("validate") => validate::run(&args[1..]),
        Some("bench") => bench::run(&args[1..]),
        Some("help" | "--help" | "-h") | None => {
            print!("{USAGE}");
            Ok(())
        }
        Some(other) => bail!("unknown task '{other}'\n{USAGE}"),
    }
}
