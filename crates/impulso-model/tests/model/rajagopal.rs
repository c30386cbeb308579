//! A subject built from the scaled Rajagopal walking subject's `.osim` (wrap cylinders, the
//! patella coupled to the knee): its quadriceps, hamstrings, gastrocnemii and gluteus maximus,
//! Rajagopal's strength groups, and spline kinematics fitted from the exact wrapped paths,
//! checked against OpenSim 4.6 along the walking trial (`fixtures/osim/wrap/`).

use impulso_core::TimeSeries;
use impulso_io::csv::read_table;
use impulso_model::{OsimSubjectOptions, TrialGeometry, subject_from_osim};

use crate::common::fixtures;

const DOFS: [&str; 5] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
];

#[test]
fn a_rajagopal_subject_has_its_wrapped_muscles_and_strength_groups() {
    let dir = fixtures().join("osim/wrap");
    let model = impulso_osim::Model::from_file(dir.join("subject_scaled_walk.osim")).unwrap();
    let muscles = [
        "recfem_r",
        "vaslat_r",
        "semimem_r",
        "gasmed_r",
        "glmax1_r",
        "soleus_r",
    ];
    let options = OsimSubjectOptions {
        dofs: DOFS.map(String::from).to_vec(),
        muscles: muscles.map(String::from).to_vec(),
        ..OsimSubjectOptions::default()
    };
    let (subject, _) = subject_from_osim(&model, &options, &|_, _| {}).unwrap();
    let dofs_of = |name: &str| subject.mtus[subject.mtu_index(name).unwrap()].dofs.clone();
    assert_eq!(dofs_of("recfem_r"), DOFS[..4]);
    assert_eq!(dofs_of("vaslat_r"), ["knee_angle_r"]);
    assert_eq!(dofs_of("gasmed_r"), ["knee_angle_r", "ankle_angle_r"]);
    let group = |name: &str| {
        subject
            .strength_groups
            .iter()
            .find(|g| g.mtus.iter().any(|m| m == name))
            .map(|g| g.name.as_str())
    };
    assert_eq!(group("recfem_r"), Some("biarticular quadriceps"));
    assert_eq!(group("gasmed_r"), Some("biarticular calf"));
    assert_eq!(group("glmax1_r"), Some("uniarticular hip extensors"));
    // Their splines along the walk: every_right_leg_spline_of_a_rajagopal_subject_along_the_walk.
}

/// The five DOFs and the two the toe muscles span too, as the walk's columns give them.
const WALK_DOFS: [&str; 7] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
    "subtalar_angle_r",
    "mtp_angle_r",
];

/// The subject's spline geometry along the walk (every 2nd frame) and the subject's DOF index
/// of each of [`DOFS`].
fn walk_geometry(
    subject: &impulso_model::Subject,
    table: &impulso_io::csv::Table,
) -> (TrialGeometry, Vec<usize>) {
    let time: Vec<f64> = (0..table.len()).map(|i| i as f64 * 0.02).collect();
    let columns: Vec<Vec<f64>> = WALK_DOFS
        .iter()
        .map(|d| table.column(&format!("q_{d}")).unwrap())
        .collect();
    let angles = TimeSeries::new(time, WALK_DOFS.map(String::from).to_vec(), columns).unwrap();
    let geometry = TrialGeometry::from_angles(subject, &angles).unwrap();
    let index = DOFS
        .iter()
        .map(|d| subject.dofs.iter().position(|s| s == d).unwrap())
        .collect();
    (geometry, index)
}

fn worst_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Every right-leg muscle of the subject by splines along the walk, against OpenSim 4.6 and
/// against the slope of the exact length (`−∂l/∂q` by central differences of impulso-osim's
/// exact paths, which equal OpenSim's to 0.5 nm): a spline's moment arm is the slope of its
/// length, so the second is the fit's own error, the first adds where OpenSim's
/// `computeMomentArm` is not that slope (the gastrocnemii: up to 18 mm,
/// `scripts/osim_wrap_slope_vs_moment_arm.py`). The table of `docs/model.md`.
#[test]
fn every_right_leg_spline_of_a_rajagopal_subject_along_the_walk() {
    let dir = fixtures().join("osim/wrap");
    let model = impulso_osim::Model::from_file(dir.join("subject_scaled_walk.osim")).unwrap();
    let table = read_table(dir.join("subject_scaled_walk_walk.csv")).unwrap();
    let muscles: Vec<String> = table
        .headers()
        .iter()
        .filter_map(|h| h.strip_prefix("L_").map(str::to_string))
        .collect();
    assert_eq!(muscles.len(), 40);
    let options = OsimSubjectOptions {
        dofs: DOFS.map(String::from).to_vec(),
        muscles: muscles.clone(),
        ..OsimSubjectOptions::default()
    };
    let (subject, _) = subject_from_osim(&model, &options, &|_, _| {}).unwrap();
    let (geometry, dof_index) = walk_geometry(&subject, &table);
    // The exact lengths at the walk's poses, each DOF moved by ±h.
    let none: [&str; 0] = [];
    let mut exact = model.evaluator(&muscles, &none).unwrap();
    let given: Vec<(usize, Vec<f64>)> = WALK_DOFS
        .iter()
        .map(|d| {
            let c = model.require_coordinate(d).unwrap();
            (c, table.column(&format!("q_{d}")).unwrap())
        })
        .collect();
    let h = 1e-4;
    let mut lengths_at = |row: usize, moved: Option<(usize, f64)>| {
        let mut q = model.default_coordinates();
        for (c, values) in &given {
            q[*c] = values[row];
        }
        if let Some((d, by)) = moved {
            q[given[d].0] += by;
        }
        model.apply_couplers(&mut q);
        exact.evaluate(&q).unwrap().lengths().to_vec()
    };
    // slope[row][d][m]: −∂l/∂q of DOFS[d].
    let slope: Vec<Vec<Vec<f64>>> = (0..table.len())
        .map(|row| {
            (0..DOFS.len())
                .map(|d| {
                    let plus = lengths_at(row, Some((d, h)));
                    let minus = lengths_at(row, Some((d, -h)));
                    plus.iter()
                        .zip(&minus)
                        .map(|(p, m)| -(p - m) / (2.0 * h))
                        .collect()
                })
                .collect()
        })
        .collect();
    let pairs = subject.moment_arm_pairs();
    let mut table_rows = Vec::new();
    for (m, name) in muscles.iter().enumerate() {
        let s = subject.mtu_index(name).unwrap();
        let opensim: Vec<f64> = table
            .column(&format!("L_{name}"))
            .unwrap()
            .iter()
            .map(|nm| nm * 1e-9)
            .collect();
        let length = worst_difference(geometry.mtu_length(s), &opensim);
        let (mut arm_opensim, mut arm_slope) = (0.0f64, 0.0f64);
        for (d, dof) in DOFS.iter().enumerate() {
            let Some(p) = pairs.iter().position(|&p| p == (s, dof_index[d])) else {
                continue;
            };
            let spline = geometry.moment_arm(p);
            if let Ok(column) = table.column(&format!("MA_{name}__{dof}")) {
                let opensim: Vec<f64> = column.iter().map(|nm| nm * 1e-9).collect();
                arm_opensim = arm_opensim.max(worst_difference(spline, &opensim));
            }
            let slopes: Vec<f64> = slope.iter().map(|row| row[d][m]).collect();
            arm_slope = arm_slope.max(worst_difference(spline, &slopes));
        }
        println!(
            "{name:<10} spline along the walk: length vs OpenSim {length:.1e} m; moment arms (hip, knee, ankle) vs OpenSim {arm_opensim:.1e} m, vs the slope of the exact length {arm_slope:.1e} m"
        );
        table_rows.push((name.clone(), length, arm_opensim, arm_slope));
    }
    for (name, length, arm_opensim, arm_slope) in &table_rows {
        // Bounds that catch a regression only (docs/model.md): the gastrocnemii (OpenSim's
        // passes stop at 0.5 mm: steps of the length; their moment arm is not its slope),
        // glmax1 (its quadrant-constrained cylinder engages with a jump of 3.5–4 mm within
        // 0.05° of hip angle), iliacus and psoas (where their cylinder engages, a kink across
        // a curved surface of hip poses that the 3-D grid resolves only with more nodes:
        // `refine` 4 for 3-D splines takes them to 4.7e-5 and 1.0e-4 m).
        let (length_bound, opensim_bound, slope_bound) = match name.as_str() {
            "gasmed_r" | "gaslat_r" => (2e-4, 2.5e-2, 1e-2),
            "glmax1_r" => (5e-3, 1e-1, 1e-1),
            "iliacus_r" | "psoas_r" => (1e-3, 2e-2, 2e-2),
            _ => (5e-5, 1e-3, 1e-3),
        };
        assert!(*length < length_bound, "{name}: length {length:e} m");
        assert!(
            *arm_opensim < opensim_bound,
            "{name}: moment arm vs OpenSim {arm_opensim:e} m"
        );
        assert!(
            *arm_slope < slope_bound,
            "{name}: moment arm vs slope {arm_slope:e} m"
        );
    }
}

/// The scaled subject's own curves (`CurveChoice::Model`): Millard2012 from each muscle's
/// properties in the `.osim`, through the subject file and back, give OpenSim 4.6's static
/// equilibria (`fixtures/hill/millard2012_equilibrium_subject_scaled_walk.csv`, made by OpenSim).
#[test]
fn the_scaled_subjects_model_curves_are_opensims_millard2012() {
    use impulso_hill::{Mtu, MtuOptions, MtuParameters, TendonModel};
    use impulso_model::{CurveChoice, SubjectCurves, curves_from_osim};

    let model =
        impulso_osim::Model::from_file(fixtures().join("osim/wrap/subject_scaled_walk.osim"))
            .unwrap();
    let names = ["soleus_r", "vaslat_r", "recfem_r", "glmax2_r", "tibant_r"];
    let curves = curves_from_osim(&model, &names, CurveChoice::Model).unwrap();
    let SubjectCurves::Millard2012(per_mtu) = &curves else {
        panic!("not Millard2012: {curves:?}")
    };
    assert!(
        per_mtu.mtus.is_empty(),
        "Rajagopal's muscles share their curve properties"
    );
    let text = serde_json::to_string(&curves).unwrap();
    let back: SubjectCurves = serde_json::from_str(&text).unwrap();
    assert_eq!(back, curves);
    let sets = back.curve_sets(names).unwrap();
    let mtus: Vec<Mtu> = names
        .iter()
        .zip(sets)
        .map(|(name, set)| {
            let m = model.muscle(name).unwrap();
            let p = &m.parameters;
            let params = MtuParameters::new(
                *name,
                p.max_isometric_force(),
                p.optimal_fiber_length(),
                p.tendon_slack_length(),
                p.pennation_angle_at_optimal(),
            )
            .with_max_contraction_velocity(p.max_contraction_velocity())
            .with_optimal_length_change(0.0);
            let mut options = MtuOptions::opensim_millard2012(
                per_mtu.of(name).curves.min_norm_active_fiber_length,
            );
            if m.ignore_tendon_compliance {
                options.tendon = TendonModel::Rigid;
            }
            Mtu::new(params, set, options).unwrap()
        })
        .collect();
    let t = read_table(fixtures().join("hill/millard2012_equilibrium_subject_scaled_walk.csv"))
        .unwrap();
    let muscle = t.text_column("name").unwrap();
    let col = |c: &str| t.column(c).unwrap();
    let (a, lmt, lm, ft) = (
        col("activation"),
        col("mtu_length_m"),
        col("fiber_length_m"),
        col("tendon_force_N"),
    );
    let mut checked = 0;
    for i in 0..t.len() {
        let Some(m) = names.iter().position(|n| *n == muscle[i]) else {
            continue;
        };
        let out = mtus[m].static_equilibrium(lmt[i], a[i]).unwrap();
        assert!(
            (out.fiber_length - lm[i]).abs() <= 1e-6 * lm[i],
            "{} row {i}",
            muscle[i]
        );
        assert!(
            (out.tendon_force - ft[i]).abs() <= 1e-6 * ft[i] + 1e-9,
            "{} row {i}",
            muscle[i]
        );
        checked += 1;
    }
    assert_eq!(checked, 18 * 8 * names.len());
}

/// `CurveChoice::Model` on a muscle class without curves names the MTU and the class.
#[test]
fn a_muscle_class_without_curves_is_named() {
    use impulso_model::{CurveChoice, curves_from_osim};
    let model =
        impulso_osim::Model::from_file(fixtures().join("osim/joints_and_functions.osim")).unwrap();
    let e = curves_from_osim(&model, &["arm_chain"], CurveChoice::Model)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("arm_chain") && e.contains("RigidTendonMuscle"),
        "{e}"
    );
    let e = curves_from_osim(&model, &["hip_knee", "ankle_toe"], CurveChoice::Model)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("ankle_toe") && e.contains("Thelen2003Muscle"),
        "{e}"
    );
    // An explicit choice takes OpenSim's defaults for the other classes.
    assert!(curves_from_osim(&model, &["arm_chain"], CurveChoice::Millard2012).is_ok());
}
