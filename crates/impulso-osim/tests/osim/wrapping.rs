//! Wrapped paths against OpenSim 4.6 (`scripts/osim_wrap_reference.py`,
//! `fixtures/osim/wrap/`): the 40 right-leg muscles of Rajagopal2016, of the scaled walking
//! subject and of RajagopalLaiUhlrich2023 (wrap cylinders, the patella coupled to the knee) at
//! 1000 random poses each and along the walking trial. The tolerances of issue 16: lengths
//! within 1e-6 m for 99 % of muscle-poses and 1e-4 m everywhere, moment arms within 1e-5 m
//! for 99 % and 1e-3 m everywhere. The tail (worst muscles and poses) is printed; run with
//! `--nocapture` to see it.

use impulso_io::csv::read_table;
use impulso_osim::Model;

use crate::fixtures;

/// One disagreement: |Impulso − OpenSim|, what and where.
struct Miss {
    error: f64,
    what: String,
}

/// The disagreements of a model over a reference file.
struct Comparison {
    lengths: Vec<Miss>,
    moment_arms: Vec<Miss>,
}

fn model(name: &str) -> Model {
    Model::from_file(fixtures().join("osim/wrap").join(format!("{name}.osim"))).unwrap()
}

/// The reference's values are nanometres, rounded.
const NM: f64 = 1e-9;

fn compare(model: &Model, csv: &str) -> Comparison {
    let table = read_table(fixtures().join("osim/wrap").join(csv)).unwrap();
    let headers = table.headers();
    let muscles: Vec<String> = headers
        .iter()
        .filter_map(|h| h.strip_prefix("L_").map(str::to_string))
        .collect();
    let given: Vec<String> = headers
        .iter()
        .filter_map(|h| h.strip_prefix("q_").map(str::to_string))
        .collect();
    // The coordinates of the moment arms, in the order they first appear.
    let mut columns: Vec<&str> = Vec::new();
    for h in headers {
        if let Some((_, c)) = h.strip_prefix("MA_").and_then(|h| h.split_once("__"))
            && !columns.contains(&c)
        {
            columns.push(c);
        }
    }
    let mut evaluator = model.evaluator(&muscles, &columns).unwrap();
    let q_columns: Vec<(usize, Vec<f64>)> = given
        .iter()
        .map(|c| {
            let index = model.require_coordinate(c).unwrap();
            (index, table.column(&format!("q_{c}")).unwrap())
        })
        .collect();
    let coupled: Vec<usize> = model.coupled_coordinates().iter().map(|c| c.0).collect();
    let lengths: Vec<Vec<f64>> = muscles
        .iter()
        .map(|m| table.column(&format!("L_{m}")).unwrap())
        .collect();
    let arms: Vec<Vec<Option<Vec<f64>>>> = muscles
        .iter()
        .map(|m| {
            columns
                .iter()
                .map(|c| table.column(&format!("MA_{m}__{c}")).ok())
                .collect()
        })
        .collect();
    let walk = csv.contains("walk_walk");
    let mut out = Comparison {
        lengths: Vec::new(),
        moment_arms: Vec::new(),
    };
    for row in 0..table.len() {
        let mut q = model.default_coordinates();
        for (index, values) in &q_columns {
            // The random poses give the patella's angle as OpenSim's constraint computes
            // it: Impulso computes it from the knee (and checks it); the walk gives it as IK
            // wrote it.
            if walk || !coupled.contains(index) {
                q[*index] = values[row];
            }
        }
        if !walk {
            model.apply_couplers(&mut q);
            for (index, values) in q_columns.iter().filter(|(i, _)| coupled.contains(i)) {
                assert!(
                    (q[*index] - values[row]).abs() < 1e-12,
                    "row {row}: coupler"
                );
            }
        }
        let frame = evaluator.evaluate(&q).unwrap();
        let line = table.line_of(row);
        for (m, muscle) in muscles.iter().enumerate() {
            out.lengths.push(Miss {
                error: (frame.length(m) - lengths[m][row] * NM).abs(),
                what: format!("{csv} line {line}: {muscle}"),
            });
            for (c, coordinate) in columns.iter().enumerate() {
                let ours = frame.moment_arm(m, c);
                match &arms[m][c] {
                    Some(reference) => out.moment_arms.push(Miss {
                        error: (ours - reference[row] * NM).abs(),
                        what: format!("{csv} line {line}: {muscle} about {coordinate}"),
                    }),
                    // OpenSim's moment arm stays below 1e-9 m at every pose.
                    None => assert!(
                        ours.abs() < 2e-9,
                        "{csv} line {line}: {muscle} about {coordinate}: {ours} where OpenSim has none"
                    ),
                }
            }
        }
    }
    out
}

/// Asserts the tolerances on one kind of quantity and prints its tail.
fn check(what: &str, misses: &mut [Miss], most: f64, all: f64) {
    misses.sort_by(|a, b| b.error.total_cmp(&a.error));
    let n = misses.len();
    let beyond = misses.iter().filter(|m| m.error > most).count();
    println!(
        "{what}: {n} values, {beyond} beyond {most:e} m ({:.3} %), worst {:.3e} m, median {:.1e} m",
        100.0 * beyond as f64 / n as f64,
        misses[0].error,
        misses[n / 2].error
    );
    for m in misses.iter().take(6) {
        println!("    {:.3e} m  {}", m.error, m.what);
    }
    // Which muscles the values beyond the first tolerance belong to.
    let mut by_muscle: Vec<(String, usize)> = Vec::new();
    for m in misses.iter().take(beyond) {
        let muscle = m.what.split(": ").nth(1).unwrap_or("").to_string();
        match by_muscle.iter_mut().find(|(name, _)| *name == muscle) {
            Some(entry) => entry.1 += 1,
            None => by_muscle.push((muscle, 1)),
        }
    }
    if !by_muscle.is_empty() {
        let listing: Vec<String> = by_muscle.iter().map(|(m, k)| format!("{m} ×{k}")).collect();
        println!("    beyond {most:e} m: {}", listing.join(", "));
    }
    assert!(
        beyond * 100 <= n,
        "{what}: {beyond} of {n} beyond {most:e} m"
    );
    assert!(
        misses[0].error <= all,
        "{what}: {} > {all:e} m at {}",
        misses[0].error,
        misses[0].what
    );
}

/// The reference is rounded to the nanometre: agreement to its precision.
const PRINTED: f64 = 0.5e-9 + 1e-12;

fn run(name: &str, csv: &str) {
    let model = model(name);
    let mut comparison = compare(&model, csv);
    check(
        &format!("{csv} lengths"),
        &mut comparison.lengths,
        1e-6,
        1e-4,
    );
    check(
        &format!("{csv} moment arms"),
        &mut comparison.moment_arms,
        1e-5,
        1e-3,
    );
    // Beyond the tolerances: every value agrees to the reference's precision.
    for misses in [&comparison.lengths, &comparison.moment_arms] {
        assert!(
            misses[0].error <= PRINTED,
            "{}: {:e} m",
            misses[0].what,
            misses[0].error
        );
    }
}

/// arm26: the triceps' long head and the biceps' long head over WrapEllipsoids (hybrid, with
/// quadrants z and −y; the long triceps also over two cylinders), at 1000 random poses.
#[test]
fn arm26_random_poses_match_opensim() {
    run("arm26", "arm26_random.csv");
}

#[test]
fn rajagopal2016_random_poses_match_opensim() {
    run("Rajagopal2016", "Rajagopal2016_random.csv");
}

#[test]
fn scaled_subject_random_poses_match_opensim() {
    run("subject_scaled_walk", "subject_scaled_walk_random.csv");
}

#[test]
fn scaled_subject_walk_matches_opensim() {
    run("subject_scaled_walk", "subject_scaled_walk_walk.csv");
}

#[test]
fn rajagopal_lai_uhlrich2023_random_poses_match_opensim() {
    run(
        "RajagopalLaiUhlrich2023",
        "RajagopalLaiUhlrich2023_random.csv",
    );
}

/// The walk as a motion file without the patellae (IK angles in degrees, as OpenSim writes
/// them): `Motion` computes `knee_angle_r_beta` from the CoordinateCouplerConstraint, and the
/// lengths and moment arms are OpenSim's (which read IK's own `knee_angle_r_beta`, equal to
/// the knee's angle within IK's 5e-9 rad).
#[test]
fn a_motion_without_the_patella_angle_takes_it_from_the_coupler() {
    use impulso_core::TimeSeries;
    use impulso_osim::motion::Motion;

    let model = model("subject_scaled_walk");
    let table = read_table(fixtures().join("osim/wrap/subject_scaled_walk_walk.csv")).unwrap();
    let names: Vec<String> = table
        .headers()
        .iter()
        .filter_map(|h| h.strip_prefix("q_"))
        .filter(|c| !c.ends_with("_beta"))
        .map(str::to_string)
        .collect();
    let degrees: Vec<Vec<f64>> = names
        .iter()
        .map(|c| {
            let values = table.column(&format!("q_{c}")).unwrap();
            values.iter().map(|v| v.to_degrees()).collect()
        })
        .collect();
    let time: Vec<f64> = (0..table.len()).map(|i| i as f64 * 0.02).collect();
    let series = TimeSeries::new(time, names, degrees).unwrap();
    let motion = Motion::from_series(&model, &series, true).unwrap();
    assert_eq!(motion.coupled, ["knee_angle_r_beta", "knee_angle_l_beta"]);
    assert!(!motion.defaulted.contains(&"knee_angle_r_beta".to_string()));
    let knee = model.require_coordinate("knee_angle_r").unwrap();
    let beta = model.require_coordinate("knee_angle_r_beta").unwrap();
    let ik_beta = table.column("q_knee_angle_r_beta").unwrap();
    for (i, ik) in ik_beta.iter().enumerate() {
        // Rajagopal's coupler is the identity: `LinearFunction` 1, 0.
        assert_eq!(motion.pose(i)[beta], motion.pose(i)[knee]);
        assert!((motion.pose(i)[beta] - ik).abs() < 1e-8);
    }
    let muscles: Vec<String> = table
        .headers()
        .iter()
        .filter_map(|h| h.strip_prefix("L_").map(str::to_string))
        .collect();
    let mut evaluator = model.evaluator(&muscles, &["knee_angle_r"]).unwrap();
    let series = evaluator.evaluate_motion(&motion, |_| {}).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for (m, muscle) in muscles.iter().enumerate() {
        let lengths = table.column(&format!("L_{muscle}")).unwrap();
        let arms = table.column(&format!("MA_{muscle}__knee_angle_r")).ok();
        for i in 0..motion.len() {
            worst.0 = worst.0.max((series.lengths[m][i] - lengths[i] * NM).abs());
            if let Some(arms) = &arms {
                worst.1 = worst
                    .1
                    .max((series.moment_arms[0][m][i] - arms[i] * NM).abs());
            }
        }
    }
    println!(
        "walk with the coupler's patella: worst length {:e} m, knee moment arm {:e} m",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-8 && worst.1 < 1e-8, "{worst:?}");
}

/// OpenSim writes coupled coordinates in radians even in an `inDegrees=yes` file: the
/// patella's column is not converted.
#[test]
fn a_coupled_column_of_a_file_in_degrees_stays_in_radians() {
    use impulso_core::TimeSeries;
    use impulso_osim::{MotionType, motion::Motion};

    let model = model("subject_scaled_walk");
    let beta = model.require_coordinate("knee_angle_r_beta").unwrap();
    assert_eq!(model.coordinates()[beta].motion_type, MotionType::Coupled);
    let series = TimeSeries::new(
        vec![0.0],
        vec!["knee_angle_r".into(), "knee_angle_r_beta".into()],
        vec![vec![60.0], vec![60f64.to_radians()]],
    )
    .unwrap();
    let motion = Motion::from_series(&model, &series, true).unwrap();
    assert_eq!(motion.converted, ["knee_angle_r"]);
    assert_eq!(motion.pose(0)[beta], 60f64.to_radians());
    assert_eq!(motion.coupled, ["knee_angle_l_beta"]);
}

/// The wrapped muscle of `fixtures/osim/joints_and_functions.osim` over another surface, 500
/// random hip/knee/ankle poses each, against OpenSim 4.6 to the reference's rounding.
fn single_surface_matches_opensim(names: &[&str]) {
    for &name in names {
        let model = model(name);
        let table = read_table(fixtures().join(format!("osim/wrap/{name}_random.csv"))).unwrap();
        let coordinates = ["hip_x", "knee", "ankle"];
        let mut evaluator = model.evaluator(&["wrapped"], &coordinates).unwrap();
        let q: Vec<(usize, Vec<f64>)> = coordinates
            .iter()
            .map(|c| {
                let values = table.column(&format!("q_{c}")).unwrap();
                (model.require_coordinate(c).unwrap(), values)
            })
            .collect();
        let lengths = table.column("L_wrapped").unwrap();
        let wraps = table.column("wraps").unwrap();
        let arms: Vec<Vec<f64>> = coordinates
            .iter()
            .map(|c| table.column(&format!("MA_wrapped__{c}")).unwrap())
            .collect();
        let (mut worst_length, mut worst_arm) = (0.0f64, 0.0f64);
        for row in 0..table.len() {
            let mut pose = model.default_coordinates();
            for (c, values) in &q {
                pose[*c] = values[row];
            }
            let frame = evaluator.evaluate(&pose).unwrap();
            worst_length = worst_length.max((frame.length(0) - lengths[row] * NM).abs());
            for (c, arm) in arms.iter().enumerate() {
                worst_arm = worst_arm.max((frame.moment_arm(0, c) - arm[row] * NM).abs());
            }
        }
        let wrapped = wraps.iter().filter(|&&w| w == 1.0).count();
        println!(
            "{name}: {} poses ({wrapped} wrapped): worst length {worst_length:.1e} m, moment arm {worst_arm:.1e} m",
            table.len()
        );
        assert!(wrapped > 50 && wrapped < table.len() - 50, "{wrapped}");
        assert!(
            worst_length <= PRINTED && worst_arm <= PRINTED,
            "{name}: {worst_length:e}, {worst_arm:e}"
        );
    }
}

/// A path over a `WrapSphere` (quadrant all, and −x): `fixtures/osim/joints_and_functions.osim`
/// with its cylinder made a sphere.
#[test]
fn sphere_paths_match_opensim() {
    single_surface_matches_opensim(&["sphere_all", "sphere_minus_x"]);
}

/// A path over a rotated `WrapEllipsoid` (0.04 0.06 0.03) by each PathWrap method: hybrid
/// (quadrant all), midpoint and axial (−x).
#[test]
fn ellipsoid_paths_match_opensim_by_each_method() {
    single_surface_matches_opensim(&[
        "ellipsoid_hybrid_all",
        "ellipsoid_midpoint_minus_x",
        "ellipsoid_axial_minus_x",
    ]);
}

/// Paths over `WrapTorus` (`fixtures/osim/wrap/torus.osim`, built by the reference script): a
/// link on a pin (`theta`) and five muscles from ground over a ring of tube radius 0.015 m and
/// centre-circle radius 0.05 m: of two points through its hole, outside it, across its tube
/// (quadrant all) and over a second ring of quadrant +y, and of three points (two segments in
/// the range) outside it; at 1000 random poses, with the tolerances. OpenSim's closest point of the centre circle comes from its loose
/// `lmdif` (ftol = xtol = 1e-4), which Impulso runs step by step as OpenSim does.
#[test]
fn torus_paths_match_opensim() {
    let csv = "torus_random.csv";
    let table = read_table(fixtures().join("osim/wrap").join(csv)).unwrap();
    for muscle in ["through", "outside", "across", "upper", "bent"] {
        let wraps = table.column(&format!("W_{muscle}")).unwrap();
        let wrapped = wraps.iter().filter(|&&w| w == 1.0).count();
        println!(
            "{csv}: OpenSim wraps {muscle} at {wrapped} of {} poses",
            table.len()
        );
        assert!(wrapped > 400, "{muscle}: {wrapped}");
    }
    run("torus", csv);
}
