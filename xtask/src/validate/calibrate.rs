//! Item 3: both models calibrated on the calibration stances (two per task) by simulated
//! annealing (`impulso-calibration`, SPEC §9's objective and parameter set), and the report of
//! what the calibration did.
//!
//! * XP-driven: per MTU C1, C2, A, tendon slack length (±5 %), optimal fibre length (±2.5 %),
//!   strength by the eleven functional groups, as the paper.
//! * EMG-driven: the paper uses one C1, C2 and A for all MTUs ("a global transformation"); here
//!   they are shared by the eleven MTUs the EMG drives (the others have no excitation, their
//!   activation parameters do nothing), the rest as the XP-driven model.

use std::time::Instant;

use anyhow::{Context, Result};
use impulso_calibration::{
    Assignment, CalibrationProblem, CalibrationSettings, ParameterSet, Quantity, RunControl,
    RunProgress, Window,
};
use impulso_core::{Agreement, Stance, Trial};
use impulso_model::{EmgDrive, ExcitationDrive, OutsideStance, Subject, XpStanceDrive};

use super::Mode;
use super::data::TaskData;
use super::pipeline::{Drive, dof_short_names, emg_mapping};
use super::report::Report;
use super::synergies::Synergies;
use super::table::Table;

/// Seconds simulated before each calibration stance and not scored: the activation filter
/// and the fibre-length history settle there.
pub const LEAD_IN: f64 = 0.3;

/// A calibrated model and what its calibration did.
pub struct Calibrated {
    /// The calibrated subject.
    pub subject: Subject,
    /// Wall time of the annealing, s.
    pub seconds: f64,
    /// Objective evaluations.
    pub evaluations: u64,
    /// Calibrated parameters.
    pub parameters: usize,
    /// Objective at the start and at the end.
    pub objective: (f64, f64),
    /// How the run ended.
    pub status: String,
    /// In-sample agreement on the calibration stances: DOF → mean over the stances.
    pub in_sample: Vec<(String, Agreement)>,
    /// Coordinates that ended on a bound (within 0.1 % of their range).
    pub at_bound: usize,
    /// The geometry penalty at the end (0 without path scales).
    pub geometry_penalty: f64,
}

/// The annealing settings of each mode.
pub fn settings(mode: Mode) -> CalibrationSettings {
    let recommended = CalibrationSettings::recommended();
    let mut anneal = recommended.anneal.clone();
    anneal.max_evaluations = mode.pick(QUICK_BUDGET, FULL_BUDGET);
    CalibrationSettings {
        anneal,
        chains: mode.pick(1, 2),
        ..recommended
    }
}

/// Evaluations per chain in `--quick` mode.
pub const QUICK_BUDGET: u64 = 30_000;
/// Evaluations per chain in a full run.
pub const FULL_BUDGET: u64 = 150_000;

/// The paper's parameter set for `drive` (SPEC §9; the EMG-driven model's activation
/// parameters global over the MTUs the EMG drives).
pub fn parameter_set(drive: Drive) -> ParameterSet {
    for_drive(ParameterSet::sartori2013(), drive)
}

/// `set` as `drive`'s model calibrates it: unchanged for the XP-driven model; for the
/// EMG-driven one, `C1`, `C2` and `A` one global value over the MTUs the EMG drives (the
/// paper's "same values … for all MTUs"; the others have no excitation).
pub fn for_drive(set: ParameterSet, drive: Drive) -> ParameterSet {
    match drive {
        Drive::Xp => set,
        Drive::Emg => emg_activation(set, Assignment::Global),
    }
}

/// `set` with `C1`, `C2` and `A` calibrated only for the MTUs the EMG drives, shared as
/// `assignment` says.
pub fn emg_activation(set: ParameterSet, assignment: Assignment) -> ParameterSet {
    let driven: Vec<String> = emg_mapping().mtus.into_iter().map(|m| m.mtu).collect();
    ParameterSet {
        parameters: set
            .parameters
            .into_iter()
            .map(|p| match p.quantity {
                Quantity::C1 | Quantity::C2 | Quantity::ShapeFactor => {
                    let mut p = p.only(driven.clone());
                    p.assignment = assignment.clone();
                    p
                }
                _ => p,
            })
            .collect(),
    }
}

/// The calibration stances of one model: each trial with the stances cut from it.
pub type Stances<'t> = [(&'t Trial, Vec<Stance>)];

/// The calibration problem of one model on `stances`.
fn problem<'s>(
    drive: Drive,
    subject: &'s Subject,
    stances: &Stances<'_>,
    synergies: &Synergies,
) -> Result<CalibrationProblem<'s>> {
    let mut problem = CalibrationProblem::new(subject, &subject.dofs);
    for (trial, cut) in stances {
        for (i, stance) in cut.iter().enumerate() {
            let mut excitation: Box<dyn ExcitationDrive> = match drive {
                Drive::Xp => Box::new(XpStanceDrive::new(
                    subject,
                    synergies.primitives.clone(),
                    &synergies.mapping,
                    vec![*stance],
                    OutsideStance::Hold,
                )?),
                Drive::Emg => Box::new(EmgDrive::new(
                    subject,
                    trial.emg.clone().context("no EMG")?,
                    &emg_mapping(),
                )?),
            };
            let window = Window {
                start: stance.start,
                end: stance.end,
                lead_in: LEAD_IN,
            };
            let name = format!("{} calibration stance {}", trial.name, i + 1);
            problem.add_window(name, trial, window, excitation.as_mut())?;
        }
    }
    Ok(problem)
}

/// Calibrates one model on the calibration stances of every task with the paper's set.
pub fn calibrate(
    drive: Drive,
    subject: &Subject,
    tasks: &[TaskData],
    synergies: &Synergies,
    mode: Mode,
) -> Result<Calibrated> {
    let stances: Vec<(&Trial, Vec<Stance>)> = tasks
        .iter()
        .map(|t| (&t.trial, t.calibration.clone()))
        .collect();
    calibrate_on(
        drive,
        subject,
        &stances,
        &parameter_set(drive),
        synergies,
        settings(mode),
    )
}

/// Calibrates one model on `stances` with the parameter set `set`.
pub fn calibrate_on(
    drive: Drive,
    subject: &Subject,
    stances: &Stances<'_>,
    set: &ParameterSet,
    synergies: &Synergies,
    settings: CalibrationSettings,
) -> Result<Calibrated> {
    let problem = problem(drive, subject, stances, synergies)?;
    let scores = problem.scores();
    let layout = problem.layout(set)?;
    let parameters = layout.len();
    let mut calibration = problem.calibration(layout, settings)?;
    let start = calibration.layout().start();
    let before = calibration.evaluate(&start)?;
    let label = drive.label();
    let mut progress = |p: &RunProgress| {
        super::progress(
            &format!(
                "calibrating the {label} model (objective {:.3})",
                p.best_value
            ),
            p.evaluations as usize,
            p.max_evaluations as usize,
        )
    };
    let started = Instant::now();
    let outcome = calibration.run(&mut RunControl::new().with_progress(&mut progress))?;
    let seconds = started.elapsed().as_secs_f64();
    eprintln!();
    let layout = calibration.layout();
    let calibrated = layout.calibrated_subject(&outcome.best, subject)?;
    let at_bound = layout
        .describe(&outcome.best)
        .iter()
        .filter(|c| c.at_bound)
        .count();
    let geometry_penalty = layout.geometry_penalty(&layout.values(&outcome.best));
    let moments = calibration.moments(&outcome.best)?;
    let short = dof_short_names(subject);
    let mut in_sample = Vec::new();
    for (d, dof) in short.iter().enumerate() {
        let per_trial: Vec<Agreement> = moments
            .iter()
            .zip(&scores)
            .filter_map(|(m, s)| Agreement::between(&m[d], s.experimental(d)).ok())
            .collect();
        if per_trial.is_empty() {
            continue;
        }
        let n = per_trial.len() as f64;
        in_sample.push((
            dof.clone(),
            Agreement {
                r2: per_trial.iter().map(|a| a.r2).sum::<f64>() / n,
                nrmsd: per_trial.iter().map(|a| a.nrmsd).sum::<f64>() / n,
            },
        ));
    }
    Ok(Calibrated {
        subject: calibrated,
        seconds,
        evaluations: outcome.evaluations,
        parameters,
        objective: (before, outcome.best_value),
        status: format!("{:?}", outcome.status),
        in_sample,
        at_bound,
        geometry_penalty,
    })
}

/// Reports both calibrations.
pub fn report(xp: &Calibrated, emg: &Calibrated, mode: Mode, report: &mut Report) -> Result<()> {
    let s = settings(mode);
    report.text(format!(
        "Calibration: simulated annealing (Corana/Goffe, impulso-anneal) of SPEC §9's objective \
         (Σ over stances and the 6 DOFs of RMSE/SD plus the fibre-length penalty) on the 6 \
         calibration stances ({} s lead-in each), T0 {}, r_T {}, N_S {}, N_T {}, {} chain(s) of \
         at most {} evaluations, seed {}.",
        LEAD_IN,
        s.anneal.initial_temperature,
        s.anneal.temperature_reduction,
        s.anneal.cycles_per_step_adjustment,
        s.anneal.step_adjustments_per_temperature,
        s.chains,
        s.anneal.max_evaluations,
        s.seed
    ));
    let mut t = Table::new(
        "calibration",
        "Calibration of the two models",
        &[
            "model",
            "parameters",
            "evaluations",
            "objective before → after",
            "wall time",
            "per evaluation",
            "ended",
        ],
    );
    for (name, c) in [("XP-driven", xp), ("EMG-driven", emg)] {
        t.row(vec![
            name.into(),
            c.parameters.to_string(),
            c.evaluations.to_string(),
            format!("{:.3} → {:.3}", c.objective.0, c.objective.1),
            format!("{:.1} s", c.seconds),
            format!("{:.3} ms", 1e3 * c.seconds / c.evaluations.max(1) as f64),
            c.status.clone(),
        ]);
    }
    report.table(t)?;
    let mut t = Table::new(
        "calibration_in_sample",
        "Calibration stances (in-sample): mean R²/NRMSD over the 6 stances",
        &["DOF", "XP-driven", "EMG-driven"],
    );
    for ((dof, a), (_, b)) in xp.in_sample.iter().zip(&emg.in_sample) {
        t.row(vec![
            dof.clone(),
            super::curves::cell(Some(*a)),
            super::curves::cell(Some(*b)),
        ]);
    }
    t.note("Frames of each calibration stance as the objective scores them (not time-normalised). The validation below is on other stances.");
    report.table(t)?;
    let mut t = Table::new(
        "calibration_strength",
        "Calibrated strength coefficients",
        &["group", "XP-driven", "EMG-driven"],
    );
    for g in &xp.subject.strength_groups {
        let strength = |s: &Subject| {
            g.mtus
                .first()
                .and_then(|m| s.mtu_index(m))
                .map_or_else(|| "–".to_string(), |i| format!("{:.2}", s.mtus[i].strength))
        };
        t.row(vec![
            g.name.clone(),
            strength(&xp.subject),
            strength(&emg.subject),
        ]);
    }
    t.note("range [0.5, 2]; a value at a bound means the generic model could not match the moments within it.");
    report.table(t)?;
    Ok(())
}
