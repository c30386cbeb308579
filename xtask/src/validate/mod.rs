//! `cargo xtask validate`: the method of Sartori et al. (2013) end to end on the bundled real
//! data (SPEC §10), from files to report (`docs/validation.md`).
//!
//! 1. [`data`]: stance segmentation of walk36, walk45 and run81 and the fixed split into
//!    calibration and validation stances;
//! 2. [`synergies`]: Test 1 (NMF, VAF curve, primitives, Tables 1 and A1, Figure 2);
//! 3. [`pipeline`] and [`calibrate`]: the generic gait2392 subject, its EMG and XP drives, both
//!    models calibrated on the calibration stances, then run open loop on every validation
//!    stance ([`curves`], [`ensemble`]);
//! 4. [`activations`] (Test 2, Table A2, Figure 3), [`moments`] (Test 3, Tables A3 and A4,
//!    Figure 5), [`variability`] (Test 4, Table 2), [`timing`] (Test 5), [`peers`] (CEINMS 0.9
//!    on the same data), each next to the published figures ([`paper`]);
//! 5. [`checks`]: the floors and, with `--quick`, the regression check against
//!    `fixtures/validation-baseline.json`.
//!
//! Everything is written under `target/validation/` ([`report`], [`table`], [`plot`]): tables
//! as Markdown and CSV, figures as SVG, `report.md`, `report.html` and `summary.json`
//! ([`summary`]).

use anyhow::{Result, bail};

mod ablation;
mod activations;
mod calibrate;
mod checks;
mod curves;
mod data;
mod ensemble;
mod moments;
mod paper;
mod peers;
mod pipeline;
mod plot;
mod rajagopal;
mod report;
mod summary;
mod synergies;
mod table;
mod timing;
mod variability;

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

/// Progress on stderr, every 10 %.
pub fn progress(label: &str, done: usize, total: usize) {
    let step = (total / 10).max(1);
    if total > 0 && (done.is_multiple_of(step) || done == total) {
        eprint!("\r   {label}: {:>3} %", done * 100 / total);
        if done == total {
            eprintln!();
        }
    }
}

/// Which data `cargo xtask validate` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Dataset {
    /// The CEINMS-RT subject (fixtures/ceinmsrt-lowerlimb, subject 06).
    Ceinmsrt06,
    /// The scaled Rajagopal subject, two-fold.
    RajagopalWalk,
    /// Both.
    All,
}

/// Runs the paper's validation on the bundled fixtures; results under target/validation/
/// (report.html, summary.json, tables, figures).
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Reduced calibration budget, 6 validation stances per task, checked against
    /// fixtures/validation-baseline.json (CI).
    #[arg(long)]
    quick: bool,
    /// With --quick: move the baseline to this run's figures, recording why.
    #[arg(long, value_name = "REASON", requires = "quick", value_parser = reason)]
    write_baseline: Option<String>,
    /// The data to validate on.
    #[arg(long, value_enum, default_value_t = Dataset::All)]
    dataset: Dataset,
    /// Instead of the validation: the ablation of docs/validation.md (issue 20), each
    /// configuration a full calibration pair validated out of sample on the same stances
    /// (with --quick: reduced budget and validation stances, for a smoke run).
    #[arg(long, conflicts_with_all = ["write_baseline", "dataset"])]
    ablation: bool,
    /// With --ablation: only these rows (1-based, in the table's order; default all), e.g. to
    /// finish an interrupted run. Every row is validated on the same stances whichever run.
    #[arg(
        long,
        value_delimiter = ',',
        requires = "ablation",
        value_name = "ROWS"
    )]
    rows: Option<Vec<usize>>,
}

fn reason(text: &str) -> std::result::Result<String, String> {
    if text.trim().is_empty() {
        Err("give the reason the figures move".into())
    } else {
        Ok(text.to_string())
    }
}

/// Runs the validation.
pub fn run(options: Options) -> Result<()> {
    let mode = if options.quick {
        Mode::Quick
    } else {
        Mode::Full
    };
    if options.ablation {
        return ablation::run(mode, options.rows.as_deref());
    }
    let (dataset, write_baseline) = (options.dataset, options.write_baseline);
    // The scaled Rajagopal subject (issue 17; its own module), before the CEINMS-RT one.
    let mut rajagopal_walk = None;
    if dataset != Dataset::Ceinmsrt06 {
        let (text, section) = rajagopal::run(mode)?;
        println!("{text}");
        if dataset == Dataset::RajagopalWalk {
            return Ok(());
        }
        rajagopal_walk = Some(section);
    }
    let root = data::root();
    let out = root.join("target/validation");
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
    let mut summary = summary::Summary::new(mode, &synergies, stances);
    summary.rajagopal_walk = rajagopal_walk;

    report.section("The models: subject, drives, calibration");
    let subject = pipeline::generic_subject(&mut report)?;
    let prepared = pipeline::prepare(&subject, &tasks, &synergies)?;
    let xp = calibrate::calibrate(pipeline::Drive::Xp, &subject, &tasks, &synergies, mode)?;
    let emg = calibrate::calibrate(pipeline::Drive::Emg, &subject, &tasks, &synergies, mode)?;
    calibrate::report(&xp, &emg, mode, &mut report)?;
    summary.calibration_seconds = summary::CalibrationSeconds {
        xp: xp.seconds,
        emg: emg.seconds,
    };
    let curves = pipeline::validate(&xp.subject, &emg.subject, &tasks, &prepared)?;
    eprintln!();
    let pooled = curves::TaskCurves::pooled(&curves)?;
    summary.activations = activations::run(&curves, &pooled, &mut report)?;
    summary.moments = moments::run(&curves, &mut report)?;
    // Issue 20: the ablation's best out-of-sample configuration as a second, labelled row of
    // Tests 3 and 4 (full run only: CI's quick run keeps its time).
    let best = match mode {
        Mode::Full => Some(ablation::best_curves(
            &subject, &tasks, &synergies, &prepared, mode,
        )?),
        Mode::Quick => None,
    };
    if let Some((best_curves, seconds)) = &best {
        moments::best(ablation::BEST.name, best_curves, *seconds, &mut report)?;
    }
    variability::run(&curves, &pooled, &mut report)?;
    if let Some((best_curves, _)) = &best {
        let pooled = curves::TaskCurves::pooled(best_curves)?;
        variability::best(ablation::BEST.name, &pooled, &mut report)?;
    }
    let frame = timing::frame_time(&xp.subject, &synergies, &tasks[0], mode.pick(3, 10))?;
    summary.frame_us = frame.0;
    timing::report_timing(summary.calibration_seconds, frame, &mut report)?;
    peers::run(&emg, frame.0, &tasks, &prepared, &mut report)?;

    let task_names: Vec<String> = tasks.iter().map(|t| t.trial.name.clone()).collect();
    let mut floors = checks::floors(
        &summary,
        &pipeline::dof_short_names(&subject),
        &task_names,
        &curves,
    );
    floors.extend(checks::missing_outputs(&out));
    let baseline = match mode {
        Mode::Quick if write_baseline.is_none() => checks::read_baseline(&root)?,
        _ => None,
    };
    let regressions = match (&baseline, mode, &write_baseline) {
        (Some(b), _, _) => Some(checks::regressions(&summary, b)),
        (None, Mode::Quick, None) => Some(vec![format!(
            "no baseline: run `cargo xtask validate --quick --write-baseline REASON` and commit {}",
            checks::BASELINE
        )]),
        _ => None,
    };
    let failures = checks::report_checks(
        &floors,
        regressions.as_deref(),
        baseline.as_ref().map(|b| b.reason.as_str()),
        &mut report,
    );
    report.finish()?;
    summary.write(&mut report)?;
    println!(
        "\nwrote {} files under {}",
        report.written().len(),
        out.display()
    );
    if let Some(reason) = &write_baseline {
        if !floors.is_empty() {
            bail!("not writing a baseline that misses the floors");
        }
        checks::write_baseline(&root, &summary, reason)?;
        println!("wrote {} ({reason})", checks::BASELINE);
    }
    if !failures.is_empty() {
        bail!(
            "validation failed: {} check(s), listed under Checks above",
            failures.len()
        );
    }
    Ok(())
}
