//! CEINMS-RT coefficient files: read as CEINMS-RT reads them, checked against OpenSim 4.6.

use impulso_core::TimeSeries;
use impulso_io::csv::read_table;
use impulso_kinematics::{
    EndCondition, MtuKinematics, TensorSpline, evaluate_trial, parse_ceinms_rt,
};

use crate::common::{ceinms_rt_set, fixtures, reference, reference_poses, rms_max, team_name};

/// The 11 muscles of the fixture's coefficient files.
const MUSCLES: [&str; 11] = [
    "soleus_r",
    "tib_ant_r",
    "med_gas_r",
    "lat_gas_r",
    "semimem_r",
    "bifemlh_r",
    "rect_fem_r",
    "bifemsh_r",
    "vas_med_r",
    "vas_int_r",
    "vas_lat_r",
];

#[test]
fn the_fixture_files_hold_the_eleven_muscles() {
    let set = ceinms_rt_set();
    assert_eq!(set.mtus().len(), 11);
    for m in MUSCLES {
        assert!(set.mtus().index_of(m).is_some(), "{m}");
    }
    // gait2392 identities: the paper's names work too.
    assert_eq!(set.mtus().index_of("sol"), set.mtus().index_of("soleus_r"));
    assert_eq!(
        set.dofs().names(),
        vec!["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    );
}

/// SPEC §8: the soleus and tibialis anterior files reproduce the generic gait2392 lengths of
/// OpenSim to 1e-5 m (on the 1-D sweeps, where the DOFs the splines leave out are at 0).
#[test]
fn soleus_and_tibialis_anterior_reproduce_opensim_to_1e5_on_the_sweeps() {
    let set = ceinms_rt_set();
    let table = reference("mtu_sweep1d_gait2392.csv");
    let all = reference_poses(&table);
    // Keep the hip flexion, knee and ankle sweeps: the DOFs CEINMS-RT's splines cover.
    let keep: Vec<usize> = (0..table.len())
        .filter(|&f| [1, 2, 5].iter().all(|&d| all[f * 6 + d] == 0.0))
        .collect();
    let poses: Vec<f64> = keep
        .iter()
        .flat_map(|&f| [all[f * 6], all[f * 6 + 3], all[f * 6 + 4]])
        .collect();
    let out = set.evaluate_frames(&poses).unwrap();
    // Hip flexion 120° and knee −120° lie 1e-7 rad beyond the files' bounds (±2.094395): they
    // are clamped, and said to be.
    let clamped: usize = out.clamp_counts.iter().map(|c| c.total()).sum();
    assert_eq!(
        (
            clamped,
            out.clamp_counts[0].above,
            out.clamp_counts[1].below
        ),
        (2, 1, 1)
    );
    let n = set.mtus().len();
    println!(
        "CEINMS-RT splines vs OpenSim 4.6, 1-D sweeps of hip flexion, knee, ankle ({} poses)",
        keep.len()
    );
    println!("{:<10} {:>12} {:>12}", "MTU", "RMS (m)", "max (m)");
    for (m, id) in set.mtus().iter().enumerate() {
        let column = table.column(&format!("L_{}", team_name(&id.name))).unwrap();
        let expected: Vec<f64> = keep.iter().map(|&f| column[f]).collect();
        let got: Vec<f64> = (0..keep.len()).map(|f| out.lengths[f * n + m]).collect();
        let (rms, max) = rms_max(&got, &expected);
        println!("{:<10} {rms:>12.3e} {max:>12.3e}", id.name);
        if id.name == "soleus_r" || id.name == "tib_ant_r" {
            assert!(
                rms < 1e-5 && max < 1.5e-5,
                "{}: rms {rms:e} max {max:e}",
                id.name
            );
        } else {
            // CEINMS-RT's own accuracy with 9 intervals over ±90°/±120° and its end conditions.
            assert!(
                rms < 3e-4 && max < 6e-4,
                "{}: rms {rms:e} max {max:e}",
                id.name
            );
        }
    }
}

/// The check: on the fixture's walking angles (walk36 `ik.sto`) the 11 CEINMS-RT
/// splines give plausible lengths and moment arms, compared with OpenSim on the same angles.
/// The differences are those of the DOFs CEINMS-RT's splines leave out (hip adduction and
/// rotation, subtalar), which the generic model's paths do depend on.
#[test]
fn ceinms_rt_on_walk36_is_plausible() {
    let set = ceinms_rt_set();
    let angles =
        impulso_io::read_series(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto")).unwrap();
    let angles = angles.slice(0, 1001);
    let out = evaluate_trial(&set, &angles).unwrap();
    assert!(out.clamp_counts.iter().all(|(_, c)| c.total() == 0));
    let table = reference("mtu_walk36_first10s_gait2392generic.csv");
    let time = table.column("time_s").unwrap();
    for (a, b) in time.iter().zip(out.lengths.time()) {
        assert!((a - b).abs() < 1e-6);
    }
    println!("CEINMS-RT splines vs OpenSim 4.6 on walk36, 0–10 s (1001 frames)");
    println!(
        "{:<10} {:>10} {:>10}   moment arms RMS / max (m) per DOF",
        "MTU", "l RMS (m)", "l max (m)"
    );
    let alias = |dof: &str| match dof {
        "hip_flexion_r" => "hipflex",
        "knee_angle_r" => "knee",
        _ => "ankle",
    };
    for id in set.mtus().iter() {
        let team = team_name(&id.name);
        let (rms, max) = rms_max(
            out.lengths.column(&id.name).unwrap(),
            &table.column(&format!("L_{team}")).unwrap(),
        );
        let mut line = format!("{:<10} {rms:>10.2e} {max:>10.2e}  ", id.name);
        assert!(
            rms < 2.5e-3 && max < 5e-3,
            "{}: length rms {rms:e} max {max:e}",
            id.name
        );
        for (dof, series) in &out.moment_arms {
            let Ok(expected) = table.column(&format!("MA_{team}__{}", alias(dof))) else {
                continue;
            };
            let (r, x) = rms_max(series.column(&id.name).unwrap(), &expected);
            line += &format!(" {}: {r:.2e}/{x:.2e}", alias(dof));
            assert!(r < 4e-3, "{} about {dof}: moment arm rms {r:e}", id.name);
        }
        println!("{line}");
    }
}

/// Fitting OpenSim's lengths at the nodes of each file's grid with CEINMS-RT's end conditions
/// gives back the coefficients CEINMS-RT wrote: the fit and the coefficient order are
/// CEINMS-RT's.
#[test]
fn ceinms_rt_fit_reproduces_the_shipped_coefficients() {
    let nodes = read_table(fixtures().join("kinematics/ceinmsrt_nodes_gait2392.csv")).unwrap();
    let files = nodes.text_column("file").unwrap();
    for name in [
        "LowerLimbModel_Coefficients_0.bin",
        "LowerLimbModel_Coefficients_1.bin",
        "LowerLimbModel_Coefficients_2.bin",
        "LowerLimbModel_Coefficients_3.bin",
    ] {
        let text =
            std::fs::read_to_string(fixtures().join("ceinmsrt-lowerlimb/SplineCoeff").join(name))
                .unwrap();
        let parsed = parse_ceinms_rt(&text, name).unwrap();
        let rows: Vec<usize> = (0..nodes.len()).filter(|&r| files[r] == name).collect();
        let axes: Vec<_> = parsed.dofs.iter().map(|(_, a)| *a).collect();
        assert_eq!(
            rows.len(),
            axes.iter().map(|a| a.n_nodes()).product::<usize>()
        );
        for s in &parsed.splines {
            let column = nodes.column(&format!("L_{}", s.mtu)).unwrap();
            let values: Vec<f64> = rows.iter().map(|&r| column[r]).collect();
            let fitted =
                TensorSpline::interpolate(axes.clone(), &values, EndCondition::CeinmsRt).unwrap();
            let worst = fitted
                .coefficients()
                .iter()
                .zip(s.spline.pieces()[0].coefficients())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f64, f64::max);
            println!("{name} {}: max |Δc| = {worst:.2e}", s.mtu);
            assert!(worst < 1e-8, "{}: {worst:e}", s.mtu);
            // Not-a-knot from the same nodes differs: the end conditions matter.
            let nak =
                TensorSpline::interpolate(axes.clone(), &values, EndCondition::NotAKnot).unwrap();
            let differs = nak
                .coefficients()
                .iter()
                .zip(s.spline.pieces()[0].coefficients())
                .any(|(a, b)| (a - b).abs() > 1e-7);
            assert!(differs, "{}", s.mtu);
        }
    }
}

/// A DOF the splines use but the trial lacks is held at 0 rad and named, not an error, when the
/// set keeps no defaults (CEINMS-RT coefficients do not).
#[test]
fn a_dof_missing_from_the_trial_is_held_at_zero_and_named() {
    let set = ceinms_rt_set();
    assert!(set.defaults().is_none());
    let angles =
        impulso_io::read_series(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto")).unwrap();
    let angles = angles.slice(0, 50);
    let without = evaluate_trial(&set, &without_ankle(&angles)).unwrap();
    assert_eq!(without.held, [("ankle_angle_r".to_string(), 0.0)]);
    assert!(without.held_without_defaults);
    let with_zero = evaluate_trial(&set, &ankle_at(&angles, 0.0)).unwrap();
    assert!(with_zero.held.is_empty() && !with_zero.held_without_defaults);
    assert_eq!(without.lengths, with_zero.lengths);
    assert_eq!(without.moment_arms, with_zero.moment_arms);
}

/// The trial without its ankle column.
fn without_ankle(angles: &TimeSeries) -> TimeSeries {
    let kept: Vec<&str> = angles
        .names()
        .iter()
        .map(String::as_str)
        .filter(|n| *n != "ankle_angle_r")
        .collect();
    assert!(kept.len() < angles.names().len());
    angles.select(&kept).unwrap()
}

/// The trial with the ankle held at `value` (degrees, as the file).
fn ankle_at(angles: &TimeSeries, value: f64) -> TimeSeries {
    angles
        .map_columns(|name, values| {
            if name == "ankle_angle_r" {
                vec![value; values.len()]
            } else {
                values.to_vec()
            }
        })
        .unwrap()
}

/// With the model's defaults kept (as `impulso kinematics fit --model` keeps them), a missing
/// DOF is held at its default, as `impulso mtu` holds it; the defaults survive the JSON file,
/// and a file without them (written before they were stored) reads as before: held at 0.
#[test]
fn a_dof_missing_from_the_trial_is_held_at_the_kept_default() {
    let set = ceinms_rt_set();
    let ankle = set.dofs().require("ankle_angle_r").unwrap();
    let mut defaults = vec![0.0; set.dofs().len()];
    defaults[ankle] = 10f64.to_radians();
    let kept = set.clone().with_defaults(defaults.clone()).unwrap();
    let json = kept.to_json().unwrap();
    let read = MtuKinematics::from_json(&json).unwrap();
    assert_eq!(read.defaults(), Some(&defaults[..]));
    let angles =
        impulso_io::read_series(fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto")).unwrap();
    let angles = angles.slice(0, 50);
    let held = evaluate_trial(&read, &without_ankle(&angles)).unwrap();
    assert_eq!(held.held, [("ankle_angle_r".to_string(), defaults[ankle])]);
    assert!(!held.held_without_defaults);
    // The file is in degrees: 10° is the default.
    let given = evaluate_trial(&read, &ankle_at(&angles, 10.0)).unwrap();
    assert_eq!(held.lengths, given.lengths);
    assert_eq!(held.moment_arms, given.moment_arms);
    let at_zero = evaluate_trial(&read, &ankle_at(&angles, 0.0)).unwrap();
    assert_ne!(held.lengths, at_zero.lengths);
    // A file of the former layout: no "defaults" field.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value.as_object_mut().unwrap().remove("defaults").unwrap();
    let old = MtuKinematics::from_json(&value.to_string()).unwrap();
    assert!(old.defaults().is_none());
    let old_held = evaluate_trial(&old, &without_ankle(&angles)).unwrap();
    assert!(old_held.held_without_defaults);
    assert_eq!(old_held.lengths, at_zero.lengths);
    // Wrong counts and values are refused.
    assert!(set.clone().with_defaults(vec![0.0]).is_err());
    let mut bad = defaults;
    bad[ankle] = f64::NAN;
    assert!(set.with_defaults(bad).is_err());
}
