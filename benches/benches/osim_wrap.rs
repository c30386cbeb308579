//! Wrapped paths: one pose of the 40 right-leg muscles of the scaled Rajagopal walking subject
//! (wrap cylinders, the patella coupled to the knee), their lengths and the moment arms about
//! the hip's three coordinates, the knee and the ankle (105 of them spanned), exact paths, on
//! the 1000 random poses of `fixtures/osim/wrap/subject_scaled_walk_random.csv`. OpenSim 4.6 on
//! the same poses: `scripts/osim_wrap_peer_timing.py` (lengths + `computeMomentArm` for the
//! spanned pairs).
//!
//! And the same 40 muscles by B-splines: the kinematics `impulso subject new` fits from the
//! model's exact paths (`impulso_model::subject_from_osim`, fitted once before timing), their
//! lengths and every spanned moment arm (hip, knee, ankle, subtalar and toes), at the same
//! poses.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use impulso_benches::fixtures;
use impulso_io::csv::read_table;
use impulso_model::{OsimSubjectOptions, subject_from_osim};
use impulso_osim::Model;

const COLUMNS: [&str; 5] = [
    "hip_flexion_r",
    "hip_adduction_r",
    "hip_rotation_r",
    "knee_angle_r",
    "ankle_angle_r",
];

fn osim_wrap(c: &mut Criterion) {
    let dir = fixtures().join("osim/wrap");
    let model = Model::from_file(dir.join("subject_scaled_walk.osim")).expect("fixture");
    let table = read_table(dir.join("subject_scaled_walk_random.csv")).expect("fixture");
    let muscles: Vec<String> = table
        .headers()
        .iter()
        .filter_map(|h| h.strip_prefix("L_").map(str::to_string))
        .collect();
    let given: Vec<(usize, Vec<f64>)> = COLUMNS
        .iter()
        .map(|&name| {
            let values = table.column(&format!("q_{name}")).expect("pose column");
            (model.require_coordinate(name).expect("coordinate"), values)
        })
        .collect();
    let poses: Vec<Vec<f64>> = (0..table.len())
        .map(|row| {
            let mut q = model.default_coordinates();
            for (c, values) in &given {
                q[*c] = values[row];
            }
            model.apply_couplers(&mut q);
            q
        })
        .collect();
    let mut group = c.benchmark_group("scaled Rajagopal subject, 40 right-leg muscles, one pose");
    let all = &muscles[..];
    let gastrocnemii = &["gasmed_r".to_string(), "gaslat_r".to_string()][..];
    for (label, chosen, columns) in [
        ("lengths", all, &COLUMNS[..0]),
        (
            "lengths + moment arms (5 coordinates, 105 spanned)",
            all,
            &COLUMNS[..],
        ),
        (
            "of which gasmed_r + gaslat_r (two PathWraps each), lengths + moment arms",
            gastrocnemii,
            &COLUMNS[..],
        ),
    ] {
        let mut evaluator = model.evaluator(chosen, columns).expect("evaluator");
        impulso_benches::bench_mtu_frames(
            &mut group,
            BenchmarkId::from_parameter(label),
            &mut evaluator,
            &poses,
        );
    }
    // B-splines: the subject's kinematics over the 40 muscles, fitted before timing.
    let options = OsimSubjectOptions {
        muscles: muscles.clone(),
        ..OsimSubjectOptions::default()
    };
    let (subject, _) = subject_from_osim(&model, &options, &|_, _| {}).expect("fit");
    let kinematics = subject.kinematics.as_ref().expect("fitted kinematics");
    let columns: Vec<usize> = kinematics
        .dofs()
        .iter()
        .map(|d| model.require_coordinate(&d.name).expect("coordinate"))
        .collect();
    let spline_poses: Vec<Vec<f64>> = poses
        .iter()
        .map(|q| columns.iter().map(|&c| q[c]).collect())
        .collect();
    let mut buffer = kinematics.buffer();
    let label = format!(
        "B-splines: lengths + moment arms ({} coordinates, {} spanned)",
        kinematics.used_dofs().len(),
        kinematics.moment_arm_pairs().len()
    );
    let mut i = 0;
    group.bench_function(BenchmarkId::from_parameter(label), |b| {
        b.iter(|| {
            i = (i + 1) % spline_poses.len();
            kinematics
                .evaluate(black_box(&spline_poses[i]), &mut buffer)
                .expect("finite pose");
            black_box(buffer.moment_arms().first().copied());
            black_box(buffer.lengths()[0])
        })
    });
    group.finish();
}

criterion_group!(benches, osim_wrap);
criterion_main!(benches);
