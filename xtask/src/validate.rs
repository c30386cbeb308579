//! `cargo xtask validate`: the paper's validation on the bundled fixtures.
//!
//! Stage by stage (SPEC §10): stance segmentation of the three trials and the fixed split into
//! calibration and validation stances; the later stages add their tests here as they land.
//! Everything is written under `target/validation/`, with `summary.json` for machines.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail, ensure};
use impulso_core::{Stance, StanceDetector, Trial};
use impulso_io::{TrialFiles, load_trial};
use serde::Serialize;

/// The three tasks of the CEINMS-RT subject 06 fixture.
pub const TASKS: [&str; 3] = ["walk36", "walk45", "run81"];

/// The calibration stances of every task, by index into the detected stances: two
/// steady-state strides, early and late in the bout (the paper calibrated on 2 trials per task).
pub const CALIBRATION_STANCES: [usize; 2] = [10, 30];

/// Validation stances per task in `--quick` mode.
const QUICK_VALIDATION_STANCES: usize = 6;

#[derive(Debug, Serialize)]
struct Split {
    calibration: BTreeMap<String, usize>,
    validation: BTreeMap<String, usize>,
}

#[derive(Debug, Serialize)]
struct Summary {
    mode: &'static str,
    stances: Split,
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// A task's trial with its stances split into calibration and validation sets.
pub struct TaskData {
    /// The trial (angles in radians, moments, EMG, ground reactions, stances).
    pub trial: Trial,
    /// Stances used to calibrate.
    pub calibration: Vec<Stance>,
    /// Stances used to validate (never overlapping the calibration ones).
    pub validation: Vec<Stance>,
}

fn split(trial: &Trial, quick: bool) -> Result<(Vec<Stance>, Vec<Stance>)> {
    let n = trial.stances.len();
    ensure!(
        n > CALIBRATION_STANCES.iter().max().copied().unwrap_or(0) + 1,
        "trial {} has only {n} stances",
        trial.name
    );
    let calibration: Vec<Stance> = CALIBRATION_STANCES
        .iter()
        .map(|&i| trial.stances[i])
        .collect();
    let mut validation: Vec<Stance> = trial
        .stances
        .iter()
        .enumerate()
        .filter(|(i, _)| !CALIBRATION_STANCES.contains(i))
        .map(|(_, s)| *s)
        .collect();
    if quick {
        // Evenly spread over the bout.
        let step = validation.len() / QUICK_VALIDATION_STANCES;
        validation = validation
            .into_iter()
            .step_by(step.max(1))
            .take(QUICK_VALIDATION_STANCES)
            .collect();
    }
    for v in &validation {
        for c in &calibration {
            ensure!(
                v.end <= c.start || v.start >= c.end,
                "validation stance {v:?} overlaps calibration stance {c:?}"
            );
        }
    }
    Ok((calibration, validation))
}

/// Loads the three tasks and splits their stances.
pub fn load_tasks(quick: bool) -> Result<Vec<TaskData>> {
    let detector = StanceDetector::default();
    TASKS
        .iter()
        .map(|task| {
            let dir = root().join("fixtures/ceinmsrt-lowerlimb").join(task);
            let trial = load_trial(*task, &TrialFiles::ceinms_rt(&dir), &detector)
                .with_context(|| format!("loading task {task}"))?;
            let (calibration, validation) = split(&trial, quick)?;
            Ok(TaskData {
                trial,
                calibration,
                validation,
            })
        })
        .collect()
}

/// Runs the validation.
pub fn run(args: &[String]) -> Result<()> {
    let mut quick = false;
    for arg in args {
        match arg.as_str() {
            "--quick" => quick = true,
            other => bail!("validate: unknown option '{other}' (options: --quick)"),
        }
    }
    let mode = if quick { "quick" } else { "full" };
    let out = root().join("target/validation");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    println!("Impulso validation ({mode}) on fixtures/ceinmsrt-lowerlimb (subject 06)\n");

    println!("[1] stance segmentation (vertical GRF > 20 N, hysteresis 5 N, >= 0.2 s)");
    let tasks = load_tasks(quick)?;
    let mut split = Split {
        calibration: BTreeMap::new(),
        validation: BTreeMap::new(),
    };
    println!("    task     stances  calibration  validation  mean stance (s)");
    for t in &tasks {
        let n = t.trial.stances.len();
        let mean = t.trial.stances.iter().map(Stance::duration).sum::<f64>() / n as f64;
        println!(
            "    {:<8} {:>7}  {:>11}  {:>10}  {:>15.3}",
            t.trial.name,
            n,
            t.calibration.len(),
            t.validation.len(),
            mean
        );
        ensure!(n >= 40, "{}: only {n} stances found", t.trial.name);
        split
            .calibration
            .insert(t.trial.name.clone(), t.calibration.len());
        split
            .validation
            .insert(t.trial.name.clone(), t.validation.len());
    }

    let summary = Summary {
        mode,
        stances: split,
    };
    let path = out.join("summary.json");
    impulso_io::atomic_write(&path, serde_json::to_string_pretty(&summary)?.as_bytes())?;
    println!("\nwrote {}", path.display());
    Ok(())
}
