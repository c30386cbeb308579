//! One engine: the open-loop run goes through `impulso_model::Model::simulate` (a scheduled
//! trial, `TimeBase::FrameTimes`), a calibration evaluation through `Model::simulate_mtu`; on
//! every execution of the fixtures, and on a trial with a warm-up and unevenly spaced frames,
//! they agree bit for bit.

use impulso_ceinms::*;

use crate::common::inputs;

fn check(subject: &CeinmsSubject, execution: &str, trial: &CeinmsTrial) -> usize {
    let execution = read_execution(inputs().join(execution)).unwrap();
    let model =
        CeinmsModel::with_dynamics(subject, execution.tendon, Dynamics::of(&execution)).unwrap();
    let prepared = model.prepare(trial).unwrap();
    let run = model.run(&prepared).unwrap();
    for (m, trace) in run.traces.iter().enumerate() {
        let alone = model.simulate_mtu(m, &prepared).unwrap();
        let name = &run.mtu_names[m];
        for (what, ours, theirs) in [
            ("activation", &trace.activation, &alone.activation),
            ("fibre length", &trace.fiber_length, &alone.fiber_length),
            ("force", &trace.force, &alone.force),
        ] {
            assert_eq!(
                ours,
                theirs,
                "{execution:?} {name}: {what}",
                execution = execution.path
            );
        }
        assert_eq!(run.penalty[m], alone.penalty, "{name}: penalty");
    }
    prepared.frames()
}

fn load(subject: &CeinmsSubject, trial: &str) -> CeinmsTrial {
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    CeinmsTrial::load_file(inputs().join(trial), subject, &generator).unwrap()
}

#[test]
fn the_run_through_the_model_is_the_calibration_s_simulation() {
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let mut piecewise = subject.clone();
    piecewise.mtus.iter_mut().for_each(|m| m.shape_factor = 0.1);
    let trial = load(&subject, "trial_3dof.xml");
    for execution in [
        "exec_stiff.xml",
        "exec_eq.xml",
        "exec_exp_stiff_on.xml",
        "exec_exp_eq_on.xml",
    ] {
        assert_eq!(check(&subject, execution, &trial), 1000);
    }
    for execution in [
        "exec_pw_stiff_off.xml",
        "exec_pw_eq_off.xml",
        "exec_pw_stiff_on.xml",
        "exec_pw_eq_on.xml",
    ] {
        check(&piecewise, execution, &trial);
    }
}

/// EMG from −0.05 s (five samples of warm-up before the first frame) and every seventh frame
/// left out (steps of 10 and 20 ms).
#[test]
fn a_warm_up_and_uneven_frames_too() {
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let mut trial = load(&subject, "trial_3dof.xml");
    let shift = |s: &impulso_core::TimeSeries, dt: f64, keep: &dyn Fn(usize) -> bool| {
        let rows: Vec<usize> = (0..s.len()).filter(|&k| keep(k)).collect();
        impulso_core::TimeSeries::new(
            rows.iter().map(|&k| s.time()[k] + dt).collect(),
            s.names().to_vec(),
            (0..s.n_columns())
                .map(|c| rows.iter().map(|&k| s.column_at(c)[k]).collect())
                .collect(),
        )
        .unwrap()
    };
    trial.excitations = shift(&trial.excitations, -0.05, &|_| true);
    let uneven = |k: usize| k % 7 != 3;
    trial.mtu_lengths = shift(&trial.mtu_lengths, 0.0, &uneven);
    trial.moment_arms = trial
        .moment_arms
        .iter()
        .map(|a| shift(a, 0.0, &uneven))
        .collect();
    trial.external_torques = trial
        .external_torques
        .as_ref()
        .map(|t| shift(t, 0.0, &uneven));
    for execution in [
        "exec_stiff.xml",
        "exec_eq.xml",
        "exec_exp_stiff_on.xml",
        "exec_exp_eq_on.xml",
    ] {
        let execution_file = read_execution(inputs().join(execution)).unwrap();
        let model = CeinmsModel::with_dynamics(
            &subject,
            execution_file.tendon,
            Dynamics::of(&execution_file),
        )
        .unwrap();
        assert_eq!(model.prepare(&trial).unwrap().pre_roll(), 5);
        check(&subject, execution, &trial);
    }
}
