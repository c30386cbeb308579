//! CEINMS 0.9's own outputs for walk36 (stiff tendon), reproduced at every frame to the
//! precision CEINMS printed them with.

use impulso_ceinms::*;
use impulso_core::TimeSeries;

use crate::common::{inputs, outputs_stiff};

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
fn compare(
    file: &str,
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

fn reference(file: &str) -> TimeSeries {
    impulso_io::read_storage(outputs_stiff().join(format!("{file}.sto")))
        .unwrap()
        .series
}

const PRINTED: [&str; 7] = [
    "Torques",
    "Activations",
    "FiberLenghts",
    "NormFiberLengths",
    "FiberVelocities",
    "PennationAngles",
    "MuscleForces",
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

#[test]
fn six_dof_subject_gives_the_same_mtus_and_the_same_three_torques() {
    let run6 = run("subject_6dof.xml", "trial_6dof.xml", "exec_stiff.xml");
    for file in PRINTED.iter().skip(1) {
        compare(
            file,
            &run6.output(file).unwrap(),
            &reference(file),
            1e-4,
            1e-5,
        );
    }
    let torques = reference("Torques");
    let ours = run6.output("Torques").unwrap();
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
    for file in OUTPUT_FILES {
        let back = impulso_io::read_storage(dir.path().join(format!("{file}.sto")))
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
    let velocities = reference("FiberVelocities");
    let ours = run.output("NormFiberVelocities").unwrap();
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
