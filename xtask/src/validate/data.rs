//! The data: the three tasks of the CEINMS-RT subject 06 fixture, their stances and the fixed
//! split into calibration and validation stances (SPEC §10: never overlapping).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, ensure};
use impulso_core::{Stance, StanceDetector, Trial};
use impulso_io::{TrialFiles, load_trial};

use super::report::Report;
use super::table::Table;

/// The three tasks of the CEINMS-RT subject 06 fixture.
pub const TASKS: [&str; 3] = ["walk36", "walk45", "run81"];

/// The calibration stances of every task, by index into the detected stances: two
/// steady-state strides, early and late in the bout (the paper calibrated on 2 trials per task).
pub const CALIBRATION_STANCES: [usize; 2] = [10, 30];

/// Validation stances per task in `--quick` mode.
const QUICK_VALIDATION_STANCES: usize = 6;

/// The workspace root.
pub fn root() -> PathBuf {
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

/// Stance counts per task: `calibration` and `validation` → task → count.
pub type StanceCounts = BTreeMap<String, BTreeMap<String, usize>>;

/// Item 1: the segmentation and the split, reported; returns the counts for the summary.
pub fn report_split(tasks: &[TaskData], report: &mut Report) -> Result<StanceCounts> {
    report.section("Stance segmentation and the calibration / validation split");
    report.text(format!(
        "Stance: right vertical ground reaction force above 20 N (hysteresis 5 N), at least 0.2 s, \
         not cut by the file's ends. Calibration: stances {} (0-based) of each task; validation: \
         every other complete stance.",
        CALIBRATION_STANCES.map(|i| i.to_string()).join(" and ")
    ));
    let mut t = Table::new(
        "stances",
        "Stances per task",
        &[
            "task",
            "stances",
            "calibration",
            "validation",
            "mean stance (s)",
            "calibration stances (s)",
        ],
    );
    let mut counts = StanceCounts::new();
    for task in tasks {
        let n = task.trial.stances.len();
        ensure!(n >= 40, "{}: only {n} stances found", task.trial.name);
        let mean = task.trial.stances.iter().map(Stance::duration).sum::<f64>() / n as f64;
        let spans: Vec<String> = task
            .calibration
            .iter()
            .map(|s| format!("{:.2}–{:.2}", s.start, s.end))
            .collect();
        t.row(vec![
            task.trial.name.clone(),
            n.to_string(),
            task.calibration.len().to_string(),
            task.validation.len().to_string(),
            format!("{mean:.3}"),
            spans.join(", "),
        ]);
        for (set, count) in [
            ("calibration", task.calibration.len()),
            ("validation", task.validation.len()),
        ] {
            counts
                .entry(set.to_string())
                .or_default()
                .insert(task.trial.name.clone(), count);
        }
    }
    report.table(t)?;
    Ok(counts)
}
