//! `cargo xtask validate --dataset rajagopal-walk` (issue 17, items 4 and 5): the scaled
//! Rajagopal subject (`fixtures/osim/wrap/subject_scaled_walk.osim`, its own Millard2012
//! curves, its 40 right-leg MTUs, 5 DOFs) on its walking trial (`fixtures/rajagopal-walk/`),
//! EMG-driven by envelopes of its raw EMG and XP-driven by their synergies ([`xp`]), each with
//! a two-fold validation over the trial's two
//! right stances: calibrate on one stance, run open loop over the whole trial, score the other
//! (and the reverse). Writes `target/validation-rajagopal-walk/report.md` and `summary.json`.
//!
//! The EMG is the raw 2 kHz recording through `impulso-signal`'s envelope pipeline
//! ([`envelopes`]), compared channel by channel with the envelopes the distribution ships.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::{Context, Result, ensure};
use impulso_calibration::{
    CalibrationProblem, CalibrationSettings, ParameterSet, RunControl, Window,
};
use impulso_core::metrics::mean_sd;
use impulso_core::normalize::{STANCE_POINTS, time_normalize};
use impulso_core::{Agreement, StanceDetector, Trial};
use impulso_io::{TrialFiles, load_trial};
use impulso_model::{
    EmgDrive, EmgMapping, ExcitationDrive, Model, ModelOptions, OsimSubjectOptions, PreparedTrial,
    Quantity, Subject, TrialGeometry, subject_from_osim,
};

use super::Mode;
use super::activations::by_mtu;
use super::curves::{Curves, cell};
use super::data::root;
use super::ensemble::percent_axis;
use super::paper;
use super::pipeline::{Drive, dof_short_names, normalised};
use super::plot::{self, Curve, Grid, Panel};
use super::summary::{EnvelopeSummary, FlexionMean, RajagopalSummary};
use super::synergies::Factorised;

mod envelopes;
mod xp;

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
    drive: Drive,
    calibration: usize,
    validation: usize,
    seconds: f64,
    objective: (f64, f64),
    /// DOF → out-of-sample agreement on the validation stance.
    agreement: Vec<(String, Agreement)>,
    /// DOF → in-sample agreement on the calibration stance (the same open-loop run).
    in_sample: Vec<(String, Agreement)>,
    /// The calibrated coordinates that ended on a bound, and how many there are in all.
    at_bound: (Vec<String>, usize),
    /// Per DOF, over the validation stance: inverse dynamics and the prediction, N·m.
    moments: Vec<(Vec<f64>, Vec<f64>)>,
    /// Per MTU, the activation over the validation stance.
    activations: Curves,
}

impl Fold {
    fn label(&self) -> String {
        format!(
            "calibrate {} → validate {}",
            self.calibration, self.validation
        )
    }
}

/// The DOFs the goal averages over.
const FLEXION: [&str; 3] = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"];

/// Mean R² and NRMSD over [`FLEXION`] of `scores`.
fn flexion_mean<'a>(scores: impl Iterator<Item = &'a (String, Agreement)>) -> FlexionMean {
    let (mut r2, mut nrmsd, mut n) = (0.0, 0.0, 0.0);
    for (_, a) in scores.filter(|(d, _)| FLEXION.contains(&d.as_str())) {
        r2 += a.r2;
        nrmsd += a.nrmsd;
        n += 1.0;
    }
    FlexionMean {
        r2: r2 / n,
        nrmsd: nrmsd / n,
    }
}

/// Runs the dataset and writes its report and `summary.json` (its `rajagopal_walk` section);
/// returns the report's text and the section.
pub fn run(mode: Mode) -> Result<(String, RajagopalSummary)> {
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
    let synergies = xp::synergies(&subject, &trial, &mapping, mode)?;
    let make = |drive: Drive| -> Result<Box<dyn ExcitationDrive>> {
        Ok(match drive {
            Drive::Emg => Box::new(EmgDrive::new(
                &subject,
                trial.emg.clone().context("rajagopal-walk: no EMG")?,
                &mapping,
            )?),
            Drive::Xp => Box::new(xp::drive(&subject, &trial, &synergies)?),
        })
    };
    let mut folds = Vec::new();
    for drive in [Drive::Emg, Drive::Xp] {
        let prepared = PreparedTrial::new(&subject, geometry.clone(), make(drive)?.as_mut())?;
        for (c, v) in [(0, 1), (1, 0)] {
            let excitations = (drive, make(drive)?);
            folds.push(fold(
                &subject,
                &trial,
                excitations,
                &prepared,
                (c, v),
                mode,
            )?);
        }
    }
    let finite = folds
        .iter()
        .flat_map(|f| &f.agreement)
        .all(|(_, a)| a.r2.is_finite() && a.nrmsd.is_finite());
    ensure!(finite, "rajagopal-walk: a non-finite R² or NRMSD");
    let text = report(&subject, fit_seconds, &envelopes, &synergies, &folds, mode)?;
    let summary = summarise(&envelopes, &folds, mode)?;
    // Beside target/validation/, which the CEINMS-RT run replaces whole.
    let out = root().join("target/validation-rajagopal-walk");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("report.md"), &text)?;
    std::fs::write(out.join(FIGURE), figure(&subject, &folds)?)?;
    let json = serde_json::json!({ "rajagopal_walk": &summary });
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    Ok((text, summary))
}

/// The summary's key of a model.
fn key(drive: Drive) -> String {
    match drive {
        Drive::Emg => "emg",
        Drive::Xp => "xp",
    }
    .to_string()
}

/// The folds of one model.
fn of(folds: &[Fold], drive: Drive) -> impl Iterator<Item = &Fold> {
    folds.iter().filter(move |f| f.drive == drive)
}

const DRIVES: [Drive; 2] = [Drive::Emg, Drive::Xp];

fn summarise(
    envelopes: &envelopes::Envelopes,
    folds: &[Fold],
    mode: Mode,
) -> Result<RajagopalSummary> {
    let by_fold = |drive| {
        of(folds, drive)
            .map(|f| (f.label(), f.agreement.iter().cloned().collect()))
            .collect()
    };
    Ok(RajagopalSummary {
        mode: mode.name().to_string(),
        activations: activations(folds)?,
        envelopes: envelopes
            .agreement
            .iter()
            .map(|c| {
                let summary = EnvelopeSummary {
                    r: c.r,
                    r2: c.agreement.r2,
                    nrmsd: c.agreement.nrmsd,
                    shipped_peak: c.shipped_peak,
                };
                (c.channel.clone(), summary)
            })
            .collect(),
        moments: DRIVES.iter().map(|&d| (key(d), by_fold(d))).collect(),
        flexion_mean: DRIVES
            .iter()
            .map(|&d| {
                (
                    key(d),
                    flexion_mean(of(folds, d).flat_map(|f| &f.agreement)),
                )
            })
            .collect(),
        calibration_seconds: folds
            .iter()
            .map(|f| (format!("{} {}", key(f.drive), f.label()), f.seconds))
            .collect(),
    })
}

fn fold(
    subject: &Subject,
    trial: &Trial,
    (kind, mut drive): (Drive, Box<dyn ExcitationDrive>),
    prepared: &PreparedTrial,
    (calibration, validation): (usize, usize),
    mode: Mode,
) -> Result<Fold> {
    let stance = trial.stances[calibration];
    let window = Window {
        start: stance.start,
        end: stance.end,
        lead_in: LEAD_IN,
    };
    let mut problem = CalibrationProblem::new(subject, &subject.dofs);
    let name = format!("walk stance {calibration}");
    problem.add_window(name, trial, window, drive.as_mut())?;
    let layout = problem.layout(&ParameterSet::sartori2013())?;
    let mut settings = CalibrationSettings::recommended();
    settings.anneal.max_evaluations = mode.pick(4_000, 30_000);
    settings.chains = 1;
    let mut calibration_run = problem.calibration(layout, settings)?;
    let start = calibration_run.layout().start();
    let before = calibration_run.evaluate(&start)?;
    let started = Instant::now();
    let outcome = calibration_run.run(&mut RunControl::new())?;
    let seconds = started.elapsed().as_secs_f64();
    let described = calibration_run.layout().describe(&outcome.best);
    let at_bound = described
        .iter()
        .filter(|c| c.at_bound)
        .map(|c| c.label.clone())
        .collect();
    let calibrated = calibration_run
        .layout()
        .calibrated_subject(&outcome.best, subject)?;
    let open = Model::for_trial(&calibrated, prepared, ModelOptions::default())?;
    let out = open.simulate(prepared)?;
    let predicted = out.moments_series()?;
    let mtus: Vec<String> = subject.mtus.iter().map(|m| m.name.clone()).collect();
    let activations = normalised(
        &out.series(Quantity::Activation)?,
        &mtus,
        &[trial.stances[validation]],
    )?;
    let measured = trial
        .moments
        .as_ref()
        .context("no moments")?
        .select(&subject.dofs)?;
    let predicted = predicted.select(&subject.dofs)?;
    let curves = |stance| -> Result<Vec<(Vec<f64>, Vec<f64>)>> {
        let p = time_normalize(&predicted, stance, STANCE_POINTS)?;
        let m = time_normalize(&measured, stance, STANCE_POINTS)?;
        Ok((0..subject.dofs.len())
            .map(|d| (m.column_at(d).to_vec(), p.column_at(d).to_vec()))
            .collect())
    };
    let score = |stance| -> Result<Vec<(String, Agreement)>> {
        subject
            .dofs
            .iter()
            .zip(curves(stance)?)
            .map(|(dof, (m, p))| Ok((dof.clone(), Agreement::between(&p, &m)?)))
            .collect()
    };
    Ok(Fold {
        drive: kind,
        calibration,
        validation,
        seconds,
        objective: (before, outcome.best_value),
        agreement: score(trial.stances[validation])?,
        in_sample: score(stance)?,
        at_bound: (at_bound, described.len()),
        moments: curves(trial.stances[validation])?,
        activations,
    })
}

fn report(
    subject: &Subject,
    fit_seconds: f64,
    envelopes: &envelopes::Envelopes,
    synergies: &Factorised,
    folds: &[Fold],
    mode: Mode,
) -> Result<String> {
    let mut t = String::new();
    writeln!(
        t,
        "# rajagopal-walk ({}): the scaled Rajagopal subject, EMG- and XP-driven, two-fold\n",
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
    let short = dof_short_names(subject);
    writeln!(
        t,
        "XP-driven: the paper's synergies of the 10 envelopes over both stances ({} factors, \
         VAF {:.3}), a Gaussian primitive per factor (R² {}), modules onto all {} MTUs \
         (channels' MTUs from their weights, the others as companions: xp.rs).\n",
        synergies.primitives.primitives().len(),
        synergies.curve[synergies.primitives.primitives().len() - 1].vaf,
        synergies
            .primitives
            .primitives()
            .iter()
            .map(|p| format!("{:.2}", p.r2))
            .collect::<Vec<_>>()
            .join(", "),
        subject.mtus.len()
    )?;
    let cell = |a: &Agreement, b: &Agreement| {
        format!("{:.2}/{:.2} ({:.2}/{:.2})", a.r2, a.nrmsd, b.r2, b.nrmsd)
    };
    for (drive, table, means) in [
        (Drive::Emg, &paper::TABLE_A4, paper::MEANS_EMG),
        (Drive::Xp, &paper::TABLE_A3, paper::MEANS_XP),
    ] {
        writeln!(
            t,
            "Test 3, {} moments against inverse dynamics, R²/NRMSD, out of sample (scored on \
             the stance not calibrated on), in sample (the calibration stance, same open-loop \
             run) in brackets, next to the paper's fast walking (S1; S2):\n\n\
             | DOF | calibrate 0 → validate 1 | calibrate 1 → validate 0 | paper |\n\
             |---|---|---|---|",
            drive.label()
        )?;
        for (d, name) in short.iter().enumerate() {
            let cells: Vec<String> = of(folds, drive)
                .map(|f| cell(&f.agreement[d].1, &f.in_sample[d].1))
                .collect();
            let published =
                paper::row(table, name).map_or_else(|| "–".to_string(), |r| paper::two(r[0], r[1]));
            writeln!(t, "| {name} | {} | {published} |", cells.join(" | "))?;
        }
        writeln!(t)?;
        for f in of(folds, drive) {
            writeln!(
                t,
                "Fold {} → {}: objective {:.3} → {:.3} in {:.1} s; {} of {} calibrated \
                 coordinates on a bound: {}.",
                f.calibration,
                f.validation,
                f.objective.0,
                f.objective.1,
                f.seconds,
                f.at_bound.0.len(),
                f.at_bound.1,
                if f.at_bound.0.is_empty() {
                    "none".to_string()
                } else {
                    f.at_bound.0.join(", ")
                }
            )?;
        }
        let out = flexion_mean(of(folds, drive).flat_map(|f| &f.agreement));
        let inside = flexion_mean(of(folds, drive).flat_map(|f| &f.in_sample));
        writeln!(
            t,
            "\n{}, mean over both folds, hip, knee and ankle flexion: out of sample R² {:.3}, \
             NRMSD {:.3}; in sample R² {:.3}, NRMSD {:.3} (the issue's goal, out of sample: \
             R² ≥ 0.80, NRMSD ≤ 0.15; the paper's mean over every DOF and task: R² {:.2}, \
             NRMSD {:.2}).\n",
            drive.label(),
            out.r2,
            out.nrmsd,
            inside.r2,
            inside.nrmsd,
            means.2,
            means.0
        )?;
    }
    test2(&mut t, folds)?;
    test4(&mut t, &short, folds)?;
    writeln!(
        t,
        "Figure: {FIGURE}, the moments of both models (EMG-driven blue, XP-driven red) against \
         inverse dynamics (black) over each validation stance.\n\n![moments]({FIGURE})"
    )?;
    Ok(t)
}

/// The figure's file, next to the report.
const FIGURE: &str = "fig_moments.svg";

/// The EMG- and XP-driven folds of each validation stance, in the EMG-driven folds' order.
fn pairs(folds: &[Fold]) -> Result<Vec<(&Fold, &Fold)>> {
    of(folds, Drive::Emg)
        .map(|e| {
            let x = of(folds, Drive::Xp)
                .find(|x| x.validation == e.validation)
                .context("rajagopal-walk: no XP-driven fold for a validation stance")?;
            Ok((e, x))
        })
        .collect()
}

/// Test 2 per validation stance and over both: validation stance (`validate 1`, `validate 0`,
/// `both`) → MTU → XP- against EMG-driven activation (ensemble means).
fn activations(folds: &[Fold]) -> Result<super::summary::ByTask> {
    let mut out = super::summary::ByTask::new();
    let (mut emg_all, mut xp_all) = (None::<Curves>, None::<Curves>);
    for (e, x) in pairs(folds)? {
        out.insert(
            format!("validate {}", e.validation),
            by_mtu(&e.activations, &x.activations)?,
        );
        for (all, c) in [
            (&mut emg_all, &e.activations),
            (&mut xp_all, &x.activations),
        ] {
            match all {
                Some(a) => a.extend(c)?,
                None => *all = Some(c.clone()),
            }
        }
    }
    let (emg_all, xp_all) = emg_all.zip(xp_all).context("rajagopal-walk: no folds")?;
    out.insert("both".into(), by_mtu(&emg_all, &xp_all)?);
    Ok(out)
}

fn test2(t: &mut String, folds: &[Fold]) -> Result<()> {
    let by = activations(folds)?;
    let columns = ["validate 1", "validate 0", "both"];
    writeln!(
        t,
        "Test 2, XP- against EMG-driven activations, R²/NRMSD, each model calibrated on the \
         other stance, per MTU the EMG-driven model excites (the others are passive there: \
         constant activation, R² undefined); both: the means over the two validation stances \
         (* misses R² ≥ 0.7 or NRMSD ≤ 0.3):\n\n\
         | MTU | {} |\n|---|---|---|---|",
        columns.join(" | ")
    )?;
    let mtus: std::collections::BTreeSet<&String> = by.values().flat_map(|m| m.keys()).collect();
    for mtu in mtus {
        let cells: Vec<String> = columns
            .iter()
            .map(|c| cell(by.get(*c).and_then(|m| m.get(mtu)).copied()))
            .collect();
        writeln!(t, "| {mtu} | {} |", cells.join(" | "))?;
    }
    writeln!(t)?;
    Ok(())
}

/// Test 4: per model and DOF, the mean ± SD of the out-of-sample R² and NRMSD over the folds.
fn test4(t: &mut String, short: &[String], folds: &[Fold]) -> Result<()> {
    writeln!(
        t,
        "Test 4, out-of-sample R² and NRMSD, mean ± SD over the two folds (n = 2, sample SD: \
         a spread of two values, not a distribution):\n\n\
         | DOF | EMG-driven R² | EMG-driven NRMSD | XP-driven R² | XP-driven NRMSD |\n\
         |---|---|---|---|---|"
    )?;
    let fields: [fn(&Agreement) -> f64; 2] = [|a| a.r2, |a| a.nrmsd];
    for (d, name) in short.iter().enumerate() {
        let mut cells = Vec::new();
        for drive in DRIVES {
            for field in fields {
                let values: Vec<f64> = of(folds, drive).map(|f| field(&f.agreement[d].1)).collect();
                let (m, sd) = mean_sd(&values)?;
                cells.push(format!("{m:.2} ± {sd:.2}"));
            }
        }
        writeln!(t, "| {name} | {} |", cells.join(" | "))?;
    }
    writeln!(t)?;
    Ok(())
}

/// The figure: per validation stance and DOF, inverse dynamics and both models' moments.
fn figure(subject: &Subject, folds: &[Fold]) -> Result<String> {
    let x = percent_axis();
    let mut panels = Vec::new();
    for (e, xp) in pairs(folds)? {
        for (d, name) in dof_short_names(subject).iter().enumerate() {
            panels.push(Panel {
                title: format!("{name}, stance {}", e.validation),
                x: x.clone(),
                curves: vec![
                    Curve::line(
                        "inverse dynamics",
                        plot::EXPERIMENTAL,
                        e.moments[d].0.clone(),
                    ),
                    Curve::line("EMG-driven", plot::EMG, e.moments[d].1.clone()),
                    Curve::line("XP-driven", plot::XP, xp.moments[d].1.clone()),
                ],
                reference: None,
            });
        }
    }
    Grid {
        panels: &panels,
        columns: subject.dofs.len(),
        x_label: "% of stance",
        y_label: "moment (N·m)",
        panel_size: (260, 190),
    }
    .render()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_goal_averages_hip_knee_and_ankle_flexion_only() {
        let a = |r2, nrmsd| Agreement { r2, nrmsd };
        let scores = [
            ("hip_flexion_r".to_string(), a(0.9, 0.1)),
            ("hip_adduction_r".to_string(), a(0.0, 0.9)),
            ("knee_angle_r".to_string(), a(0.6, 0.2)),
            ("ankle_angle_r".to_string(), a(0.3, 0.3)),
        ];
        let m = flexion_mean(scores.iter());
        assert!((m.r2 - 0.6).abs() < 1e-12 && (m.nrmsd - 0.2).abs() < 1e-12);
    }

    fn fold(drive: Drive, validation: usize, r2: f64, nrmsd: f64) -> Fold {
        Fold {
            drive,
            calibration: 1 - validation,
            validation,
            seconds: 0.0,
            objective: (0.0, 0.0),
            agreement: vec![("knee_angle_r".into(), Agreement { r2, nrmsd })],
            in_sample: Vec::new(),
            at_bound: (Vec::new(), 0),
            moments: Vec::new(),
            activations: Curves::default(),
        }
    }

    #[test]
    fn test4_is_the_mean_and_sample_sd_of_the_two_folds() {
        // EMG: R² 0.6 and 0.8 → 0.70 ± 0.2/√2; NRMSD 0.1 and 0.3 → 0.20 ± 0.14.
        let folds = [
            fold(Drive::Emg, 1, 0.6, 0.1),
            fold(Drive::Emg, 0, 0.8, 0.3),
            fold(Drive::Xp, 1, 0.5, 0.2),
            fold(Drive::Xp, 0, 0.5, 0.2),
        ];
        let mut t = String::new();
        test4(&mut t, &["KneeFE".into()], &folds).unwrap();
        assert!(
            t.contains("| KneeFE | 0.70 ± 0.14 | 0.20 ± 0.14 | 0.50 ± 0.00 | 0.20 ± 0.00 |"),
            "{t}"
        );
    }

    #[test]
    fn folds_pair_by_validation_stance() {
        let folds = [
            fold(Drive::Emg, 1, 0.0, 0.0),
            fold(Drive::Emg, 0, 0.0, 0.0),
            fold(Drive::Xp, 0, 0.0, 0.0),
            fold(Drive::Xp, 1, 0.0, 0.0),
        ];
        let p = pairs(&folds).unwrap();
        assert!(p.iter().all(|(e, x)| e.validation == x.validation));
        assert_eq!(p.len(), 2);
        assert!(pairs(&folds[..2]).is_err());
    }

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
