//! The models of SPEC §10: the generic gait2392 subject (34 MTUs, 6 DOFs, kinematics fitted
//! from the bundled `.osim`), its two drives (EMG as the CEINMS-RT subject maps the nine
//! channels; the primitives of Test 1 through their modules), the prepared trials, and the
//! open-loop runs that give the per-stance curves of Tests 2–4.

use std::time::Instant;

use anyhow::{Context, Result};
use impulso_core::ids::gait2392;
use impulso_core::normalize::{STANCE_POINTS, time_normalize};
use impulso_core::{Stance, TimeSeries};
use impulso_model::{
    CurveChoice, EmgDrive, EmgMapping, HybridRoles, HybridWeights, Model, ModelOptions,
    OsimSubjectOptions, OutsideStance, PreparedTrial, Quantity, Subject, TrialGeometry,
    XpStanceDrive, subject_from_osim,
};

use super::curves::{Curves, Predicted, TaskCurves};
use super::data::{TaskData, root};
use super::report::Report;
use super::synergies::Synergies;

/// The bundled generic model.
pub const OSIM: &str = "fixtures/models/gait2392_thelen2003muscle.osim";

/// The two drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Excitation primitives through their modules.
    Xp,
    /// EMG envelopes, as CEINMS-RT maps them.
    Emg,
}

impl Drive {
    /// For reports.
    pub fn label(self) -> &'static str {
        match self {
            Drive::Xp => "XP-driven",
            Drive::Emg => "EMG-driven",
        }
    }
}

/// The generic subject, fitted from the `.osim`.
pub fn generic_subject(report: &mut Report) -> Result<Subject> {
    let path = root().join(OSIM);
    let started = Instant::now();
    let model = impulso_osim::Model::from_file(&path)?;
    // The paper's model: CEINMS's curves (the .osim's own are Thelen2003).
    let options = OsimSubjectOptions {
        curves: CurveChoice::Ceinms,
        ..OsimSubjectOptions::default()
    };
    let (subject, notes) = subject_from_osim(&model, &options, &|done, total| {
        super::progress("sampling the .osim paths", done, total)
    })
    .with_context(|| format!("building the subject from {}", path.display()))?;
    report.text(format!(
        "Subject: generic gait2392 ({OSIM}), {} MTUs, {} DOFs, elastic-equilibrium tendons, \
         kinematics fitted from the exact .osim paths in {:.1} s ({} notes). Not scaled to \
         subject 06: the CEINMS-RT files of this subject use the generic parameters and \
         generic-model splines too (see docs/validation.md for what this costs).",
        subject.mtus.len(),
        subject.dofs.len(),
        started.elapsed().as_secs_f64(),
        notes.len()
    ));
    Ok(subject)
}

/// The CEINMS-RT subject's excitation generator: each of the nine channels drives its MTU,
/// `bifemlh` also `bifemsh`, `vas_int` = ½ `vas_med` + ½ `vas_lat`; the other 23 MTUs get no
/// excitation (fixtures/ceinms-reference/inputs/excitationGenerator.xml), as the mapping file
/// users pass to `impulso run --emg-mapping`: `fixtures/ceinmsrt-lowerlimb/emg_mapping.json`.
pub fn emg_mapping() -> EmgMapping {
    EmgMapping::from_json(include_str!(
        "../../../fixtures/ceinmsrt-lowerlimb/emg_mapping.json"
    ))
    .expect("the bundled EMG mapping is valid JSON (checked by the tests)")
}

/// One task's whole trial prepared for both drives.
pub struct PreparedTask {
    /// XP-driven inputs.
    pub xp: PreparedTrial,
    /// EMG-driven inputs.
    pub emg: PreparedTrial,
}

/// Geometry and excitations of every task, for both drives (the geometry depends on
/// the kinematics only, which calibration does not change).
pub fn prepare(
    subject: &Subject,
    tasks: &[TaskData],
    synergies: &Synergies,
) -> Result<Vec<PreparedTask>> {
    tasks
        .iter()
        .map(|t| {
            let geometry = TrialGeometry::from_angles(subject, &t.trial.angles)
                .with_context(|| format!("{}: MTU geometry", t.trial.name))?;
            let emg = t.trial.emg.clone().context("no EMG")?;
            let mut emg_drive = EmgDrive::new(subject, emg, &emg_mapping())?;
            let emg = PreparedTrial::new(subject, geometry.clone(), &mut emg_drive)?;
            let mut xp_drive = XpStanceDrive::new(
                subject,
                synergies.primitives.clone(),
                &synergies.mapping,
                t.trial.stances.clone(),
                OutsideStance::Hold,
            )?;
            let xp = PreparedTrial::new(subject, geometry, &mut xp_drive)?;
            Ok(PreparedTask { xp, emg })
        })
        .collect()
}

/// The columns `names` of `series` over each stance, time-normalised.
pub fn normalised(series: &TimeSeries, names: &[String], stances: &[Stance]) -> Result<Curves> {
    let mut curves = Curves::new(names.to_vec());
    let selected = series.select(names)?;
    for &s in stances {
        let cycle = time_normalize(&selected, s, STANCE_POINTS)?;
        curves.push_stance(cycle.columns().to_vec())?;
    }
    Ok(curves)
}

/// The paper's short names of the subject's DOFs.
pub fn dof_short_names(subject: &Subject) -> Vec<String> {
    subject
        .dofs
        .iter()
        .map(|d| {
            gait2392::DOFS
                .iter()
                .find(|x| x.0 == d)
                .map_or_else(|| d.clone(), |x| x.1.to_string())
        })
        .collect()
}

/// Runs one calibrated model open loop over a whole task and cuts out the validation stances.
pub fn open_loop(
    subject: &Subject,
    trial: &PreparedTrial,
    validation: &[Stance],
) -> Result<Predicted> {
    let model = Model::for_trial(subject, trial, ModelOptions::default())?;
    let out = model.simulate(trial)?;
    let mut moments = out.moments_series()?;
    let short = dof_short_names(subject);
    for (from, to) in subject.dofs.iter().zip(&short) {
        moments.rename(from, to.as_str())?;
    }
    let activations = out.series(Quantity::Activation)?;
    let mtus: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    Ok(Predicted {
        moments: normalised(&moments, &short, validation)?,
        activations: normalised(&activations, &mtus, validation)?,
    })
}

/// The EMG-assisted model's weights `α`, `β`, `γ`: those of CEINMS's hybrid reference case
/// (`fixtures/ceinms-reference/inputs/exec_hyb_stiff_on.xml`); docs/validation.md argues them.
pub const HYBRID_WEIGHTS: (f64, f64, f64) = (1.0, 2.0, 10.0);

/// Seconds of the trial run before each validation stance, so that the hybrid state (filters,
/// fibre history) at foot strike does not start from rest.
pub const HYBRID_LEAD_IN: f64 = 0.5;

/// The EMG-assisted model: the MTUs the EMG mapping drives adjusted, the others synthesised.
pub fn hybrid_roles(subject: &Subject) -> Result<HybridRoles> {
    let mapping = emg_mapping();
    let names: Vec<&str> = subject.mtus.iter().map(|m| m.name.as_str()).collect();
    let adjusted: Vec<&str> = mapping.mtus.iter().map(|m| m.mtu.as_str()).collect();
    let synthesised: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| !adjusted.contains(n))
        .collect();
    Ok(HybridRoles::new(&names, &synthesised, &adjusted)?)
}

/// The calibrated EMG-driven subject run in the EMG-assisted mode on each validation stance
/// (from [`HYBRID_LEAD_IN`] before it to its end), tracking the task's inverse-dynamics
/// moments.
pub fn hybrid(subject: &Subject, trial: &PreparedTrial, task: &TaskData) -> Result<Predicted> {
    let model = Model::for_trial(subject, trial, ModelOptions::default())?;
    let moments = task
        .trial
        .moments
        .as_ref()
        .with_context(|| format!("{} has no inverse-dynamics moments", task.trial.name))?;
    let (alpha, beta, gamma) = HYBRID_WEIGHTS;
    let weights = HybridWeights::new(alpha, beta, gamma)?;
    let roles = hybrid_roles(subject)?;
    let short = dof_short_names(subject);
    let mtus: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    let mut predicted = Predicted {
        moments: Curves::new(short.clone()),
        activations: Curves::new(mtus.clone()),
    };
    let time = trial.time();
    for stance in &task.validation {
        let start = time.partition_point(|&t| t < stance.start - HYBRID_LEAD_IN);
        let end = time.partition_point(|&t| t <= stance.end) + 1;
        let window = trial.slice(start, end.min(time.len()))?;
        let out = model.simulate_hybrid(&window, moments, roles.clone(), weights)?;
        let mut m = out.output.moments_series()?;
        for (from, to) in subject.dofs.iter().zip(&short) {
            m.rename(from, to.as_str())?;
        }
        let one = std::slice::from_ref(stance);
        predicted.moments.extend(&normalised(&m, &short, one)?)?;
        let a = out.output.series(Quantity::Activation)?;
        predicted.activations.extend(&normalised(&a, &mtus, one)?)?;
    }
    Ok(predicted)
}

/// The experimental moments of the validation stances, DOFs by their short names.
pub fn experimental(subject: &Subject, task: &TaskData) -> Result<Curves> {
    let mut moments = task
        .trial
        .moments
        .clone()
        .with_context(|| format!("{} has no inverse-dynamics moments", task.trial.name))?
        .select(&subject.dofs)?;
    let short = dof_short_names(subject);
    for (from, to) in subject.dofs.iter().zip(&short) {
        moments.rename(from, to.as_str())?;
    }
    normalised(&moments, &short, &task.validation)
}

/// Both calibrated models open loop on every validation stance of every task, and the
/// EMG-driven one in the EMG-assisted mode.
pub fn validate(
    xp: &Subject,
    emg: &Subject,
    tasks: &[TaskData],
    prepared: &[PreparedTask],
) -> Result<Vec<TaskCurves>> {
    tasks
        .iter()
        .zip(prepared)
        .map(|(t, p)| {
            eprint!("\r   open loop: {}   ", t.trial.name);
            Ok(TaskCurves {
                task: t.trial.name.clone(),
                experimental: experimental(xp, t)?,
                xp: open_loop(xp, &p.xp, &t.validation)?,
                emg: open_loop(emg, &p.emg, &t.validation)?,
                hybrid: hybrid(emg, &p.emg, t)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_emg_mapping_is_ceinms_rts_excitation_generator() {
        let mapping = emg_mapping();
        assert_eq!(mapping.mtus.len(), 11);
        let vas_int = mapping
            .mtus
            .iter()
            .find(|m| m.mtu == "vas_int_r")
            .expect("vas_int_r is driven");
        let weights: Vec<(&str, f64)> = vas_int
            .channels
            .iter()
            .map(|c| (c.channel.as_str(), c.weight))
            .collect();
        assert_eq!(weights, [("vas_med_r", 0.5), ("vas_lat_r", 0.5)]);
    }
}
