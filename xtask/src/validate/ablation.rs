//! `cargo xtask validate --ablation` (issue 20): what moves the predicted moments. Each row is
//! a full calibration pair (XP- and EMG-driven) of one configuration, then both models open
//! loop on the same validation stances: every stance no row calibrates on, so that every row
//! is out of sample on the same set. Not part of CI's quick run.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use impulso_calibration::ParameterSet;
use impulso_core::metrics::{Agreement, mean_sd};
use impulso_core::{Stance, Trial};
use impulso_model::Subject;

use super::calibrate::{self, Calibrated};
use super::curves::{Curves, Predicted, TaskCurves, agreement_of_means};
use super::data::TaskData;
use super::pipeline::{self, Drive, PreparedTask};
use super::report::Report;
use super::synergies::Synergies;
use super::table::Table;
use super::{Mode, progress};

/// Which subjects a configuration calibrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grouping {
    /// One subject on the calibration stances of every task (the paper).
    One,
    /// One subject per task group: walking (walk36, walk45) and running (run81), each
    /// validated on its own tasks.
    PerTaskGroup,
    /// One subject per task (walk36, walk45, run81), each validated on its own task.
    PerTask,
}

/// One row of the ablation.
#[derive(Debug, Clone, Copy)]
pub struct Configuration {
    /// Its name in the table.
    pub name: &'static str,
    /// The calibration stances of each task (0-based indices of the detected stances).
    pub stances: &'static [usize],
    /// The parameter set of each model.
    pub set: fn(Drive) -> ParameterSet,
    /// The subjects.
    pub grouping: Grouping,
    /// The electromechanical delay of the subject, s (`None`: the generic subject's 10 ms).
    pub delay: Option<f64>,
}

/// Stances 10 and 30 (the paper's 2 per task, `data::CALIBRATION_STANCES`).
const TWO: &[usize] = &[10, 30];
const FOUR: &[usize] = &[10, 20, 30, 40];
const EIGHT: &[usize] = &[5, 10, 15, 20, 25, 30, 35, 40];

/// The paper's set with path scales ([`ParameterSet::personalised`]).
pub fn personalised(drive: Drive) -> ParameterSet {
    calibrate::for_drive(ParameterSet::personalised(), drive)
}

/// Strength in [0.25, 4] (the paper's [0.5, 2]; [`ParameterSet::with_wide_strength`]).
fn wide_strength(drive: Drive) -> ParameterSet {
    calibrate::parameter_set(drive).with_wide_strength()
}

/// Tendon slack ±15 % and optimal fibre length ±10 % (the paper's ±5 % and ±2.5 %;
/// [`ParameterSet::with_wide_lengths`]).
fn wide_lengths(drive: Drive) -> ParameterSet {
    calibrate::parameter_set(drive).with_wide_lengths()
}

fn personalised_wide_lengths(drive: Drive) -> ParameterSet {
    personalised(drive).with_wide_lengths()
}

fn unregularised(drive: Drive) -> ParameterSet {
    personalised(drive).with_path_regularisation(0.0)
}

fn weakly_regularised(drive: Drive) -> ParameterSet {
    personalised(drive).with_path_regularisation(1.0)
}

/// Every bound widened at once: path scales (w = 1), lengths and strength: the best set,
/// [`ParameterSet::personalised_wide`] (`impulso calibrate --preset personalised-wide`).
pub fn everything_wide(drive: Drive) -> ParameterSet {
    calibrate::for_drive(ParameterSet::personalised_wide(), drive)
}

/// Row 12's set with the EMG-driven model's `C1`, `C2` and `A` per MTU over the 11 MTUs the
/// EMG drives (the paper shares one value; here each channel's MTUs get their own activation
/// dynamics and non-linearity, the nearest the model has to a per-channel excitation scale).
/// The XP-driven set is row 12's (its activation parameters are per MTU already).
fn wide_own_activation(drive: Drive) -> ParameterSet {
    match drive {
        Drive::Xp => everything_wide(drive),
        Drive::Emg => calibrate::emg_activation(
            ParameterSet::personalised_wide(),
            impulso_calibration::Assignment::PerMtu,
        ),
    }
}

/// The rows, in the table's order.
pub const CONFIGURATIONS: [Configuration; 16] = [
    Configuration {
        name: "paper (SPEC §9, 2 stances per task)",
        stances: TWO,
        set: calibrate::parameter_set,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry (path scale per MTU in [0.8, 1.2], w = 10)",
        stances: TWO,
        set: personalised,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "4 calibration stances per task",
        stances: FOUR,
        set: calibrate::parameter_set,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "wider strength bounds [0.25, 4]",
        stances: TWO,
        set: wide_strength,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "one subject per task group (walking, running)",
        stances: TWO,
        set: calibrate::parameter_set,
        grouping: Grouping::PerTaskGroup,
        delay: None,
    },
    Configuration {
        name: "wider length bounds (l_ts ±15 %, l_opt ±10 %)",
        stances: TWO,
        set: wide_lengths,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry, unregularised (w = 0)",
        stances: TWO,
        set: unregularised,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "8 calibration stances per task",
        stances: EIGHT,
        set: calibrate::parameter_set,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry + wider lengths + 8 stances",
        stances: EIGHT,
        set: personalised_wide_lengths,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry, weakly regularised (w = 1)",
        stances: TWO,
        set: weakly_regularised,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry (w = 1) + wider lengths + wider strength",
        stances: TWO,
        set: everything_wide,
        grouping: Grouping::One,
        delay: None,
    },
    Configuration {
        name: "+ geometry (w = 1) + wider lengths + wider strength, one subject per task group",
        stances: TWO,
        set: everything_wide,
        grouping: Grouping::PerTaskGroup,
        delay: None,
    },
    Configuration {
        name: "+ geometry (w = 1) + wider lengths + wider strength, one subject per task group, 4 stances",
        stances: FOUR,
        set: everything_wide,
        grouping: Grouping::PerTaskGroup,
        delay: None,
    },
    Configuration {
        name: "row 12, EMG-driven C1, C2, A per MTU (the 11 with EMG)",
        stances: TWO,
        set: wide_own_activation,
        grouping: Grouping::PerTaskGroup,
        delay: None,
    },
    Configuration {
        name: "row 12, one subject per task (walk36, walk45, run81)",
        stances: TWO,
        set: everything_wide,
        grouping: Grouping::PerTask,
        delay: None,
    },
    Configuration {
        name: "row 12, electromechanical delay 40 ms (the paper's 10 ms)",
        stances: TWO,
        set: everything_wide,
        grouping: Grouping::PerTaskGroup,
        delay: Some(impulso_calibration::PERSONALISED_WIDE_DELAY),
    },
];

/// The stances (0-based) some configuration calibrates on, sorted, without repeats.
fn used_stances() -> Vec<usize> {
    let mut used: Vec<usize> = CONFIGURATIONS
        .iter()
        .flat_map(|c| c.stances.iter().copied())
        .collect();
    used.sort_unstable();
    used.dedup();
    used
}

/// The validation stances of every row: those no configuration calibrates on.
pub fn common_validation(trial: &Trial) -> Vec<Stance> {
    let used = used_stances();
    trial
        .stances
        .iter()
        .enumerate()
        .filter(|(i, _)| !used.contains(i))
        .map(|(_, s)| *s)
        .collect()
}

/// One model of one row: out of sample on the common stances, and what its calibration did.
#[derive(Debug, Clone)]
pub struct ModelResult {
    /// Mean ± SD of R² over every task and DOF (ensemble means, as Test 3).
    pub r2: (f64, f64),
    /// Mean ± SD of NRMSD.
    pub nrmsd: (f64, f64),
    /// Per DOF: R² and NRMSD, mean over the tasks.
    pub per_dof: Vec<(String, f64, f64)>,
    /// Wall time of the model's calibrations, s (the subjects side by side).
    pub wall: f64,
    /// Each subject's calibration time, s (in the order of [`groups`]).
    pub per_subject: Vec<f64>,
    /// Coordinates, and how many ended on a bound (summed over the subjects).
    pub parameters: usize,
    /// Coordinates on a bound.
    pub at_bound: usize,
    /// In-sample mean R² over the calibration stances and DOFs (mean over the subjects).
    pub in_sample_r2: f64,
    /// Per DOF: in-sample R² (mean over the calibration stances, then over the subjects).
    pub in_sample_dofs: Vec<(String, f64)>,
    /// The geometry penalty at the end.
    pub geometry_penalty: f64,
}

/// One row.
#[derive(Debug, Clone)]
pub struct Row {
    /// The configuration's name.
    pub name: &'static str,
    /// XP-driven.
    pub xp: ModelResult,
    /// EMG-driven.
    pub emg: ModelResult,
    /// The EMG-driven subjects in the EMG-assisted mode: tracking the inverse-dynamics
    /// moments frame by frame, not a prediction (its calibration fields are the EMG-driven
    /// model's).
    pub hybrid: ModelResult,
}

/// The task groups of a grouping: the indices of the tasks each subject is calibrated and
/// validated on.
fn groups(grouping: Grouping, tasks: &[TaskData]) -> Vec<Vec<usize>> {
    match grouping {
        Grouping::One => vec![(0..tasks.len()).collect()],
        Grouping::PerTaskGroup => {
            let running = |t: &TaskData| t.trial.name.starts_with("run");
            let walking: Vec<usize> = (0..tasks.len()).filter(|&i| !running(&tasks[i])).collect();
            let run: Vec<usize> = (0..tasks.len()).filter(|&i| running(&tasks[i])).collect();
            vec![walking, run]
        }
        Grouping::PerTask => (0..tasks.len()).map(|i| vec![i]).collect(),
    }
}

/// Per task and DOF: the agreement of the ensemble means of the predicted and experimental
/// moments.
type ByTaskDof = BTreeMap<(String, String), Agreement>;

/// The inverse-dynamics moments of `task` over `validation`.
fn experimental(subject: &Subject, task: &TaskData, validation: &[Stance]) -> Result<Curves> {
    let cut = TaskData {
        trial: task.trial.clone(),
        calibration: Vec::new(),
        validation: validation.to_vec(),
    };
    pipeline::experimental(subject, &cut)
}

fn agreements(
    predicted: &Predicted,
    experimental: &Curves,
    task: &str,
    out: &mut ByTaskDof,
) -> Result<()> {
    for (d, dof) in experimental.names.iter().enumerate() {
        let p = predicted.moments.ensemble(predicted.moments.index(dof)?)?;
        let e = experimental.ensemble(d)?;
        if let Some(a) = agreement_of_means(&p, &e) {
            out.insert((task.to_string(), dof.clone()), a);
        }
    }
    Ok(())
}

/// One model of a configuration: its calibrations (one per subject) and its open-loop
/// prediction of each task's `validation` stances.
struct Predictions {
    calibrated: Vec<Calibrated>,
    /// Wall time of the calibrations, s: the subjects are calibrated side by side.
    wall: f64,
    per_task: Vec<Option<Predicted>>,
    /// The EMG-driven subjects in the EMG-assisted mode (tracking the inverse-dynamics
    /// moments), when asked for.
    hybrid: Vec<Option<Predicted>>,
}

/// The calibration stances of `configuration` in the tasks of `group`.
fn calibration_stances<'t>(
    configuration: &Configuration,
    tasks: &'t [TaskData],
    group: &[usize],
) -> Result<Vec<(&'t Trial, Vec<Stance>)>> {
    group
        .iter()
        .map(|&i| {
            let t = &tasks[i].trial;
            let cut = configuration
                .stances
                .iter()
                .map(|&k| {
                    t.stances
                        .get(k)
                        .copied()
                        .with_context(|| format!("{} has no stance {k}", t.name))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok((t, cut))
        })
        .collect()
}

/// Calibrates one subject per group of `tasks`, the groups side by side (one thread each:
/// the calibrations are independent, each deterministic for its seed, so the result is the
/// one of calibrating them one after the other).
fn calibrate_groups(
    configuration: &Configuration,
    drive: Drive,
    subject: &Subject,
    tasks: &[TaskData],
    groups: &[Vec<usize>],
    synergies: &Synergies,
    settings: &impulso_calibration::CalibrationSettings,
) -> Result<Vec<Calibrated>> {
    let set = (configuration.set)(drive);
    std::thread::scope(|scope| {
        let running: Vec<_> = groups
            .iter()
            .map(|group| {
                let set = &set;
                scope.spawn(move || {
                    let stances = calibration_stances(configuration, tasks, group)?;
                    calibrate::calibrate_on(
                        drive,
                        subject,
                        &stances,
                        set,
                        synergies,
                        settings.clone(),
                    )
                })
            })
            .collect();
        running
            .into_iter()
            .map(|h| {
                h.join()
                    .map_err(|_| anyhow::anyhow!("a calibration thread panicked"))?
            })
            .collect()
    })
}

#[allow(clippy::too_many_arguments)] // the data, the configuration and the settings
fn predict(
    configuration: &Configuration,
    drive: Drive,
    subject: &Subject,
    tasks: &[TaskData],
    synergies: &Synergies,
    prepared: &[PreparedTask],
    validation: &[Vec<Stance>],
    settings: &impulso_calibration::CalibrationSettings,
    with_hybrid: bool,
) -> Result<Predictions> {
    let mut per_task: Vec<Option<Predicted>> = tasks.iter().map(|_| None).collect();
    let mut hybrid: Vec<Option<Predicted>> = tasks.iter().map(|_| None).collect();
    let groups = groups(configuration.grouping, tasks);
    let delayed;
    let subject = match configuration.delay {
        Some(d) => {
            delayed = Subject {
                electromechanical_delay: d,
                ..subject.clone()
            };
            &delayed
        }
        None => subject,
    };
    let started = std::time::Instant::now();
    let calibrated = calibrate_groups(
        configuration,
        drive,
        subject,
        tasks,
        &groups,
        synergies,
        settings,
    )?;
    let wall = started.elapsed().as_secs_f64();
    for (group, c) in groups.iter().zip(&calibrated) {
        for &i in group {
            let own;
            let inputs = if c.subject.path_scales.is_empty() && configuration.delay.is_none() {
                &prepared[i]
            } else {
                // A personalised geometry or another delay: the trial's inputs again.
                own = pipeline::prepare(&c.subject, std::slice::from_ref(&tasks[i]), synergies)?
                    .pop()
                    .context("no prepared task")?;
                &own
            };
            let trial = match drive {
                Drive::Xp => &inputs.xp,
                Drive::Emg => &inputs.emg,
            };
            per_task[i] = Some(pipeline::open_loop(&c.subject, trial, &validation[i])?);
            if with_hybrid && drive == Drive::Emg {
                let cut = TaskData {
                    trial: tasks[i].trial.clone(),
                    calibration: Vec::new(),
                    validation: validation[i].clone(),
                };
                hybrid[i] = Some(pipeline::hybrid(&c.subject, trial, &cut)?);
            }
        }
    }
    Ok(Predictions {
        calibrated,
        wall,
        per_task,
        hybrid,
    })
}

fn summarise(by: &ByTaskDof, calibrated: &[Calibrated], wall: f64) -> Result<ModelResult> {
    let r2: Vec<f64> = by.values().map(|a| a.r2).collect();
    let nrmsd: Vec<f64> = by.values().map(|a| a.nrmsd).collect();
    let mut dofs: BTreeMap<&str, Vec<Agreement>> = BTreeMap::new();
    for ((_, dof), a) in by {
        dofs.entry(dof.as_str()).or_default().push(*a);
    }
    let per_dof = dofs
        .into_iter()
        .map(|(dof, a)| {
            let n = a.len() as f64;
            (
                dof.to_string(),
                a.iter().map(|a| a.r2).sum::<f64>() / n,
                a.iter().map(|a| a.nrmsd).sum::<f64>() / n,
            )
        })
        .collect();
    let n = calibrated.len() as f64;
    let mut in_sample: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for c in calibrated {
        for (dof, a) in &c.in_sample {
            in_sample.entry(dof.as_str()).or_default().push(a.r2);
        }
    }
    let in_sample_dofs = in_sample
        .into_iter()
        .map(|(dof, r2)| (dof.to_string(), r2.iter().sum::<f64>() / r2.len() as f64))
        .collect();
    Ok(ModelResult {
        in_sample_dofs,
        r2: mean_sd(&r2)?,
        nrmsd: mean_sd(&nrmsd)?,
        per_dof,
        wall,
        per_subject: calibrated.iter().map(|c| c.seconds).collect(),
        parameters: calibrated.iter().map(|c| c.parameters).sum(),
        at_bound: calibrated.iter().map(|c| c.at_bound).sum(),
        in_sample_r2: calibrated
            .iter()
            .map(|c| c.in_sample.iter().map(|(_, a)| a.r2).sum::<f64>() / c.in_sample.len() as f64)
            .sum::<f64>()
            / n,
        // + 0.0: an empty sum is −0.0.
        geometry_penalty: calibrated.iter().map(|c| c.geometry_penalty).sum::<f64>() + 0.0,
    })
}

/// Calibrates both models of `configuration` and validates them on each task's `validation`
/// stances (`prepared`: the generic subject's inputs, used when the geometry is the model's).
pub fn run_configuration(
    configuration: &Configuration,
    subject: &Subject,
    tasks: &[TaskData],
    synergies: &Synergies,
    prepared: &[PreparedTask],
    validation: &[Vec<Stance>],
    mode: Mode,
) -> Result<Row> {
    let mut results = Vec::new();
    let mut hybrid = None;
    for drive in [Drive::Xp, Drive::Emg] {
        let p = predict(
            configuration,
            drive,
            subject,
            tasks,
            synergies,
            prepared,
            validation,
            &settings(mode),
            true,
        )?;
        let mut by = ByTaskDof::new();
        let mut by_hybrid = ByTaskDof::new();
        for (i, (task, stances)) in tasks.iter().zip(validation).enumerate() {
            let predicted = p.per_task[i].as_ref().context("a task was not predicted")?;
            let e = experimental(subject, task, stances)?;
            agreements(predicted, &e, &task.trial.name, &mut by)?;
            if let Some(h) = &p.hybrid[i] {
                agreements(h, &e, &task.trial.name, &mut by_hybrid)?;
            }
        }
        results.push(summarise(&by, &p.calibrated, p.wall)?);
        if drive == Drive::Emg {
            hybrid = Some(summarise(&by_hybrid, &p.calibrated, p.wall)?);
        }
    }
    let emg = results.pop().context("no EMG-driven result")?;
    let xp = results.pop().context("no XP-driven result")?;
    Ok(Row {
        name: configuration.name,
        xp,
        emg,
        hybrid: hybrid.context("no EMG-assisted result")?,
    })
}

/// The configuration `cargo xtask validate` (full) reports as its second row in Tests 3 and
/// 4: the best out of sample in the ablation (docs/validation.md), row 16: the wide set
/// with its 40 ms delay (`impulso calibrate --preset personalised-wide`), one subject per
/// task group.
pub const BEST: Configuration = CONFIGURATIONS[15];

/// The best configuration ([`BEST`]), both models calibrated with the validation's settings,
/// run open loop on each task's validation stances that it does not calibrate on: the curves
/// (no EMG-assisted run: its field is left empty) and the calibration times (XP, EMG).
pub fn best_curves(
    subject: &Subject,
    tasks: &[TaskData],
    synergies: &Synergies,
    prepared: &[PreparedTask],
    mode: Mode,
) -> Result<(Vec<TaskCurves>, (f64, f64))> {
    let validation: Vec<Vec<Stance>> = tasks
        .iter()
        .map(|t| {
            let own: Vec<Stance> = BEST
                .stances
                .iter()
                .filter_map(|&k| t.trial.stances.get(k).copied())
                .collect();
            t.validation
                .iter()
                .copied()
                .filter(|s| !own.contains(s))
                .collect()
        })
        .collect();
    let settings = calibrate::settings(mode);
    let run = |drive| {
        predict(
            &BEST,
            drive,
            subject,
            tasks,
            synergies,
            prepared,
            &validation,
            &settings,
            false,
        )
    };
    let (xp, emg) = (run(Drive::Xp)?, run(Drive::Emg)?);
    let times = (xp.wall, emg.wall);
    let mut curves = Vec::new();
    for (i, task) in tasks.iter().enumerate() {
        let pick = |p: &Predictions| p.per_task[i].clone().context("a task was not predicted");
        let xp = pick(&xp)?;
        curves.push(TaskCurves {
            task: task.trial.name.clone(),
            experimental: experimental(subject, task, &validation[i])?,
            hybrid: Predicted {
                moments: Curves::new(xp.moments.names.clone()),
                activations: Curves::new(xp.activations.names.clone()),
            },
            xp,
            emg: pick(&emg)?,
        });
    }
    Ok((curves, times))
}

/// The annealing settings of every row: the validation's of `mode`, on one chain (the full
/// validation runs two; one halves the time of the nine pairs on this 2-core machine).
pub fn settings(mode: Mode) -> impulso_calibration::CalibrationSettings {
    impulso_calibration::CalibrationSettings {
        chains: 1,
        ..calibrate::settings(mode)
    }
}

/// Calibration times, `65 + 70`.
fn seconds(per_subject: &[f64]) -> String {
    let each: Vec<String> = per_subject.iter().map(|s| format!("{s:.0}")).collect();
    each.join(" + ")
}

fn pm(v: (f64, f64)) -> String {
    format!("{:.3} ± {:.2}", v.0, v.1)
}

/// Runs every configuration (or the `only` rows, 1-based) and reports the tables (printed,
/// and under `target/validation-ablation/`: not inside `target/validation/`, which a
/// validation run empties).
pub fn run(mode: Mode, only: Option<&[usize]>) -> Result<()> {
    let chosen: Vec<(usize, &Configuration)> = match only {
        None => CONFIGURATIONS.iter().enumerate().collect(),
        Some(rows) => rows
            .iter()
            .map(|&r| {
                r.checked_sub(1)
                    .and_then(|i| CONFIGURATIONS.get(i).map(|c| (i, c)))
                    .with_context(|| format!("--rows: no row {r} (1 to {})", CONFIGURATIONS.len()))
            })
            .collect::<Result<_>>()?,
    };
    let root = super::data::root();
    let out = root.join("target/validation-ablation");
    let mut report = Report::new(
        &out,
        format!(
            "Impulso ablation ({}) on fixtures/ceinmsrt-lowerlimb",
            mode.name()
        ),
    )?;
    let tasks = super::data::load_tasks(false)?;
    let validation: Vec<Vec<Stance>> = tasks
        .iter()
        .map(|t| {
            let all = common_validation(&t.trial);
            match mode {
                Mode::Full => all,
                Mode::Quick => all.into_iter().step_by(8).collect(),
            }
        })
        .collect();
    let n_validation: usize = validation.iter().map(Vec::len).sum();
    let synergies = super::synergies::run(&tasks, mode, &mut report)?;
    let subject = pipeline::generic_subject(&mut report)?;
    let prepared = pipeline::prepare(&subject, &tasks, &synergies)?;
    report.section("Ablation: what moves the predicted moments");
    let mut rows = Vec::new();
    for (n, &(i, c)) in chosen.iter().enumerate() {
        progress("ablation", n, chosen.len());
        eprintln!("\n== row {}: {}", i + 1, c.name);
        let row = run_configuration(
            c,
            &subject,
            &tasks,
            &synergies,
            &prepared,
            &validation,
            mode,
        )?;
        println!(
            "row {}: {}: XP R² {} NRMSD {} ({:.1} s wall; {}), EMG R² {} NRMSD {} ({:.1} s wall; {})",
            i + 1,
            row.name,
            pm(row.xp.r2),
            pm(row.xp.nrmsd),
            row.xp.wall,
            seconds(&row.xp.per_subject),
            pm(row.emg.r2),
            pm(row.emg.nrmsd),
            row.emg.wall,
            seconds(&row.emg.per_subject)
        );
        rows.push((i, row));
    }
    let mut t = Table::new(
        "ablation",
        format!(
            "Out of sample on the {n_validation} stances no row calibrates on: mean ± SD of R² and NRMSD over 3 tasks × 6 DOFs (ensemble means, as Test 3)"
        ),
        &[
            "configuration",
            "XP R²",
            "XP NRMSD",
            "EMG R²",
            "EMG NRMSD",
            "calibration wall s (XP + EMG)",
            "per subject s (XP; EMG)",
            "on a bound (XP; EMG)",
            "in-sample R² (XP; EMG)",
            "geometry penalty (XP; EMG)",
        ],
    );
    for (i, r) in &rows {
        t.row(vec![
            format!("{}. {}", i + 1, r.name),
            pm(r.xp.r2),
            pm(r.xp.nrmsd),
            pm(r.emg.r2),
            pm(r.emg.nrmsd),
            format!("{:.0} + {:.0}", r.xp.wall, r.emg.wall),
            format!(
                "{}; {}",
                seconds(&r.xp.per_subject),
                seconds(&r.emg.per_subject)
            ),
            format!(
                "{}/{}; {}/{}",
                r.xp.at_bound, r.xp.parameters, r.emg.at_bound, r.emg.parameters
            ),
            format!("{:.2}; {:.2}", r.xp.in_sample_r2, r.emg.in_sample_r2),
            format!(
                "{:.2}; {:.2}",
                r.xp.geometry_penalty, r.emg.geometry_penalty
            ),
        ]);
    }
    println!("\n{}", t.to_markdown());
    report.table(t)?;
    let Some((_, first)) = rows.first() else {
        return Ok(());
    };
    let mut header = vec!["configuration".to_string()];
    for (dof, ..) in &first.xp.per_dof {
        header.push(format!("{dof} XP; EMG"));
    }
    let mut t = Table::new(
        "ablation_dofs",
        "Per DOF: out-of-sample R² (mean over the tasks), XP-driven; EMG-driven",
        &header,
    );
    for (i, r) in &rows {
        let mut row = vec![format!("{}. {}", i + 1, r.name)];
        for ((_, a, _), (_, b, _)) in r.xp.per_dof.iter().zip(&r.emg.per_dof) {
            row.push(format!("{a:.2}; {b:.2}"));
        }
        t.row(row);
    }
    println!("\n{}", t.to_markdown());
    report.table(t)?;
    let mut hybrid_header = vec!["configuration".to_string()];
    for (dof, ..) in &first.hybrid.per_dof {
        hybrid_header.push(dof.clone());
    }
    hybrid_header.push("mean (R²; NRMSD)".to_string());
    let mut t = Table::new(
        "ablation_dofs_hybrid",
        "Per DOF: R² of the EMG-assisted model (the EMG-driven subjects tracking inverse dynamics, 23 MTUs synthesised; not a prediction) on the same stances, mean over the tasks; last column: mean ± SD over the 18 comparisons, R²; NRMSD",
        &hybrid_header,
    );
    for (i, r) in &rows {
        let mut row = vec![format!("{}. {}", i + 1, r.name)];
        for (_, a, _) in &r.hybrid.per_dof {
            row.push(format!("{a:.2}"));
        }
        row.push(format!("{}; {}", pm(r.hybrid.r2), pm(r.hybrid.nrmsd)));
        t.row(row);
    }
    println!("\n{}", t.to_markdown());
    report.table(t)?;
    let mut t = Table::new(
        "ablation_dofs_in_sample",
        "Per DOF: in-sample R² on the calibration stances (mean over the stances and subjects), XP-driven; EMG-driven",
        &header,
    );
    for (i, r) in &rows {
        let mut row = vec![format!("{}. {}", i + 1, r.name)];
        for ((_, a), (_, b)) in r.xp.in_sample_dofs.iter().zip(&r.emg.in_sample_dofs) {
            row.push(format!("{a:.2}; {b:.2}"));
        }
        t.row(row);
    }
    println!("\n{}", t.to_markdown());
    report.table(t)?;
    report.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use impulso_calibration::{Assignment, ParameterSpec, Quantity, Range};

    /// Row 1 is the paper's split; every row is validated on the stances none calibrates on
    /// (the full run's 175 less 3 × 6 = 157, as docs/validation.md says); the second row of
    /// `cargo xtask validate` calibrates on the paper's stances, so it predicts all 175.
    #[test]
    fn rows_share_one_out_of_sample_set_and_the_best_keeps_the_papers_stances() {
        let used = used_stances();
        assert_eq!(used, EIGHT);
        let paper = super::super::data::CALIBRATION_STANCES;
        assert_eq!(CONFIGURATIONS[0].stances, paper);
        assert_eq!(BEST.stances, paper);
        assert_eq!(used.len() - paper.len(), 6);
        for c in &CONFIGURATIONS {
            assert!(c.stances.iter().all(|k| used.contains(k)), "{}", c.name);
        }
    }

    /// The sets say what their names say.
    #[test]
    fn the_sets_widen_what_they_name() {
        let range = |set: &ParameterSet, q: Quantity| {
            set.parameters
                .iter()
                .find(|p| p.quantity == q)
                .map(|p| (p.range, p.regularisation))
        };
        for drive in [Drive::Xp, Drive::Emg] {
            let paper = calibrate::parameter_set(drive);
            assert_eq!(range(&paper, Quantity::PathScale), None);
            let wide = everything_wide(drive);
            assert_eq!(
                range(&wide, Quantity::Strength),
                Some((Range::Absolute([0.25, 4.0]), None))
            );
            assert_eq!(
                range(&wide, Quantity::TendonSlackLength),
                Some((Range::Relative([0.85, 1.15]), None))
            );
            assert_eq!(
                range(&wide, Quantity::PathScale),
                Some((Range::Absolute([0.8, 1.2]), Some(1.0)))
            );
            assert_eq!(
                range(&unregularised(drive), Quantity::PathScale).map(|r| r.1),
                Some(Some(0.0))
            );
            // Everything else is the paper's.
            assert_eq!(
                wide.parameters.len(),
                paper.parameters.len() + 1,
                "{drive:?}"
            );
            // Entry for entry the set row 12 was built with before it became a preset: the
            // drive's paper set, the path scale appended, then the three ranges.
            let mut before = paper.clone();
            before.parameters.push(ParameterSpec {
                regularisation: Some(1.0),
                ..ParameterSpec::new(
                    Quantity::PathScale,
                    Assignment::PerMtu,
                    Range::Absolute([0.8, 1.2]),
                )
            });
            for p in &mut before.parameters {
                match p.quantity {
                    Quantity::TendonSlackLength => p.range = Range::Relative([0.85, 1.15]),
                    Quantity::OptimalFiberLength => p.range = Range::Relative([0.9, 1.1]),
                    Quantity::Strength => p.range = Range::Absolute([0.25, 4.0]),
                    _ => {}
                }
            }
            assert_eq!(wide, before, "{drive:?}");
            // Row 14: the EMG-driven activation parameters per MTU, nothing else changed.
            let own = wide_own_activation(drive);
            for (a, b) in own.parameters.iter().zip(&wide.parameters) {
                let activation = matches!(
                    a.quantity,
                    Quantity::C1 | Quantity::C2 | Quantity::ShapeFactor
                );
                assert_eq!(a == b, drive == Drive::Xp || !activation, "{}", a.quantity);
                if activation {
                    assert_eq!(a.assignment, Assignment::PerMtu);
                    assert_eq!(a.mtus, b.mtus);
                }
            }
        }
    }
}
