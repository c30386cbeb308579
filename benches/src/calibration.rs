//! Calibration problems of the calibration and scaling benchmarks, built from walk36 and the
//! gait2392 subject: CEINMS's case of `PEERS.md` (one 10-s window, 3 DOFs, 147 parameters) and
//! stance windows, one calibration trial each.

use impulso_calibration::{
    CalibrationProblem, Layout, ModelTrial, ObjectiveKind, ObjectiveSettings, ParameterSet,
    Quantity, TrialScore, Window,
};
use impulso_core::Trial;
use impulso_model::{EmgDrive, Subject};

use crate::subjects::ceinms_rt_mapping;

/// The DOFs CEINMS's calibration of `PEERS.md` scores.
pub const CEINMS_DOFS: [&str; 3] = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"];

/// CEINMS's calibration parameters (`PEERS.md`): `C1, C2, A, l_ts` per MTU and the strength
/// groups: SPEC §9's set without `l_opt` (147 coordinates for 34 MTUs and 11 groups).
pub fn ceinms_parameters() -> ParameterSet {
    ParameterSet::sartori2013().without(Quantity::OptimalFiberLength)
}

/// The layout of `set` on `subject` for `dofs`.
pub fn layout(subject: &Subject, set: &ParameterSet, dofs: &[String]) -> Layout {
    Layout::resolve(set, subject, dofs).expect("layout")
}

/// One calibration trial: `trial`'s `window`, EMG-driven as CEINMS-RT maps it.
pub fn window(
    subject: &Subject,
    trial: &Trial,
    window: Window,
    dofs: &[String],
    kind: ObjectiveKind,
) -> (ModelTrial, TrialScore) {
    let emg = trial.emg.clone().expect("walk36 has EMG");
    let mapping = ceinms_rt_mapping(subject, emg.names());
    let mut drive = EmgDrive::new(subject, emg, &mapping).expect("drive");
    let objective = ObjectiveSettings {
        kind,
        ..ObjectiveSettings::default()
    };
    let mut problem = CalibrationProblem::new(subject, dofs).with_objective(objective);
    problem
        .add_window(trial.name.clone(), trial, window, &mut drive)
        .expect("calibration window");
    problem.into_trials().remove(0)
}

/// CEINMS's case: walk36 from 0.01 to 10.00 s (1000 frames), CEINMS's objective.
pub fn ceinms_case(subject: &Subject, trial: &Trial) -> (ModelTrial, TrialScore) {
    let dofs: Vec<String> = CEINMS_DOFS.iter().map(|d| d.to_string()).collect();
    let w = Window {
        start: 0.01,
        end: 10.0,
        lead_in: 0.0,
    };
    window(subject, trial, w, &dofs, ObjectiveKind::Ceinms)
}

/// `n` stance windows of walk36 (stances 1, 2, … each with 0.3 s of lead-in), the paper's
/// objective on `dofs`.
pub fn stances(
    subject: &Subject,
    trial: &Trial,
    n: usize,
    dofs: &[String],
) -> Vec<(ModelTrial, TrialScore)> {
    assert!(trial.stances.len() > n, "walk36 has enough stances");
    trial.stances[1..=n]
        .iter()
        .map(|s| {
            let w = Window {
                start: s.start,
                end: s.end,
                lead_in: 0.3,
            };
            window(subject, trial, w, dofs, ObjectiveKind::Sartori2013)
        })
        .collect()
}
