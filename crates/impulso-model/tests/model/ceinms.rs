//! CEINMS 0.9 open loop on walk36 (first 10 s, 34 MTUs, 3 DOFs), stiff tendon: the assembled
//! model, fed CEINMS's own inputs through the prescribed-geometry and EMG-mapping paths,
//! reproduces CEINMS's activations, forces and torques to their print precision.

use impulso_hill::{Status, TendonModel, VelocityEstimate};
use impulso_model::{EmgDrive, Model, ModelOptions, MtuTrace, PreparedTrial, Quantity};

use crate::common::{ceinms, ceinms_geometry, ceinms_mapping, ceinms_subject, compare, read};

pub fn prepared(tendon: TendonModel) -> (impulso_model::Subject, PreparedTrial) {
    let subject = ceinms_subject(tendon);
    subject.validate().unwrap();
    let geometry = ceinms_geometry(&subject);
    let emg = read(ceinms("inputs/emg.sto"));
    let mut drive = EmgDrive::new(&subject, emg, &ceinms_mapping()).unwrap();
    let trial = PreparedTrial::new(&subject, geometry, &mut drive).unwrap();
    (subject, trial)
}

#[test]
fn stiff_tendon_reproduces_ceinms_activations_forces_and_torques() {
    let (subject, trial) = prepared(TendonModel::Rigid);
    assert_eq!((trial.len(), trial.delay().samples()), (1000, 1));
    assert!(trial.notes().is_empty(), "{:?}", trial.notes());
    let model = Model::for_trial(
        &subject,
        &trial,
        ModelOptions::ceinms_offline(TendonModel::Rigid),
    )
    .unwrap();
    let out = model.simulate(&trial).unwrap();
    let (worst_a, worst_f, worst_t) = worst_differences(&out, "outputs-stiff");
    println!(
        "CEINMS 0.9 stiff, walk36 1000 frames: worst relative difference activations {worst_a:.1e}, \
         forces {worst_f:.1e}, torques {worst_t:.1e}"
    );
    // Print precision is 6 significant digits.
    assert!(worst_a < 1e-5 && worst_f < 1e-5 && worst_t < 1e-5);
}

#[test]
fn single_mtu_simulation_equals_the_trial_columns() {
    let (subject, trial) = prepared(TendonModel::ElasticEquilibrium);
    let model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
    let out = model.simulate(&trial).unwrap();
    let mut trace = single_mtus_give_the_columns(&model, &subject, &trial, &out, &[0, 8, 26, 28]);
    // Another tendon slack length changes that MTU only, as a calibration move would.
    let m = subject.mtu_index("soleus_r").unwrap();
    let mut p = subject.hill_parameters(m);
    p.tendon_slack_length *= 1.03;
    model
        .simulate_mtu(
            &trial,
            m,
            &p,
            subject.mtus[m].activation_parameters(),
            &mut trace,
        )
        .unwrap();
    assert_ne!(trace.force, out.mtu(Quantity::Force, m));
    // Bad parameters are refused by name.
    p.optimal_fiber_length = -1.0;
    let err = model
        .simulate_mtu(
            &trial,
            m,
            &p,
            subject.mtus[m].activation_parameters(),
            &mut trace,
        )
        .unwrap_err();
    assert!(err.to_string().contains("optimal_fiber_length"), "{err}");
}

#[test]
fn stepping_prescribed_frames_gives_the_batch_numbers_elastic() {
    let (subject, trial) = prepared(TendonModel::ElasticEquilibrium);
    let mut model = Model::for_trial(&subject, &trial, ModelOptions::default()).unwrap();
    let out = model.simulate(&trial).unwrap();
    let n = subject.mtus.len();
    let pairs = trial.geometry().pairs().to_vec();
    let (mut l, mut r, mut e) = (vec![0.0; n], vec![0.0; pairs.len()], vec![0.0; n]);
    for j in 0..trial.delay().samples() {
        model.preload(&trial.pre_roll_frame(j)).unwrap();
    }
    let mut converged = 0;
    for k in 0..trial.len() {
        frame_inputs(&trial, k, &mut l, &mut r, &mut e);
        let frame = model.step_prescribed(&l, &r, &e).unwrap();
        for m in 0..n {
            for q in Quantity::ALL {
                assert_eq!(frame.get(q)[m], out.mtu(q, m)[k], "{q:?} MTU {m} frame {k}");
            }
        }
        assert_eq!(
            frame.moments(),
            [out.moment(0)[k], out.moment(1)[k], out.moment(2)[k]]
        );
        converged += frame
            .status()
            .iter()
            .filter(|s| **s == Status::Converged)
            .count();
    }
    // Every elastic frame found its equilibrium.
    assert_eq!(converged, n * trial.len());
    // The moment is Σ r F.
    let k = 500;
    let hip = pairs
        .iter()
        .enumerate()
        .filter(|(_, (_, d))| *d == 0)
        .map(|(p, &(m, _))| trial.geometry().moment_arm(p)[k] * out.mtu(Quantity::Force, m)[k])
        .sum::<f64>();
    assert!((hip - out.moment(0)[k]).abs() <= 1e-9 * hip.abs().max(1.0));
}

/// `ModelOptions::activation_shape`: the piecewise curve refuses CEINMS's −0.5 (outside
/// (0, 0.12]) naming the MTU, and within its range the model's activations are the neural
/// activations of the exponential run (recovered by inverting its shape) through
/// `PiecewiseShape`.
#[test]
fn piecewise_activation_option() {
    use impulso_activation::{ActivationShape, PiecewiseShape};
    let (subject, trial) = prepared(TendonModel::Rigid);
    let offline = ModelOptions::ceinms_offline(TendonModel::Rigid);
    let piecewise = ModelOptions {
        activation_shape: ActivationShape::Piecewise,
        ..offline
    };
    let err = Model::for_trial(&subject, &trial, piecewise)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("add_brev_r") && err.contains("shape_factor"),
        "{err}"
    );
    let with_shape = |a: f64| {
        let mut s = subject.clone();
        s.mtus
            .iter_mut()
            .for_each(|m| m.activation.shape_factor = a);
        s
    };
    let (a_exp, a_pw) = (-1.0_f64, 0.08);
    let run = |s: &impulso_model::Subject, o: ModelOptions| {
        Model::for_trial(s, &trial, o)
            .unwrap()
            .simulate(&trial)
            .unwrap()
    };
    let exp_out = run(&with_shape(a_exp), offline);
    let pw_out = run(&with_shape(a_pw), piecewise);
    let curve = PiecewiseShape::new("m", a_pw).unwrap();
    let mut active = 0;
    for m in 0..pw_out.mtu_names().len() {
        let exp_a = exp_out.mtu(Quantity::Activation, m);
        for (k, &a) in pw_out.mtu(Quantity::Activation, m).iter().enumerate() {
            let u = (exp_a[k] * a_exp.exp_m1()).ln_1p() / a_exp;
            let expected = curve.eval(u).clamp(0.0, 1.0);
            assert!(
                (a - expected).abs() < 1e-12,
                "MTU {m} frame {k}: {a} vs {expected}"
            );
            active += usize::from(a > 0.05);
        }
    }
    assert!(active > 100, "{active}");
}

/// CEINMS 0.9 online through the streaming API: each frame one excitation sample per MTU and
/// one frame of geometry in, moments out ([`Model::step_prescribed`] with
/// [`ModelOptions::ceinms_online`]), stiff and equilibrium-elastic, exponential and piecewise.
/// The streamed frames equal [`Model::simulate`] exactly, and reproduce CEINMS's activations,
/// forces and torques to their print precision where CEINMS made the run (`exp_stiff_on`,
/// `exp_eq_on`, `pw_stiff_on_a010`; CEINMS's piecewise elastic online run is not in the
/// reference, so that case is checked against the batch run only).
#[test]
fn streaming_online_mode_reproduces_ceinms_online() {
    let cases = [
        (TendonModel::Rigid, None, Some("exp_stiff_on")),
        (TendonModel::ElasticEquilibrium, None, Some("exp_eq_on")),
        (TendonModel::Rigid, Some(0.1), Some("pw_stiff_on_a010")),
        (TendonModel::ElasticEquilibrium, Some(0.1), None),
    ];
    for (tendon, piecewise, reference) in cases {
        let (torque, activation, force, batch) = stream_online(tendon, piecewise);
        let Some(dir) = reference else { continue };
        let (activations, forces, torques) = ceinms_outputs(&format!("outputs-modes/{dir}"));
        let (mut worst_a, mut worst_f, mut worst_t) = (0.0_f64, 0.0_f64, 0.0_f64);
        for (m, name) in batch.mtu_names().iter().enumerate() {
            let col = |s: &impulso_core::TimeSeries| s.column(name).unwrap().to_vec();
            worst_a = worst_a.max(compare(
                name,
                &activation[m],
                &col(&activations),
                1e-5,
                1e-8,
                1e-3,
            ));
            worst_f = worst_f.max(compare(name, &force[m], &col(&forces), 1e-4, 1e-5, 1e-3));
        }
        for (d, dof) in batch.dof_names().iter().enumerate() {
            let reference = torques.column(dof).unwrap();
            worst_t = worst_t.max(compare(dof, &torque[d], reference, 1e-4, 1e-4, 1e-2));
        }
        println!(
            "CEINMS 0.9 online {dir}, streamed frame by frame: worst relative difference \
             activations {worst_a:.1e}, forces {worst_f:.1e}, torques {worst_t:.1e}"
        );
        assert!(
            worst_a < 1e-5 && worst_f < 1e-5 && worst_t < 1e-5,
            "{dir}: {worst_a:.1e} {worst_f:.1e} {worst_t:.1e}"
        );
        if dir == "exp_stiff_on" {
            // The offline (whole-trial spline) torques are not these: the test tells the
            // modes apart.
            let offline = read(ceinms("outputs-stiff/Torques.sto"));
            assert!((offline.column_at(0)[0] - torque[0][0]).abs() > 1.0);
        }
    }
}

/// Streamed torques (per DOF), activations and forces (per MTU), and the batch run.
type Streamed = (
    Vec<Vec<f64>>,
    Vec<Vec<f64>>,
    Vec<Vec<f64>>,
    impulso_model::TrialOutput,
);

/// Streams the CEINMS case with `tendon` (and piecewise activation with shape factor `a`)
/// online, asserting every frame equals the batch run's; returns the streamed torques,
/// activations and forces, and the batch run.
fn stream_online(tendon: TendonModel, piecewise: Option<f64>) -> Streamed {
    use impulso_activation::ActivationShape;
    let (mut subject, trial) = prepared(tendon);
    let mut options = ModelOptions::ceinms_online();
    if let Some(a) = piecewise {
        subject
            .mtus
            .iter_mut()
            .for_each(|m| m.activation.shape_factor = a);
        options.activation_shape = ActivationShape::Piecewise;
    }
    let mut model = Model::for_trial(&subject, &trial, options).unwrap();
    let batch = model.simulate(&trial).unwrap();
    let n = subject.mtus.len();
    let n_pairs = trial.geometry().pairs().len();
    let (mut l, mut r, mut e) = (vec![0.0; n], vec![0.0; n_pairs], vec![0.0; n]);
    for j in 0..trial.delay().samples() {
        model.preload(&trial.pre_roll_frame(j)).unwrap();
    }
    let mut activation = vec![Vec::new(); n];
    let mut force = vec![Vec::new(); n];
    let mut torque = vec![Vec::new(); 3];
    for k in 0..trial.len() {
        frame_inputs(&trial, k, &mut l, &mut r, &mut e);
        let frame = model.step_prescribed(&l, &r, &e).unwrap();
        for m in 0..n {
            for q in Quantity::ALL {
                let (s, b) = (frame.get(q)[m], batch.mtu(q, m)[k]);
                assert!(
                    (s - b).abs() <= 1e-12 * b.abs().max(1.0),
                    "{tendon:?} {piecewise:?}: {q:?} MTU {m} frame {k}: {s} vs {b}"
                );
            }
            activation[m].push(frame.get(Quantity::Activation)[m]);
            force[m].push(frame.get(Quantity::Force)[m]);
        }
        for (d, t) in torque.iter_mut().enumerate() {
            let b = batch.moment(d)[k];
            assert!((frame.moments()[d] - b).abs() <= 1e-12 * b.abs().max(1.0));
            t.push(frame.moments()[d]);
        }
    }
    (torque, activation, force, batch)
}

/// Frame `k` of `trial` as a controller receives it: MTU lengths, moment arms, excitations.
fn frame_inputs(trial: &PreparedTrial, k: usize, l: &mut [f64], r: &mut [f64], e: &mut [f64]) {
    for (m, (l, e)) in l.iter_mut().zip(e.iter_mut()).enumerate() {
        *l = trial.geometry().mtu_length(m)[k];
        *e = trial.excitation(m)[k];
    }
    for (p, x) in r.iter_mut().enumerate() {
        *x = trial.geometry().moment_arm(p)[k];
    }
}

/// Asserts that each of `mtus` simulated alone with the subject's parameters gives its columns
/// of `out` (force, fibre length, activation, penalty); returns the trace buffer.
fn single_mtus_give_the_columns(
    model: &Model,
    subject: &impulso_model::Subject,
    trial: &PreparedTrial,
    out: &impulso_model::TrialOutput,
    mtus: &[usize],
) -> MtuTrace {
    let mut trace = MtuTrace::with_frames(trial.len());
    for &m in mtus {
        model
            .simulate_mtu(
                trial,
                m,
                &subject.hill_parameters(m),
                subject.mtus[m].activation_parameters(),
                &mut trace,
            )
            .unwrap();
        assert_eq!(trace.force, out.mtu(Quantity::Force, m));
        assert_eq!(trace.fiber_length, out.mtu(Quantity::FiberLength, m));
        assert_eq!(trace.activation, out.mtu(Quantity::Activation, m));
        assert_eq!(trace.penalty, out.penalty(m));
    }
    trace
}

/// The worst relative differences of `out`'s activations, forces and torques from CEINMS's in
/// `dir`, each value asserted within its tolerance.
fn worst_differences(out: &impulso_model::TrialOutput, dir: &str) -> (f64, f64, f64) {
    let (activations, forces, torques) = ceinms_outputs(dir);
    let (mut worst_a, mut worst_f, mut worst_t) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (m, name) in out.mtu_names().iter().enumerate() {
        worst_a = worst_a.max(compare(
            &format!("activation {name}"),
            out.mtu(Quantity::Activation, m),
            activations.column(name).unwrap(),
            1e-5,
            1e-8,
            1e-3,
        ));
        worst_f = worst_f.max(compare(
            &format!("force {name}"),
            out.mtu(Quantity::Force, m),
            forces.column(name).unwrap(),
            1e-4,
            1e-5,
            1e-3,
        ));
    }
    for (d, dof) in out.dof_names().iter().enumerate() {
        worst_t = worst_t.max(compare(
            &format!("torque {dof}"),
            out.moment(d),
            torques.column(dof).unwrap(),
            1e-4,
            1e-4,
            1e-2,
        ));
    }
    (worst_a, worst_f, worst_t)
}

/// With an elastic tendon and the whole-trial spline velocity (CEINMS 0.9 offline,
/// `exec_eq.xml`): the equilibrium solved by Brent's method as CEINMS solves it, the force at
/// the spline's velocity, CEINMS's activations, forces and torques to their print precision.
#[test]
fn elastic_tendon_offline_reproduces_ceinms_activations_forces_and_torques() {
    let (subject, trial) = prepared(TendonModel::ElasticEquilibrium);
    let options = ModelOptions {
        velocity: VelocityEstimate::TrialSpline,
        ..ModelOptions::ceinms_offline(TendonModel::ElasticEquilibrium)
    };
    let model = Model::for_trial(&subject, &trial, options).unwrap();
    let out = model.simulate(&trial).unwrap();
    let (worst_a, worst_f, worst_t) = worst_differences(&out, "outputs-modes/exp_eq_off");
    println!(
        "CEINMS 0.9 elastic offline, walk36 1000 frames: worst relative difference activations \
         {worst_a:.1e}, forces {worst_f:.1e}, torques {worst_t:.1e}"
    );
    assert!(worst_a < 1e-5 && worst_f < 1e-5 && worst_t < 1e-5);
    // One MTU alone (a calibration's evaluation) gives the trial's columns.
    single_mtus_give_the_columns(&model, &subject, &trial, &out, &[0, 26]);
    // Stepping cannot give whole-trial velocities.
    let mut model = model;
    let err = model
        .step_prescribed(
            &vec![0.3; 34],
            &vec![0.0; trial.geometry().pairs().len()],
            &[0.0; 34],
        )
        .unwrap_err();
    assert!(err.to_string().contains("whole trial"), "{err}");
}

/// CEINMS's `Activations.sto`, `MuscleForces.sto` and `Torques.sto` in `dir` of the reference.
fn ceinms_outputs(
    dir: &str,
) -> (
    impulso_core::TimeSeries,
    impulso_core::TimeSeries,
    impulso_core::TimeSeries,
) {
    let reference = |f: &str| read(ceinms(&format!("{dir}/{f}.sto")));
    (
        reference("Activations"),
        reference("MuscleForces"),
        reference("Torques"),
    )
}
