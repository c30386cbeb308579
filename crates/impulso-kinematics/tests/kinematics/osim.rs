//! Fitted from the exact path computation of `impulso-osim` on gait2392, checked against
//! OpenSim 4.6 at poses that are not grid nodes: real gait (walk36), 1-D sweeps and two grids.

use std::sync::Mutex;

use impulso_core::ids::gait2392;
use impulso_kinematics::{
    Axis, GridOptions, GridSpec, KinkOptions, MtuKinematics, SamplerError, detect_kinks, fit_grid,
    merge_breaks,
};
use impulso_osim::{Model, PathPointKind};

use crate::common::{fixtures, reference, reference_poses, rms_max, team_name};

/// The box of the fit, degrees, per gait2392 DOF (hip flexion, adduction, rotation, knee,
/// ankle, subtalar): the range of motion of walking, running and the reference sweeps, with a
/// margin; the model's own ranges (±120° at the hip, ±90° at the ankle) spend the nodes on
/// poses no one reaches. Documented in `docs/kinematics.md`.
pub const BOX_DEGREES: [(f64, f64); 6] = [
    (-40.0, 130.0),
    (-50.0, 40.0),
    (-50.0, 50.0),
    (-120.0, 10.0),
    (-60.0, 50.0),
    (-35.0, 35.0),
];

/// Intervals per DOF (the knee's paths, with their moving points, need the finest grid).
pub const INTERVALS: [usize; 6] = [12, 12, 12, 18, 12, 12];

/// Fits the 34 gait2392 MTUs over [`BOX_DEGREES`], split at their conditional path points and
/// at the kinks found by scanning, from the exact lengths of `impulso-osim`.
pub fn fit_gait2392() -> MtuKinematics {
    let model = Model::from_file(fixtures().join("models/gait2392_thelen2003muscle.osim")).unwrap();
    let dofs = gait2392::dofs();
    let mtus = gait2392::mtus();
    let coordinate = |name: &str| model.coordinate_index(name).unwrap();
    let axes: Vec<Axis> = dofs
        .iter()
        .enumerate()
        .map(|(i, _)| {
            Axis::new(
                BOX_DEGREES[i].0.to_radians(),
                BOX_DEGREES[i].1.to_radians(),
                INTERVALS[i],
            )
            .unwrap()
        })
        .collect();
    let ours = |c: usize| dofs.index_of(&model.coordinates()[c].name);
    let spans: Vec<Vec<usize>> = mtus
        .iter()
        .map(|m| {
            model
                .spanned_coordinates(&m.name)
                .unwrap()
                .into_iter()
                .filter_map(ours)
                .collect()
        })
        .collect();
    // OpenSim keeps a conditional point while its coordinate is within its range ± 1e-5.
    let breaks: Vec<Vec<(usize, f64)>> = mtus
        .iter()
        .map(|m| {
            let mut b = Vec::new();
            for p in &model.muscle(&m.name).unwrap().path_points {
                if let PathPointKind::Conditional { coordinate, range } = &p.kind {
                    let d = dofs.require(coordinate).unwrap();
                    b.push((d, range[0] - 1e-5));
                    b.push((d, range[1] + 1e-5));
                }
            }
            b
        })
        .collect();
    let names: Vec<&str> = mtus.names();
    let none: [&str; 0] = [];
    let evaluator = Mutex::new(model.evaluator(&names, &none).unwrap());
    let default = model.default_coordinates();
    let columns: Vec<usize> = dofs.iter().map(|d| coordinate(&d.name)).collect();
    let sampler = |pose: &[f64], wanted: &[usize], out: &mut [f64]| -> Result<(), SamplerError> {
        let mut q = default.clone();
        for (&c, &v) in columns.iter().zip(pose) {
            q[c] = v;
        }
        let mut evaluator = evaluator.lock().map_err(|_| "poisoned")?;
        let frame = evaluator.evaluate(&q)?;
        for (o, &m) in out.iter_mut().zip(wanted) {
            *o = frame.length(m);
        }
        Ok(())
    };
    let reference = vec![0.0; dofs.len()];
    let spec = GridSpec::new(dofs, axes, reference).unwrap();
    let kinks = detect_kinks(&spec, &spans, &sampler, &KinkOptions::default()).unwrap();
    let breaks = merge_breaks(&breaks, &kinks, 1e-3);
    for (m, b) in breaks.iter().enumerate() {
        let inside: Vec<String> = b
            .iter()
            .filter(|(d, a)| *a > spec.axes()[*d].lower() && *a < spec.axes()[*d].upper())
            .map(|(d, a)| format!("{} {:.2}°", spec.dofs()[*d].short_name, a.to_degrees()))
            .collect();
        if !inside.is_empty() {
            println!("breaks {}: {}", mtus[m].name, inside.join(", "));
        }
    }
    fit_grid(
        &spec,
        mtus,
        &spans,
        &breaks,
        &sampler,
        &GridOptions::default(),
        &|_, _| {},
    )
    .unwrap()
}

/// An MTU, the (RMS, max) of its length errors and the worst (RMS, max) of its moment arms.
type ErrorRow = (String, (f64, f64), (f64, f64));

/// Per MTU: (RMS, max) of length errors and the worst (RMS, max) of its moment arms, against a
/// reference table, over its poses.
fn errors(kin: &MtuKinematics, table: &str) -> Vec<ErrorRow> {
    let table = reference(table);
    let poses = reference_poses(&table);
    let out = kin.evaluate_frames(&poses).unwrap();
    let (n_mtus, pairs) = (kin.mtus().len(), kin.moment_arm_pairs());
    let aliases = crate::common::dof_aliases();
    kin.mtus()
        .iter()
        .enumerate()
        .map(|(m, id)| {
            let team = team_name(&id.name);
            let got: Vec<f64> = (0..out.n_frames)
                .map(|f| out.lengths[f * n_mtus + m])
                .collect();
            let length = rms_max(&got, &table.column(&format!("L_{team}")).unwrap());
            let mut arm = (0.0f64, 0.0f64);
            for (p, &(pm, d)) in pairs.iter().enumerate() {
                if pm != m {
                    continue;
                }
                let got: Vec<f64> = (0..out.n_frames)
                    .map(|f| out.moment_arms[f * pairs.len() + p])
                    .collect();
                let (r, x) = rms_max(
                    &got,
                    &table.column(&format!("MA_{team}__{}", aliases[d])).unwrap(),
                );
                arm = (arm.0.max(r), arm.1.max(x));
            }
            (id.name.clone(), length, arm)
        })
        .collect()
}

fn print(title: &str, rows: &[ErrorRow]) {
    println!("{title}");
    println!(
        "{:<12} {:>10} {:>10} {:>10} {:>10}",
        "MTU", "l RMS", "l max", "r RMS", "r max"
    );
    for (name, (lr, lx), (rr, rx)) in rows {
        println!("{name:<12} {lr:>10.2e} {lx:>10.2e} {rr:>10.2e} {rx:>10.2e}");
    }
}

#[test]
fn gait2392_splines_meet_the_accuracy_goal_against_opensim() {
    let kin = fit_gait2392();
    assert_eq!(kin.moment_arm_pairs().len(), 96);
    println!(
        "box {BOX_DEGREES:?}°, intervals {INTERVALS:?}, refinement {:?}: {} coefficients ({:.1} MB)",
        GridOptions::default().refine,
        kin.n_coefficients(),
        kin.n_coefficients() as f64 * 8.0 / 1e6
    );
    let mut failures = Vec::new();
    for table in [
        "mtu_walk36_first10s_gait2392generic.csv",
        "mtu_sweep1d_gait2392.csv",
        "mtu_grid_hipknee_gait2392.csv",
        "mtu_grid_kneeankle_gait2392.csv",
    ] {
        let rows = errors(&kin, table);
        print(table, &rows);
        for (name, (lr, _), (rr, _)) in &rows {
            if *lr > 1e-4 || *rr > 5e-4 {
                failures.push(format!(
                    "{table} {name}: length RMS {lr:.2e}, moment arm RMS {rr:.2e}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
