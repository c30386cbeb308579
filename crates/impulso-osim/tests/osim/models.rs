//! Two small models built to exercise what gait2392 does not (every joint class, every
//! function class, offset frames with orientations, a reversed joint, coordinates beyond their
//! splines' knots and their ranges, four muscle classes, the OpenSim 3 layout), against OpenSim
//! 4.6 (`scripts/osim_reference_models.py`, `fixtures/osim/`).

use impulso_io::csv::read_table;
use impulso_osim::Model;

use crate::fixtures;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x`, `Rx(θ₁)·y`, `Rx(θ₁)·Ry(θ₂)·z`: the axis coordinate `i` of a body-fixed x-y-z sequence
/// turns about, in the parent frame.
fn euler_rate_axis(angles: &[f64], i: usize) -> Vec<f64> {
    let (s1, c1) = angles[0].sin_cos();
    let (s2, c2) = angles[1].sin_cos();
    match i {
        0 => vec![1.0, 0.0, 0.0],
        1 => vec![0.0, c1, s1],
        _ => vec![s2, -s1 * c2, c1 * c2],
    }
}

/// Worst |Impulso − OpenSim| of (lengths, moment arms) over every pose, muscle and coordinate
/// of `csv`.
fn compare(model: &Model, csv: &str, ball: &[&str]) -> (f64, f64, usize) {
    let table = read_table(fixtures().join("osim").join(csv)).unwrap();
    let muscles: Vec<String> = table
        .headers()
        .iter()
        .filter_map(|h| h.strip_prefix("L_").map(str::to_string))
        .collect();
    let coordinates: Vec<String> = model.coordinates().iter().map(|c| c.name.clone()).collect();
    let mut evaluator = model.evaluator(&muscles, &coordinates).unwrap();
    let q: Vec<Vec<f64>> = coordinates
        .iter()
        .map(|c| table.column(&format!("q_{c}")).unwrap())
        .collect();
    let (mut worst_length, mut worst_arm) = (0.0f64, 0.0f64);
    for row in 0..table.len() {
        let pose: Vec<f64> = q.iter().map(|column| column[row]).collect();
        let frame = evaluator.evaluate(&pose).unwrap();
        for (m, muscle) in muscles.iter().enumerate() {
            let reference = table.column(&format!("L_{muscle}")).unwrap()[row];
            worst_length = worst_length.max((frame.length(m) - reference).abs());
            let opensim = |coordinate: &str| {
                table.column(&format!("MA_{muscle}__{coordinate}")).unwrap()[row]
            };
            for (c, coordinate) in coordinates.iter().enumerate() {
                let reference = match ball.iter().position(|b| b == coordinate) {
                    // OpenSim's computeMomentArm about a BallJoint coordinate is the moment arm
                    // about the parent frame's x, y or z axis (Simbody's generalised speeds are
                    // the angular velocity); −∂l/∂q is its projection on that coordinate's
                    // Euler-rate axis A_i (body-fixed x-y-z: x, Rx·y, Rx·Ry·z).
                    Some(i) => {
                        let angles: Vec<f64> = ball
                            .iter()
                            .map(|b| pose[coordinates.iter().position(|c| c == b).unwrap()])
                            .collect();
                        let about_axes: Vec<f64> = ball.iter().map(|b| opensim(b)).collect();
                        dot(&euler_rate_axis(&angles, i), &about_axes)
                    }
                    None => opensim(coordinate),
                };
                let d = (frame.moment_arm(m, c) - reference).abs();
                assert!(
                    d < 1e-9,
                    "{csv} line {}: {muscle} about {coordinate}: {} vs OpenSim {reference}",
                    table.line_of(row),
                    frame.moment_arm(m, c)
                );
                worst_arm = worst_arm.max(d);
            }
        }
    }
    (worst_length, worst_arm, table.len())
}

#[test]
fn every_joint_and_function_class_matches_opensim() {
    let model = Model::from_file(fixtures().join("osim/joints_and_functions.osim")).unwrap();
    let classes: Vec<&str> = model.joints().iter().map(|j| j.class.as_str()).collect();
    for class in [
        "FreeJoint",
        "UniversalJoint",
        "CustomJoint",
        "PinJoint",
        "SliderJoint",
        "GimbalJoint",
        "BallJoint",
        "WeldJoint",
        "PlanarJoint",
    ] {
        assert!(classes.contains(&class), "{class}");
    }
    let (length, arm, rows) = compare(
        &model,
        "joints_and_functions_opensim46.csv",
        &["b1", "b2", "b3"],
    );
    println!(
        "joints_and_functions: worst length {length:e} m, moment arm {arm:e} m over {rows} poses"
    );
    assert_eq!(rows, 40);
    assert!(length < 1e-12, "{length}");
    // The path actuator is read as a note, the wrapping path is refused by name.
    assert!(
        model
            .notes()
            .iter()
            .any(|n| n.contains("PathActuator 'actuator'")),
        "{:?}",
        model.notes()
    );
    assert!(
        model
            .notes()
            .iter()
            .any(|n| n.contains("BallJoint 'elbow'")),
        "{:?}",
        model.notes()
    );
    // Its wrapped path is computed (OpenSim's numbers for wrapping: tests/osim/wrapping.rs).
    assert_eq!(
        model.muscles_with_wrapping(),
        vec![("wrapped", &["calf".to_string()][..])]
    );
    assert!(model.evaluator(&["wrapped"], &["knee"]).is_ok());
    let classes: Vec<&str> = model.muscles().iter().map(|m| m.class.as_str()).collect();
    assert_eq!(
        classes,
        [
            "Millard2012EquilibriumMuscle",
            "Thelen2003Muscle",
            "RigidTendonMuscle",
            "DeGrooteFregly2016Muscle",
            "Thelen2003Muscle",
            "Thelen2003Muscle"
        ]
    );
}

#[test]
fn the_opensim3_layout_matches_opensim() {
    let model = Model::from_file(fixtures().join("osim/legacy_opensim3.osim")).unwrap();
    assert_eq!(model.version(), Some(30000));
    assert_eq!(model.bodies(), ["ground", "femur", "tibia"]);
    let (length, arm, rows) = compare(&model, "legacy_opensim3_opensim46.csv", &[]);
    println!("legacy_opensim3: worst length {length:e} m, moment arm {arm:e} m over {rows} poses");
    assert_eq!(rows, 30);
    assert!(length < 1e-12, "{length}");
}

#[test]
fn natural_cubic_spline_reads_as_a_simm_spline() {
    // OpenSim 4.6 gives identical lengths for this model with its spline renamed.
    let text = std::fs::read_to_string(fixtures().join("osim/legacy_opensim3.osim")).unwrap();
    let renamed = text
        .replacen("<SimmSpline", "<NaturalCubicSpline", 1)
        .replacen("</SimmSpline>", "</NaturalCubicSpline>", 1);
    assert_ne!(renamed, text);
    let mut results = Vec::new();
    for source in [&text, &renamed] {
        let model = Model::parse(source, "legacy.osim").unwrap();
        let mut evaluator = model.evaluator(&["quad"], &["knee_angle"]).unwrap();
        let mut q = model.default_coordinates();
        q[model.coordinate_index("knee_angle").unwrap()] = -1.7;
        let frame = evaluator.evaluate(&q).unwrap();
        results.push((frame.length(0), frame.moment_arm(0, 0)));
    }
    assert_eq!(results[0], results[1]);
    // OpenSim 4.6: 0.2502883169712022 m at knee_angle = -1.7 (hip at 0).
    assert!(
        (results[0].0 - 0.2502883169712022).abs() < 1e-14,
        "{:?}",
        results[0]
    );
}
