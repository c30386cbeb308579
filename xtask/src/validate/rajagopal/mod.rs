//! `cargo xtask validate --dataset rajagopal-walk` (issue 17, item 4, first part): the scaled
//! Rajagopal subject (`fixtures/osim/wrap/subject_scaled_walk.osim`, its own Millard2012
//! curves, its 40 right-leg MTUs, 5 DOFs) on its walking trial (`fixtures/rajagopal-walk/`),
//! EMG-driven by envelopes of its raw EMG, with a two-fold validation over the trial's two
//! right stances: calibrate on one stance, run open loop over the whole trial, score the other
//! (and the reverse). Writes `target/validation-rajagopal-walk/report.md`.
//!
//! The EMG is the raw 2 kHz recording through `impulso-signal`'s envelope pipeline
//! ([`envelopes`]), compared channel by channel with the envelopes the distribution ships.

use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result, ensure};
use impulso_calibration::{
    Calibration, CalibrationSettings, Layout, ObjectiveSettings, ParameterSet, RunControl,
    SubjectTable, Window, window_trial,
};
use impulso_core::normalize::{STANCE_POINTS, time_normalize};
use impulso_core::{Agreement, StanceDetector, Trial};
use impulso_io::{TrialFiles, load_trial};
use impulso_model::{
    EmgDrive, EmgMapping, Model, ModelOptions, OsimSubjectOptions, PreparedTrial, Subject,
    TrialGeometry, subject_from_osim,
};

use super::Mode;
use super::data::root;

mod envelopes;

/// The five DOFs (subtalar and mtp are locked in the Rajagopal pipeline's inverse kinematics).
const DOFS: [&str; 5] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
];

/// Seconds simulated before the calibration stance and not scored.
const LEAD_IN: f64 = 0.25;

/// Channel → MTUs as the distribution's own validation scripts pair them (its README):
/// `fixtures/rajagopal-walk/emg_mapping.json`, the file users pass to `--emg-mapping`.
fn mapping() -> Result<EmgMapping> {
    Ok(EmgMapping::from_json(include_str!(
        "../../../../fixtures/rajagopal-walk/emg_mapping.json"
    ))?)
}

/// One fold: calibrated on stance `calibration`, scored on stance `validation`.
struct Fold {
    calibration: usize,
    validation: usize,
    seconds: f64,
    objective: (f64, f64),
    /// DOF → out-of-sample agreement on the validation stance.
    agreement: Vec<(String, Agreement)>,
}

/// Runs the dataset and writes its report; returns the report's text.
pub fn run(mode: Mode) -> Result<String> {
    let dir = root().join("fixtures/rajagopal-walk");
    let started = Instant::now();
    let model =
        impulso_osim::Model::from_file(root().join("fixtures/osim/wrap/subject_scaled_walk.osim"))?;
    let options = OsimSubjectOptions {
        dofs: DOFS.map(String::from).to_vec(),
        ..OsimSubjectOptions::default()
    };
    let (subject, _) = subject_from_osim(&model, &options, &|done, total| {
        super::progress("rajagopal-walk: sampling the .osim paths", done, total)
    })?;
    let fit_seconds = started.elapsed().as_secs_f64();
    let files = TrialFiles {
        angles: dir.join("ik_walk.mot"),
        moments: Some(dir.join("id_walk.sto")),
        emg: None,
        ground_reaction: Some(dir.join("grf_walk.mot")),
        dofs: None,
        channels: None,
        vertical_force: "ground_force_r_vy".into(),
        moment_suffix: "_moment".into(),
    };
    let mut trial = load_trial("walk", &files, &StanceDetector::default())?;
    let envelopes = envelopes::from_raw(&dir, trial.angles.time())?;
    trial.emg = Some(envelopes.series.clone());
    ensure!(
        trial.stances.len() == 2,
        "rajagopal-walk: {} right stances found, 2 expected",
        trial.stances.len()
    );
    let mapping = mapping()?;
    let geometry = TrialGeometry::from_angles(&subject, &trial.angles)?;
    let emg = trial.emg.clone().context("rajagopal-walk: no EMG")?;
    let mut drive = EmgDrive::new(&subject, emg, &mapping)?;
    let prepared = PreparedTrial::new(&subject, geometry, &mut drive)?;
    let folds = [(0, 1), (1, 0)]
        .into_iter()
        .map(|(c, v)| fold(&subject, &trial, &mapping, &prepared, c, v, mode))
        .collect::<Result<Vec<_>>>()?;
    let finite = folds
        .iter()
        .flat_map(|f| &f.agreement)
        .all(|(_, a)| a.r2.is_finite() && a.nrmsd.is_finite());
    ensure!(finite, "rajagopal-walk: a non-finite R² or NRMSD");
    let text = report(&subject, fit_seconds, &envelopes, &folds, mode)?;
    // Beside target/validation/, which the CEINMS-RT run replaces whole.
    let out = root().join("target/validation-rajagopal-walk");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("report.md"), &text)?;
    Ok(text)
}

fn fold(
    subject: &Subject,
    trial: &Trial,
    mapping: &EmgMapping,
    prepared: &PreparedTrial,
    calibration: usize,
    validation: usize,
    mode: Mode,
) -> Result<Fold> {
    let stance = trial.stances[calibration];
    let window = Window {
        start: stance.start,
        end: stance.end,
        lead_in: LEAD_IN,
    };
    let rate = trial.angles.sample_rate().context("angles not uniform")?;
    let model = Arc::new(Model::new(subject, rate, ModelOptions::default())?);
    let mut drive = EmgDrive::new(subject, trial.emg.clone().context("no EMG")?, mapping)?;
    let trials = vec![window_trial(
        format!("walk stance {calibration}"),
        subject,
        model,
        trial,
        window,
        &mut drive,
        &subject.dofs,
        ObjectiveSettings::default(),
    )?];
    let layout = Layout::resolve(
        &ParameterSet::sartori2013(),
        &SubjectTable::from_subject(subject)?,
        &subject.dofs,
    )?;
    let mut settings = CalibrationSettings::recommended();
    settings.anneal.max_evaluations = mode.pick(4_000, 30_000);
    settings.chains = 1;
    let mut calibration_run = Calibration::new(layout, trials, settings)?;
    let start = calibration_run.layout().start();
    let before = calibration_run.evaluate(&start)?;
    let started = Instant::now();
    let outcome = calibration_run.run(&mut RunControl::new())?;
    let seconds = started.elapsed().as_secs_f64();
    let calibrated = calibration_run
        .layout()
        .calibrated_subject(&outcome.best, subject)?;
    let open = Model::for_trial(&calibrated, prepared, ModelOptions::default())?;
    let predicted = open.simulate(prepared)?.moments_series()?;
    let measured = trial
        .moments
        .as_ref()
        .context("no moments")?
        .select(&subject.dofs)?;
    let other = trial.stances[validation];
    let p = time_normalize(&predicted.select(&subject.dofs)?, other, STANCE_POINTS)?;
    let m = time_normalize(&measured, other, STANCE_POINTS)?;
    let agreement = subject
        .dofs
        .iter()
        .enumerate()
        .map(|(d, dof)| {
            Ok((
                dof.clone(),
                Agreement::between(p.column_at(d), m.column_at(d))?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Fold {
        calibration,
        validation,
        seconds,
        objective: (before, outcome.best_value),
        agreement,
    })
}

fn report(
    subject: &Subject,
    fit_seconds: f64,
    envelopes: &envelopes::Envelopes,
    folds: &[Fold],
    mode: Mode,
) -> Result<String> {
    let mut t = String::new();
    writeln!(
        t,
        "# rajagopal-walk ({}): the scaled Rajagopal subject, EMG-driven, two-fold\n",
        mode.name()
    )?;
    writeln!(
        t,
        "Subject: {} MTUs, DOFs {}, its own curves (Millard2012), kinematics fitted from the \
         exact wrapped paths in {fit_seconds:.1} s. EMG: the 10 raw 2 kHz channels through \
         impulso-signal's envelope pipeline (SPEC §3: band-pass 30–450 Hz, rectification, \
         low-pass 6 Hz, order 4, zero lag; peak-normalised over the trial), mapped as \
         fixtures/rajagopal-walk/emg_mapping.json: {} MTUs driven, the others passive. Calibration: SPEC §9's parameters on one \
         right stance ({} evaluations); validation: open loop over the whole trial, scored on \
         the other stance (out of sample).\n",
        subject.mtus.len(),
        subject.dofs.join(", "),
        mapping()?.mtus.len(),
        mode.pick(4_000, 30_000)
    )?;
    writeln!(
        t,
        "Envelopes against the distribution's (its own processing, shipped normalised), \
         per channel over the whole trial at its 100 Hz samples:\n\n\
         | channel | r | R² | NRMSD | shipped peak |\n|---|---|---|---|---|"
    )?;
    for c in &envelopes.agreement {
        writeln!(
            t,
            "| {} | {:.3} | {:.3} | {:.3} | {:.3} |",
            c.channel, c.r, c.agreement.r2, c.agreement.nrmsd, c.shipped_peak
        )?;
    }
    writeln!(
        t,
        "\nThe shapes agree (r); NRMSD also counts the normalisation, which differs: ours is \
         each channel's peak over this trial, the shipped one's peak is the value above.\n"
    )?;
    writeln!(t, "| fold | DOF | R² | NRMSD |\n|---|---|---|---|")?;
    for f in folds {
        for (dof, a) in &f.agreement {
            writeln!(
                t,
                "| calibrate {} → validate {} | {dof} | {:.3} | {:.3} |",
                f.calibration, f.validation, a.r2, a.nrmsd
            )?;
        }
    }
    writeln!(t)?;
    let flexion = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"];
    let (mut r2, mut nrmsd, mut n) = (0.0, 0.0, 0.0);
    for f in folds {
        writeln!(
            t,
            "Fold {} → {}: objective {:.3} → {:.3} in {:.1} s.",
            f.calibration, f.validation, f.objective.0, f.objective.1, f.seconds
        )?;
        for (dof, a) in &f.agreement {
            if flexion.contains(&dof.as_str()) {
                r2 += a.r2;
                nrmsd += a.nrmsd;
                n += 1.0;
            }
        }
    }
    writeln!(
        t,
        "\nMean over both folds, hip, knee and ankle flexion: R² {:.3}, NRMSD {:.3} (the \
         issue's goal: R² ≥ 0.80, NRMSD ≤ 0.15).",
        r2 / n,
        nrmsd / n
    )?;
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_drives_muscles_of_the_scaled_subject() {
        let mapping = mapping().unwrap();
        assert_eq!(mapping.mtus.len(), 16);
        let model = impulso_osim::Model::from_file(
            root().join("fixtures/osim/wrap/subject_scaled_walk.osim"),
        )
        .unwrap();
        for m in &mapping.mtus {
            assert!(model.muscle(&m.mtu).is_ok(), "{}", m.mtu);
        }
    }
}
