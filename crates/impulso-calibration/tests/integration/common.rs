//! A small synthetic subject (knee and ankle, five MTUs) and trials made by the model itself.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use impulso_calibration::{
    Calibration, CalibrationOutcome, CalibrationProblem, Checkpoint, ModelTrial, ObjectiveSettings,
    RunControl, RunProgress, TrialModel, TrialScore, Window,
};
use impulso_core::{TimeSeries, Trial};
use impulso_kinematics::{Axis, EndCondition, MtuKinematics, NamedSpline, TensorSpline};
use impulso_model::{
    ActivationParameters, Curves, EmgDrive, EmgMapping, Model, ModelOptions, PreparedTrial,
    StrengthGroup, Subject, SubjectMtu, TendonModel, TrialGeometry,
};

pub const DOFS: [&str; 2] = ["knee_angle_r", "ankle_angle_r"];
pub const RATE: f64 = 100.0;

/// (name, DOFs spanned (indices into DOFS), F_max, l_opt, l_ts, φ0, l_mt = l0 + a·q_knee +
/// b·q_ankle + c·q_ankle²).
type Spec = (&'static str, &'static [usize], f64, f64, f64, f64, [f64; 4]);
const MTUS: [Spec; 5] = [
    (
        "soleus_r",
        &[1],
        3549.0,
        0.05,
        0.25,
        0.436,
        [0.30, 0.0, 0.045, 0.01],
    ),
    (
        "tib_ant_r",
        &[1],
        905.0,
        0.098,
        0.223,
        0.087,
        [0.32, 0.0, -0.035, 0.005],
    ),
    (
        "med_gas_r",
        &[0, 1],
        1113.0,
        0.06,
        0.39,
        0.297,
        [0.45, 0.02, 0.04, 0.0],
    ),
    (
        "vas_lat_r",
        &[0],
        1871.0,
        0.084,
        0.157,
        0.087,
        [0.22, -0.045, 0.0, 0.0],
    ),
    (
        "bifemsh_r",
        &[0],
        804.0,
        0.173,
        0.089,
        0.401,
        [0.25, 0.03, 0.0, 0.0],
    ),
];

fn axis(dof: usize) -> Axis {
    match dof {
        0 => Axis::new(-1.3, 0.2, 10).unwrap(),
        _ => Axis::new(-0.7, 0.5, 10).unwrap(),
    }
}

fn length(c: &[f64; 4], knee: f64, ankle: f64) -> f64 {
    c[0] + c[1] * knee + c[2] * ankle + c[3] * ankle * ankle
}

/// The uncalibrated subject: CEINMS's starting values (C1 = C2 = A = −0.5, strength 1),
/// one strength group per MTU.
pub fn subject(tendon: TendonModel) -> Subject {
    let splines = MTUS
        .iter()
        .map(|(name, dofs, .., c)| {
            let axes: Vec<Axis> = dofs.iter().map(|&d| axis(d)).collect();
            let samples: Vec<f64> = if dofs.len() == 1 {
                axes[0]
                    .nodes()
                    .iter()
                    .map(|&q| {
                        if dofs[0] == 0 {
                            length(c, q, 0.0)
                        } else {
                            length(c, 0.0, q)
                        }
                    })
                    .collect()
            } else {
                let (k, a) = (axes[0].nodes(), axes[1].nodes());
                a.iter()
                    .flat_map(|&qa| k.iter().map(move |&qk| length(c, qk, qa)))
                    .collect()
            };
            NamedSpline {
                mtu: name.to_string(),
                dofs: dofs.iter().map(|&d| DOFS[d].to_string()).collect(),
                spline: TensorSpline::interpolate(axes, &samples, EndCondition::NotAKnot)
                    .unwrap()
                    .into(),
            }
        })
        .collect();
    Subject {
        name: "synthetic".into(),
        dofs: DOFS.map(String::from).to_vec(),
        mtus: MTUS
            .iter()
            .map(|&(name, dofs, f, lopt, lts, pen, _)| {
                SubjectMtu::new(
                    name,
                    dofs.iter().map(|&d| DOFS[d].to_string()).collect(),
                    f,
                    lopt,
                    lts,
                    pen,
                )
            })
            .collect(),
        strength_groups: MTUS
            .iter()
            .map(|m| StrengthGroup {
                name: m.0.trim_end_matches("_r").into(),
                mtus: vec![m.0.into()],
            })
            .collect(),
        electromechanical_delay: 0.01,
        tendon,
        optimal_fiber_length_change: 0.15,
        curves: Curves::default().into(),
        kinematics: Some(MtuKinematics::from_named(splines, "synthetic").unwrap()),
        path_scales: Vec::new(),
    }
}

/// The parameters the synthetic "experimental" moments are made with.
pub struct Truth {
    pub strength: [f64; 5],
    pub shape_factor: [f64; 5],
    pub c1: [f64; 5],
    pub c2: [f64; 5],
    pub slack_factor: [f64; 5],
    pub optimal_factor: [f64; 5],
}

pub const TRUTH: Truth = Truth {
    strength: [1.5, 0.8, 1.3, 1.7, 0.7],
    shape_factor: [-1.5, -0.3, -2.0, -1.0, -0.8],
    c1: [-0.7, -0.6, -0.8, -0.45, -0.3],
    c2: [-0.3, -0.4, -0.6, -0.45, -0.2],
    slack_factor: [1.03, 0.98, 1.02, 0.97, 1.01],
    optimal_factor: [1.01, 0.99, 1.015, 0.985, 1.0],
};

pub fn true_subject(start: &Subject) -> Subject {
    let mut s = start.clone();
    for (m, mtu) in s.mtus.iter_mut().enumerate() {
        mtu.strength = TRUTH.strength[m];
        mtu.activation = ActivationParameters {
            c1: TRUTH.c1[m],
            c2: TRUTH.c2[m],
            shape_factor: TRUTH.shape_factor[m],
        };
        mtu.tendon_slack_length *= TRUTH.slack_factor[m];
        mtu.optimal_fiber_length *= TRUTH.optimal_factor[m];
    }
    s
}

/// 3 s of gait-like knee and ankle motion with one EMG channel per MTU, each bursting at its
/// own phase; the moments are the model's with `truth`.
pub fn trial(truth: &Subject) -> Trial {
    let n = (3.0 * RATE) as usize;
    let time: Vec<f64> = (0..n).map(|i| i as f64 / RATE).collect();
    let w = 2.0 * std::f64::consts::PI * 0.9;
    let knee = time.iter().map(|t| -0.5 + 0.4 * (w * t).sin()).collect();
    let ankle = time
        .iter()
        .map(|t| 0.05 + 0.25 * (w * t + 1.0).sin())
        .collect();
    let angles = TimeSeries::new(
        time.clone(),
        DOFS.map(String::from).to_vec(),
        vec![knee, ankle],
    )
    .unwrap();
    let phases = [0.0, 2.5, 0.6, 4.0, 1.8];
    let emg = TimeSeries::new(
        time.clone(),
        MTUS.iter().map(|m| m.0.to_string()).collect(),
        phases
            .iter()
            .enumerate()
            .map(|(m, p)| {
                // Bursts whose height changes from cycle to cycle (0.2 to 0.9), so that the
                // force is seen at several activation levels.
                time.iter()
                    .map(|t| {
                        let height = 0.55 + 0.35 * (0.9 * t + m as f64).sin();
                        0.03 + height * (w * t + p).sin().max(0.0).powi(2)
                    })
                    .collect()
            })
            .collect(),
    )
    .unwrap();
    let mapping = EmgMapping::by_name(truth, emg.names()).unwrap();
    let geometry = TrialGeometry::from_angles(truth, &angles).unwrap();
    let mut drive = EmgDrive::new(truth, emg.clone(), &mapping).unwrap();
    let prepared = PreparedTrial::new(truth, geometry, &mut drive).unwrap();
    let model = Model::for_trial(truth, &prepared, ModelOptions::default()).unwrap();
    let moments = model.simulate(&prepared).unwrap().moments_series().unwrap();
    let mut trial = Trial::new("synthetic", angles);
    trial.emg = Some(emg);
    trial.moments = Some(moments);
    trial
}

/// Three "stances" of the trial, 0.6 s each with 0.3 s lead-in, as calibration trials of
/// `subject` on both DOFs.
pub fn calibration_trials(
    subject: &Subject,
    trial: &Trial,
    objective: ObjectiveSettings,
) -> Vec<(ModelTrial, TrialScore)> {
    windows(subject, trial, &dofs(), objective)
}

/// The same on `dofs` only.
pub fn calibration_trials_on(
    subject: &Subject,
    trial: &Trial,
    dofs: &[String],
) -> Vec<(ModelTrial, TrialScore)> {
    windows(subject, trial, dofs, ObjectiveSettings::default())
}

fn windows(
    subject: &Subject,
    trial: &Trial,
    dofs: &[String],
    objective: ObjectiveSettings,
) -> Vec<(ModelTrial, TrialScore)> {
    let emg = trial.emg.clone().unwrap();
    let mapping = EmgMapping::by_name(subject, emg.names()).unwrap();
    let mut problem = CalibrationProblem::new(subject, dofs).with_objective(objective);
    for (i, &start) in [0.5, 1.4, 2.3].iter().enumerate() {
        let mut drive = EmgDrive::new(subject, emg.clone(), &mapping).unwrap();
        let window = Window {
            start,
            end: start + 0.6,
            lead_in: 0.3,
        };
        problem
            .add_window(format!("synthetic#{i}"), trial, window, &mut drive)
            .unwrap();
    }
    problem.into_trials()
}

pub fn dofs() -> Vec<String> {
    DOFS.map(String::from).to_vec()
}

/// SPEC §9's default parameter set resolved against `start` for every DOF of [`dofs`].
pub fn sartori2013_layout(start: &Subject) -> impulso_calibration::Layout {
    impulso_calibration::Layout::resolve(
        &impulso_calibration::ParameterSet::sartori2013(),
        start,
        &dofs(),
    )
    .unwrap()
}

/// Runs `calibration` until its first progress report, then stops it: the partial outcome and
/// the checkpoint it saved, as JSON.
pub fn stopped_at_first_report<T: TrialModel>(
    calibration: &mut Calibration<T>,
) -> (CalibrationOutcome, String) {
    let stop = AtomicBool::new(false);
    let mut saved = None;
    let mut on_progress = |_: &RunProgress| stop.store(true, Ordering::Relaxed);
    let mut on_checkpoint = |c: &Checkpoint| saved = Some(serde_json::to_string(c).unwrap());
    let part = calibration
        .run(
            &mut RunControl::new()
                .with_stop(&stop)
                .with_progress(&mut on_progress)
                .with_checkpoint(&mut on_checkpoint, Duration::from_secs(3600)),
        )
        .unwrap();
    (part, saved.expect("a stopped run saves a checkpoint"))
}
