//! Fitting from OpenSim MuscleAnalysis-style lengths and moment arms of a trial.
//!
//! Training data: OpenSim 4.6's lengths and moment arms of the 34 MTUs along walk36 (the
//! CEINMS reference inputs `lmt.sto`, `ma_<dof>.sto`, generic gait2392), frames 0.01–7.00 s.
//! Test data: the same OpenSim outputs at 7.01–10.00 s, strides the fit never saw.

use std::path::Path;

use impulso_core::TimeSeries;
use impulso_core::ids::gait2392;
use impulso_kinematics::{ScatteredOptions, TrialSamples, evaluate_trial, fit_scattered};

use crate::common::{fixtures, rms_max};

fn series(path: &Path) -> TimeSeries {
    impulso_io::read_series(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Lengths, moment arms per DOF and angles of the CEINMS reference inputs.
fn walk36() -> (TimeSeries, Vec<(String, TimeSeries)>, TimeSeries) {
    let dir = fixtures().join("ceinms-reference/inputs");
    let lengths = series(&dir.join("lmt.sto"));
    let arms = gait2392::DOFS
        .iter()
        .map(|(d, _, _)| (d.to_string(), series(&dir.join(format!("ma_{d}.sto")))))
        .collect();
    let angles = series(&fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto")).slice(0, 1002);
    (lengths, arms, angles)
}

#[test]
fn held_out_strides_are_reproduced_within_the_accuracy_goal() {
    let (lengths, arms, angles) = walk36();
    let samples = TrialSamples::from_series(&lengths, &arms, &angles).unwrap();
    assert_eq!(samples.n_frames(), 1000);
    let time = lengths.time().to_vec();
    let train = samples.frames_where(|f| time[f] <= 7.0 + 1e-9);
    let fit = fit_scattered(&train, &ScatteredOptions::default()).unwrap();
    let kin = &fit.kinematics;
    let pairs: usize = (0..kin.mtus().len())
        .map(|m| kin.spline(m).dofs.len())
        .sum();
    assert_eq!(
        pairs, 96,
        "the spans found from the moment arms are gait2392's 96 pairs"
    );
    // The length jump of the gastrocnemii's conditional path points (0.36 mm at knee −45° in
    // gait2392) is found where the model has it. The other switches crossed in walking
    // (semimembranosus −32°, gracilis −25°, semitendinosus −19°) change the length by less
    // than 20 µm and are left to the smooth fit.
    for (mtu, degrees) in [("med_gas_r", -45.0), ("lat_gas_r", -45.0)] {
        let s = &kin.spline(kin.mtus().require(mtu).unwrap()).spline;
        let knee = kin
            .spline(kin.mtus().require(mtu).unwrap())
            .dofs
            .iter()
            .position(|&d| kin.dofs()[d].name == "knee_angle_r")
            .unwrap();
        let found: Vec<f64> = s.breaks(knee).iter().map(|b| b.to_degrees()).collect();
        println!("{mtu}: knee breaks found at {found:.2?}°, model {degrees}°");
        assert!(
            found.iter().any(|b| (b - degrees).abs() < 1.0),
            "{mtu}: {found:?}"
        );
    }

    let first = time.iter().position(|&t| t > 7.0 + 1e-9).unwrap();
    let test_angles = angles.resample_at(&time[first..]).unwrap();
    let out = evaluate_trial(kin, &test_angles).unwrap();
    println!(
        "Scattered fit on walk36 0.01–7 s, tested on 7.01–10 s ({} frames)",
        time.len() - first
    );
    println!(
        "{:<12} {:>10} {:>10} {:>10} {:>10}",
        "MTU", "l RMS", "l max", "r RMS", "r max"
    );
    let (mut worst_l, mut worst_r) = (0.0f64, 0.0f64);
    for id in kin.mtus().iter() {
        let expected = &lengths.column(&id.name).unwrap()[first..];
        let (lr, lx) = rms_max(out.lengths.column(&id.name).unwrap(), expected);
        let (mut rr, mut rx) = (0.0f64, 0.0f64);
        for (dof, got) in &out.moment_arms {
            let reference = &arms.iter().find(|(d, _)| d == dof).unwrap().1;
            let (r, x) = rms_max(
                got.column(&id.name).unwrap(),
                &reference.column(&id.name).unwrap()[first..],
            );
            rr = rr.max(r);
            rx = rx.max(x);
        }
        println!(
            "{:<12} {lr:>10.2e} {lx:>10.2e} {rr:>10.2e} {rx:>10.2e}",
            id.name
        );
        worst_l = worst_l.max(lr);
        worst_r = worst_r.max(rr);
    }
    let clamped: usize = out.clamp_counts.iter().map(|(_, c)| c.total()).sum();
    println!(
        "worst RMS: length {worst_l:.2e} m, moment arm {worst_r:.2e} m; clamped DOF-frames {clamped}"
    );
    assert!(worst_l < 1e-4, "length RMS {worst_l:e}");
    assert!(worst_r < 5e-4, "moment arm RMS {worst_r:e}");
}

#[test]
fn real_muscle_analysis_files_are_read() {
    let dir = fixtures().join("kinematics");
    let lengths = series(&dir.join("walk36_MuscleAnalysis_Length.sto"));
    let arms: Vec<(String, TimeSeries)> = gait2392::DOFS
        .iter()
        .map(|(d, _, _)| {
            (
                d.to_string(),
                series(&dir.join(format!("walk36_MuscleAnalysis_MomentArm_{d}.sto"))),
            )
        })
        .collect();
    let angles = series(&fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto"));
    let samples = TrialSamples::from_series(&lengths, &arms, &angles).unwrap();
    assert_eq!(
        (
            samples.n_frames(),
            samples.mtus().len(),
            samples.dofs().len()
        ),
        (21, 34, 6)
    );
    let pairs: usize = (0..34).map(|m| samples.spans(m, 1e-5).len()).sum();
    assert_eq!(pairs, 96);
    // Too few poses for 4-D splines: the fit still solves (the penalty fills in), and says
    // how well it matches what it was given.
    let fit = fit_scattered(
        &samples,
        &ScatteredOptions {
            intervals: [2; 4],
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        fit.residuals.iter().all(|r| r.length_rms < 1e-4),
        "{:?}",
        fit.residuals
    );
    let bad = ScatteredOptions {
        smoothing: -1.0,
        ..Default::default()
    };
    assert!(
        fit_scattered(&samples, &bad)
            .unwrap_err()
            .to_string()
            .contains("smoothing")
    );
}
