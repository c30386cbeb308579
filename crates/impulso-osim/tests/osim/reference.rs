//! Lengths, moment arms and parameters of the 34 gait2392 MTUs against OpenSim 4.6
//! (`fixtures/opensim-reference`, computed with `Muscle.getLength` and
//! `Muscle.computeMomentArm`; see its README).

use std::collections::BTreeSet;

use impulso_core::ids::gait2392;
use impulso_io::csv::{Table, read_table};
use impulso_osim::Model;

use crate::{fixtures, gait2392_model};

/// The tolerance of the issue: 1e-6 m everywhere, for lengths and moment arms.
const TOLERANCE: f64 = 1e-6;

fn reference(file: &str) -> Table {
    read_table(fixtures().join("opensim-reference").join(file)).unwrap()
}

/// The worst disagreement found over a reference table.
#[derive(Debug, Default)]
struct Worst {
    length: f64,
    length_at: String,
    moment_arm: f64,
    moment_arm_at: String,
    spanned_columns: usize,
    rows: usize,
}

/// Evaluates the 34 MTUs at every row's pose (the six right-leg DOFs from the table, every
/// other coordinate at its default, 0) and compares with the table's lengths and the moment
/// arms of its spanned pairs; the pairs without a column must be exactly zero.
fn compare(model: &Model, table: &Table) -> Worst {
    let mtus = gait2392::mtus();
    let dofs = gait2392::dofs();
    let muscles: Vec<&str> = mtus.iter().map(|m| m.name.as_str()).collect();
    let coordinates: Vec<&str> = dofs.iter().map(|d| d.name.as_str()).collect();
    let mut evaluator = model.evaluator(&muscles, &coordinates).unwrap();
    let slots: Vec<usize> = coordinates
        .iter()
        .map(|c| model.coordinate_index(c).unwrap())
        .collect();
    let angles: Vec<Vec<f64>> = dofs
        .iter()
        .map(|d| table.column(&format!("q_{}_deg", d.aliases[0])).unwrap())
        .collect();
    let lengths: Vec<Vec<f64>> = mtus
        .iter()
        .map(|m| table.column(&format!("L_{}", m.short_name)).unwrap())
        .collect();
    // (muscle, dof) -> reference column, for the spanned pairs only.
    let mut moment_arms = Vec::new();
    for (m, mtu) in mtus.iter().enumerate() {
        for (c, dof) in dofs.iter().enumerate() {
            let name = format!("MA_{}__{}", mtu.short_name, dof.aliases[0]);
            if table.headers().contains(&name) {
                moment_arms.push((m, c, name.clone(), table.column(&name).unwrap()));
            }
        }
    }
    let mut worst = Worst {
        spanned_columns: moment_arms.len(),
        rows: table.len(),
        ..Worst::default()
    };
    let mut q = model.default_coordinates();
    for row in 0..table.len() {
        for (k, &slot) in slots.iter().enumerate() {
            q[slot] = angles[k][row].to_radians();
        }
        let frame = evaluator.evaluate(&q).unwrap();
        for (m, mtu) in mtus.iter().enumerate() {
            let d = (frame.length(m) - lengths[m][row]).abs();
            if d > worst.length {
                worst.length = d;
                worst.length_at = format!("{} at line {}", mtu.short_name, table.line_of(row));
            }
        }
        for (m, c, name, values) in &moment_arms {
            let d = (frame.moment_arm(*m, *c) - values[row]).abs();
            if d > worst.moment_arm {
                worst.moment_arm = d;
                worst.moment_arm_at = format!("{name} at line {}", table.line_of(row));
            }
        }
        for m in 0..mtus.len() {
            for c in 0..dofs.len() {
                if !moment_arms
                    .iter()
                    .any(|(mm, cc, _, _)| (*mm, *cc) == (m, c))
                {
                    assert_eq!(
                        frame.moment_arm(m, c),
                        0.0,
                        "{} about {}",
                        mtus[m].name,
                        dofs[c].name
                    );
                }
            }
        }
    }
    worst
}

fn check(file: &str, expected_rows: usize) {
    let model = gait2392_model();
    let worst = compare(&model, &reference(file));
    println!("{file}: {worst:?}");
    assert_eq!(worst.rows, expected_rows, "{file}");
    assert_eq!(worst.spanned_columns, 96, "{file}");
    assert!(worst.length < TOLERANCE, "{file}: {worst:?}");
    assert!(worst.moment_arm < TOLERANCE, "{file}: {worst:?}");
}

#[test]
fn single_dof_sweeps_match_opensim() {
    check("mtu_sweep1d_gait2392.csv", 306);
}

#[test]
fn hip_knee_grid_matches_opensim() {
    check("mtu_grid_hipknee_gait2392.csv", 882);
}

#[test]
fn knee_ankle_grid_matches_opensim() {
    check("mtu_grid_kneeankle_gait2392.csv", 360);
}

#[test]
fn real_gait_matches_opensim() {
    check("mtu_walk36_first10s_gait2392generic.csv", 1001);
}

#[test]
fn scaled_subject_walking_matches_opensim() {
    // The scaled subject01 model of OpenSim's Gait2392 pipeline (MultiplierFunction-scaled
    // knee and patella splines), every 5th frame of its walking trial.
    let model = Model::from_file(fixtures().join("osim/subject01_simbody_34.osim")).unwrap();
    let table = read_table(fixtures().join("osim/mtu_walk1_subject01scaled_every5.csv")).unwrap();
    let worst = compare(&model, &table);
    println!("subject01 walk1: {worst:?}");
    assert_eq!((worst.rows, worst.spanned_columns), (43, 96));
    assert!(worst.length < TOLERANCE, "{worst:?}");
    assert!(worst.moment_arm < TOLERANCE, "{worst:?}");
    // Its scaled parameters.
    let params = reference("muscle_params_gait2392.csv");
    let names = params.text_column("osim_name").unwrap();
    let lopt = params.column("subject01_optimal_fiber_length_m").unwrap();
    let lts = params.column("subject01_tendon_slack_length_m").unwrap();
    let neutral = params.column("subject01_mtu_length_neutral_m").unwrap();
    let mut evaluator = model.evaluator(&names, &[] as &[&str]).unwrap();
    let frame = evaluator.evaluate(&model.default_coordinates()).unwrap();
    for (i, name) in names.iter().enumerate() {
        let p = model.muscle(name).unwrap().parameters;
        let printed = |v: f64| -> f64 { format!("{v:.7e}").parse().unwrap() };
        assert_eq!(printed(p.optimal_fiber_length()), lopt[i], "{name}");
        assert_eq!(printed(p.tendon_slack_length()), lts[i], "{name}");
        assert!((frame.length(i) - neutral[i]).abs() < TOLERANCE, "{name}");
    }
}

#[test]
fn spanned_pairs_are_the_96_opensim_finds() {
    let model = gait2392_model();
    let table = reference("mtu_spanning_gait2392.csv");
    let dofs = gait2392::dofs();
    let names = table.text_column("osim_name").unwrap();
    let mut ours = BTreeSet::new();
    let mut theirs = BTreeSet::new();
    for dof in &dofs {
        let column = table
            .column(&format!("maxabs_MA_{}_m", dof.aliases[0]))
            .unwrap();
        for (name, value) in names.iter().zip(column) {
            // OpenSim returns round-off (up to 1.7e-16 m) for pairs it does not span.
            if value > 1e-12 {
                theirs.insert((name.to_string(), dof.name.clone()));
            }
        }
    }
    for name in &names {
        for c in model.spanned_coordinates(name).unwrap() {
            let coordinate = &model.coordinates()[c].name;
            if dofs.index_of(coordinate).is_some() {
                ours.insert((name.to_string(), coordinate.clone()));
            }
        }
    }
    assert_eq!(theirs.len(), 96);
    assert_eq!(ours, theirs);
}

#[test]
fn muscle_parameters_match_opensim() {
    let model = gait2392_model();
    let table = reference("muscle_params_gait2392.csv");
    let names = table.text_column("osim_name").unwrap();
    let columns = [
        "max_isometric_force_N",
        "optimal_fiber_length_m",
        "tendon_slack_length_m",
        "pennation_angle_at_optimal_rad",
        "max_contraction_velocity_Lopt_per_s",
        "mtu_length_neutral_m",
        "n_path_points",
        "n_wrap_objects",
    ];
    let values: Vec<Vec<f64>> = columns.iter().map(|c| table.column(c).unwrap()).collect();
    let mut evaluator = model.evaluator(&names, &[] as &[&str]).unwrap();
    let neutral = evaluator.evaluate(&model.default_coordinates()).unwrap();
    assert_eq!(names.len(), 34);
    for (i, name) in names.iter().enumerate() {
        let muscle = model.muscle(name).unwrap();
        let p = &muscle.parameters;
        assert_eq!(muscle.class, "Thelen2003Muscle");
        assert_eq!(p.max_isometric_force(), values[0][i], "{name}");
        assert_eq!(p.optimal_fiber_length(), values[1][i], "{name}");
        assert_eq!(p.tendon_slack_length(), values[2][i], "{name}");
        // The reference prints 8 significant digits of the angle (0.08726646 for 5°).
        let printed: f64 = format!("{:.7e}", p.pennation_angle_at_optimal())
            .parse()
            .unwrap();
        assert_eq!(printed, values[3][i], "{name}");
        assert_eq!(p.max_contraction_velocity(), values[4][i], "{name}");
        assert!(
            (neutral.length(i) - values[5][i]).abs() < TOLERANCE,
            "{name}"
        );
        assert_eq!(muscle.path_points.len() as f64, values[6][i], "{name}");
        assert_eq!(muscle.wrap_objects.len() as f64, values[7][i], "{name}");
    }
}
