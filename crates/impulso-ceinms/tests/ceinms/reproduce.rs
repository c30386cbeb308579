//! CEINMS 0.9's own outputs for walk36 (stiff tendon), reproduced at every frame to the
//! precision CEINMS printed them with.

use impulso_ceinms::*;
use impulso_core::TimeSeries;

use crate::common::{inputs, outputs_mode, outputs_stiff};

/// Runs `subject` on `trial` with `execution`, all from the fixture's inputs.
pub fn run(subject: &str, trial: &str, execution: &str) -> CeinmsRun {
    let subject = read_subject(inputs().join(subject)).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let execution = read_execution(inputs().join(execution)).unwrap();
    let trial = CeinmsTrial::load_file(inputs().join(trial), &subject, &generator).unwrap();
    let model = CeinmsModel::new(&subject, &execution).unwrap();
    model.run(&model.prepare(&trial).unwrap()).unwrap()
}

/// Asserts `ours` within `rel·|ref| + abs` of CEINMS's `reference` at every value; returns
/// the worst relative difference where |ref| > 1e-3 and the worst absolute one elsewhere.
pub fn compare(
    file: impl std::fmt::Display,
    ours: &TimeSeries,
    reference: &TimeSeries,
    rel: f64,
    abs: f64,
) -> (f64, f64) {
    assert_eq!(ours.len(), reference.len(), "{file}: rows");
    assert_eq!(ours.names(), reference.names(), "{file}: columns");
    let (mut worst_rel, mut worst_abs) = (0.0_f64, 0.0_f64);
    for (i, (t, r)) in ours.time().iter().zip(reference.time()).enumerate() {
        assert!((t - r).abs() < 1e-9, "{file} row {i}: time {t} vs {r}");
    }
    for (c, name) in reference.names().iter().enumerate() {
        for (i, (o, r)) in ours
            .column_at(c)
            .iter()
            .zip(reference.column_at(c))
            .enumerate()
        {
            let d = (o - r).abs();
            assert!(
                d <= rel * r.abs() + abs,
                "{file} {name} frame {i} (t = {}): ours {o}, CEINMS {r}",
                reference.time()[i]
            );
            if r.abs() > 1e-3 {
                worst_rel = worst_rel.max(d / r.abs());
            } else {
                worst_abs = worst_abs.max(d);
            }
        }
    }
    (worst_rel, worst_abs)
}

fn reference(file: CeinmsOutput) -> TimeSeries {
    read_output(&outputs_stiff(), file)
}

pub fn read_output(dir: &std::path::Path, file: CeinmsOutput) -> TimeSeries {
    impulso_io::read_storage(dir.join(format!("{}.sto", file.file_stem())))
        .unwrap()
        .series
}

pub const PRINTED: [CeinmsOutput; 7] = [
    CeinmsOutput::Torques,
    CeinmsOutput::Activations,
    CeinmsOutput::FiberLengths,
    CeinmsOutput::NormFiberLengths,
    CeinmsOutput::FiberVelocities,
    CeinmsOutput::PennationAngles,
    CeinmsOutput::MuscleForces,
];

#[test]
fn stiff_tendon_reproduces_every_ceinms_output() {
    let run = run("subject_3dof.xml", "trial_3dof.xml", "exec_stiff.xml");
    for file in PRINTED {
        let ours = run.output(file).unwrap();
        let (rel, abs) = compare(file, &ours, &reference(file), 1e-4, 1e-5);
        println!(
            "{file:<18} worst relative {rel:.2e} (|ref| > 1e-3), worst absolute {abs:.2e} elsewhere"
        );
    }
}

/// CEINMS online (`exec_exp_stiff_on.xml`): the fibre velocity from the spline through the
/// last 15 frames, so the first frames differ from the offline run (velocity 0 at the first).
#[test]
fn online_mode_reproduces_every_ceinms_output() {
    let run = run(
        "subject_3dof.xml",
        "trial_3dof.xml",
        "exec_exp_stiff_on.xml",
    );
    let dir = outputs_mode("exp_stiff_on");
    for file in PRINTED {
        let ours = run.output(file).unwrap();
        let (rel, abs) = compare(file, &ours, &read_output(&dir, file), 1e-4, 1e-5);
        println!(
            "online {file:<18} worst relative {rel:.2e} (|ref| > 1e-3), worst absolute {abs:.2e}"
        );
    }
    // The test tells online from offline: their torques differ by more than the tolerance.
    let offline = reference(CeinmsOutput::Torques);
    let online = run.output(CeinmsOutput::Torques).unwrap();
    let gap = (online.column_at(0)[0] - offline.column_at(0)[0]).abs();
    assert!(
        gap > 1.0,
        "online and offline hip torque at t = 0.01 differ by {gap}"
    );
}

/// CEINMS with `<piecewise/>` and this subject's shape factor −0.5: outside Manal & Buchanan's
/// (0, 0.12], CEINMS's Newton solve for the curve diverges and its curve is 0 below the node
/// (x0 = 0.662, never reached by these envelopes), so every activation it wrote is 0 and its
/// forces are the passive ones. Impulso refuses the subject, naming the MTU and the field, and
/// the passive model (zero excitation) gives CEINMS's seven files.
#[test]
fn piecewise_with_a_negative_shape_factor_is_refused_and_ceinms_output_is_passive() {
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let piecewise = read_execution(inputs().join("exec_pw_stiff_off.xml")).unwrap();
    assert_eq!(piecewise.activation, ActivationModel::Piecewise);
    let err = CeinmsModel::new(&subject, &piecewise)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("add_brev_r") && err.contains("shape_factor") && err.contains("(0, 0.12]"),
        "{err}"
    );
    let dir = outputs_mode("pw_stiff_off");
    let activations = read_output(&dir, CeinmsOutput::Activations);
    assert!(
        (0..activations.n_columns()).all(|c| activations.column_at(c).iter().all(|&a| a == 0.0))
    );

    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let trial =
        CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
    let model = CeinmsModel::new(
        &subject,
        &read_execution(inputs().join("exec_stiff.xml")).unwrap(),
    )
    .unwrap();
    let mut passive = model.prepare(&trial).unwrap();
    passive
        .excitations
        .iter_mut()
        .flatten()
        .for_each(|e| *e = 0.0);
    let run = model.run(&passive).unwrap();
    for file in PRINTED {
        compare(
            file,
            &run.output(file).unwrap(),
            &read_output(&dir, file),
            1e-4,
            1e-5,
        );
    }
}

/// Within its range (A = 0.1) the run's activations are CEINMS's filter followed by the
/// piecewise curve (the curve itself is tested in `impulso-activation`); CEINMS has no output
/// for a valid piecewise shape factor on this case.
#[test]
fn piecewise_activation_runs_within_its_range() {
    let mut subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    for m in &mut subject.mtus {
        m.shape_factor = 0.1;
    }
    let piecewise = read_execution(inputs().join("exec_pw_stiff_off.xml")).unwrap();
    let generator = read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
    let trial =
        CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
    let model = CeinmsModel::new(&subject, &piecewise).unwrap();
    let prepared = model.prepare(&trial).unwrap();
    let run = model.run(&prepared).unwrap();
    let curve = impulso_activation::PiecewiseShape::new("soleus_r", 0.1).unwrap();
    let soleus = subject.mtu_index("soleus_r").unwrap();
    let params = model.activation_parameters()[soleus];
    let mut filter = impulso_activation::ActivationFilter::new(
        "soleus_r",
        impulso_activation::ActivationParameters::new(params.c1, params.c2, -0.5),
        impulso_activation::Startup::Ceinms,
    )
    .unwrap();
    assert_eq!(prepared.pre_roll(), 0);
    for (k, &e) in prepared.excitations[soleus].iter().enumerate() {
        filter.step(e).unwrap();
        let expected = curve.eval(filter.neural_activation()).clamp(0.0, 1.0);
        assert!(
            (run.traces[soleus].activation[k] - expected).abs() < 1e-15,
            "frame {k}"
        );
    }
    assert!(run.traces[soleus].activation.iter().any(|&a| a > 0.05));
}

#[test]
fn six_dof_subject_gives_the_same_mtus_and_the_same_three_torques() {
    let run6 = run("subject_6dof.xml", "trial_6dof.xml", "exec_stiff.xml");
    for file in PRINTED.iter().skip(1) {
        compare(
            file,
            &run6.output(*file).unwrap(),
            &reference(*file),
            1e-4,
            1e-5,
        );
    }
    let torques = reference(CeinmsOutput::Torques);
    let ours = run6.output(CeinmsOutput::Torques).unwrap();
    assert_eq!(ours.n_columns(), 6);
    let shared = ours
        .select(&["hip_flexion_r", "knee_angle_r", "ankle_angle_r"])
        .unwrap();
    compare("Torques (6 DOF)", &shared, &torques, 1e-4, 1e-5);
}

#[test]
fn written_files_read_back_as_the_run() {
    let run = run("subject_3dof.xml", "trial_3dof.xml", "exec_stiff.xml");
    let dir = tempfile::tempdir().unwrap();
    run.write(dir.path()).unwrap();
    for file in CeinmsOutput::OPEN_LOOP {
        let back = impulso_io::read_storage(dir.path().join(format!("{}.sto", file.file_stem())))
            .unwrap()
            .series;
        let ours = run.output(file).unwrap();
        // Six significant digits, as CEINMS prints.
        compare(file, &back, &ours, 5.1e-6, 1e-300);
    }
}

/// The objective CEINMS reported before calibrating (PEERS.md: 117.8 stiff, 101.2 elastic,
/// printed to one decimal): the model, the penalty and `minimizeTorqueError` together.
#[test]
fn starting_objectives_are_ceinms_s() {
    for (execution, ceinms) in [("exec_stiff.xml", 117.8), ("exec_eq.xml", 101.2)] {
        let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
        let generator =
            read_excitation_generator(inputs().join("excitationGenerator.xml")).unwrap();
        let trial =
            CeinmsTrial::load_file(inputs().join("trial_3dof.xml"), &subject, &generator).unwrap();
        let model =
            CeinmsModel::new(&subject, &read_execution(inputs().join(execution)).unwrap()).unwrap();
        let prepared = model.prepare(&trial).unwrap();
        let run = model.run(&prepared).unwrap();
        let dofs: Vec<String> = run.dof_names.clone();
        let objective = TorqueErrorObjective::new(&model, &prepared, &dofs).unwrap();
        let f = objective.evaluate(&run.torques, run.total_penalty());
        println!("{execution}: starting objective {f:.4} (CEINMS {ceinms})");
        assert!(
            (f - ceinms).abs() < 0.05,
            "{execution}: {f} vs CEINMS {ceinms}"
        );
    }
}

/// CEINMS's `NormFiberVelocities.sto` is not among the fixtures: it is its fibre velocity over
/// `l_opt v_max`, clipped to ±1, which CEINMS's `FiberVelocities.sto` and the subject give.
#[test]
fn normalised_velocities_follow_ceinms_velocities() {
    let run = run("subject_3dof.xml", "trial_3dof.xml", "exec_stiff.xml");
    let subject = read_subject(inputs().join("subject_3dof.xml")).unwrap();
    let velocities = reference(CeinmsOutput::FiberVelocities);
    let ours = run.output(CeinmsOutput::NormFiberVelocities).unwrap();
    for (m, mtu) in subject.mtus.iter().enumerate() {
        let scale = mtu.optimal_fibre_length * mtu.max_contraction_velocity();
        let derived: Vec<f64> = velocities
            .column(&mtu.name)
            .unwrap()
            .iter()
            .map(|v| (v / scale).clamp(-1.0, 1.0))
            .collect();
        for (k, (o, r)) in ours.column_at(m).iter().zip(&derived).enumerate() {
            assert!(
                (o - r).abs() <= 1e-4 * r.abs() + 1e-6,
                "{} frame {k}: {o} vs {r}",
                mtu.name
            );
        }
    }
}
