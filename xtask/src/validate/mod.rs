//! `cargo xtask validate`: the method of Sartori et al. (2013) end to end on the bundled real
//! data (SPEC §10), from files to report.
//!
//! 1. [`data`]: stance segmentation of walk36, walk45 and run81 and the fixed split into
//!    calibration and validation stances;
//! 2. [`synergies`]: Test 1 (NMF, VAF curve, primitives, Tables 1 and A1, Figure 2);
//!
//! Everything is written under `target/validation/` ([`report`]): tables as Markdown and
//! CSV, figures as SVG, `report.md`, `report.html` and `summary.json` ([`summary`]).

use anyhow::{Result, bail};

mod data;
mod ensemble;
mod plot;
mod report;
mod summary;
mod synergies;
mod table;

/// The source every comparison cites.
pub const PAPER: &str = "Sartori, Gizzi, Lloyd & Farina 2013";

/// Full or quick run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Reduced budget and fewer validation stances (CI).
    Quick,
    /// Everything.
    Full,
}

impl Mode {
    /// `quick` in quick mode, `full` otherwise.
    pub fn pick<T>(self, quick: T, full: T) -> T {
        match self {
            Mode::Quick => quick,
            Mode::Full => full,
        }
    }

    /// "quick" or "full".
    pub fn name(self) -> &'static str {
        self.pick("quick", "full")
    }
}

/// Runs the validation.
pub fn run(args: &[String]) -> Result<()> {
    let mut mode = Mode::Full;
    for arg in args {
        match arg.as_str() {
            "--quick" => mode = Mode::Quick,
            other => bail!("validate: unknown option '{other}' (options: --quick)"),
        }
    }
    let out = data::root().join("target/validation");
    let mut report = report::Report::new(
        &out,
        format!(
            "Impulso validation ({}) on fixtures/ceinmsrt-lowerlimb (subject 06)",
            mode.name()
        ),
    )?;
    let tasks = data::load_tasks(mode == Mode::Quick)?;
    let stances = data::report_split(&tasks, &mut report)?;
    let synergies = synergies::run(&tasks, mode, &mut report)?;
    let summary = summary::Summary::new(mode, &synergies, stances);
    report.finish()?;
    summary.write(&mut report)?;
    println!(
        "\nwrote {} files under {}",
        report.written().len(),
        out.display()
    );
    Ok(())
}
