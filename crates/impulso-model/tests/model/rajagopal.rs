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
fn a_rajagopal_subject_has_its_wrapped_muscles_and_matches_opensim_along_the_walk() {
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

    // The walk's poses (radians), the splines' lengths and knee moment arms against OpenSim's.
    let table = read_table(dir.join("subject_scaled_walk_walk.csv")).unwrap();
    let time: Vec<f64> = (0..table.len()).map(|i| i as f64 * 0.02).collect();
    let columns: Vec<Vec<f64>> = DOFS
        .iter()
        .map(|d| table.column(&format!("q_{d}")).unwrap())
        .collect();
    let angles = TimeSeries::new(time, DOFS.map(String::from).to_vec(), columns).unwrap();
    let geometry = TrialGeometry::from_angles(&subject, &angles).unwrap();
    let knee = subject
        .dofs
        .iter()
        .position(|d| d == "knee_angle_r")
        .unwrap();
    for (m, mtu) in subject.mtus.iter().enumerate() {
        let opensim: Vec<f64> = table
            .column(&format!("L_{}", mtu.name))
            .unwrap()
            .iter()
            .map(|nm| nm * 1e-9)
            .collect();
        let worst = geometry
            .mtu_length(m)
            .iter()
            .zip(&opensim)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let pair = subject
            .moment_arm_pairs()
            .iter()
            .position(|&p| p == (m, knee));
        let worst_arm = pair.map_or(0.0, |p| {
            let opensim = table
                .column(&format!("MA_{}__knee_angle_r", mtu.name))
                .unwrap();
            geometry
                .moment_arm(p)
                .iter()
                .zip(&opensim)
                .map(|(a, b)| (a - b * 1e-9).abs())
                .fold(0.0, f64::max)
        });
        println!(
            "{:<10} spline vs OpenSim along the walk: length {worst:.1e} m, knee moment arm {worst_arm:.1e} m",
            mtu.name
        );
        // Two kinds of wrapped path a spline of the length cannot follow (docs/model.md, "Not
        // done"): the gastrocnemii wrap over two cylinders, OpenSim's length steps as its
        // passes stop (0.5 mm) and its moment arm is not the slope of its length; the gluteus
        // maximus's quadrant-constrained cylinder engages with a jump of the length across a
        // curved surface of hip poses. Their bounds only catch a regression.
        let (length_bound, arm_bound) = match mtu.name.as_str() {
            "gasmed_r" => (2e-4, 2.5e-2),
            "glmax1_r" => (3.5e-3, 1e-3),
            _ => (2e-5, 5e-4),
        };
        assert!(worst < length_bound, "{}: length {worst:e} m", mtu.name);
        assert!(
            worst_arm < arm_bound,
            "{}: knee moment arm {worst_arm:e} m",
            mtu.name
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
            let mut options =
                MtuOptions::opensim_millard2012(per_mtu.of(name).min_norm_active_fiber_length);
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
