//! Test 5: the calibration wall time and the open-loop time per frame (all DOF moments from
//! joint angles and excitations, one thread), next to the paper's 21 h 24 min and 20.32 ms.

use std::time::Instant;

use anyhow::{Context, Result};
use impulso_core::metrics::mean_sd;
use impulso_model::{Model, ModelOptions, Subject};
use impulso_primitives::XpDrive;

use super::data::TaskData;
use super::paper;
use super::report::Report;
use super::summary::CalibrationSeconds;
use super::synergies::Synergies;
use super::table::Table;

/// Frames stepped per timed batch (the paper repeated one time point 1000 times).
const BATCH: usize = 1000;

/// Mean and SD of the time per frame, µs, over `batches` batches of [`BATCH`] frames of the
/// XP-driven model stepped along the validation stances of `task` (primitives evaluated at
/// each frame, kinematics, activation, Hill model, moments).
pub fn frame_time(
    subject: &Subject,
    synergies: &Synergies,
    task: &TaskData,
    batches: usize,
) -> Result<(f64, f64)> {
    let rate = task
        .trial
        .angles
        .sample_rate()
        .context("angles not uniformly sampled")?;
    let mut model = Model::new(subject, rate, ModelOptions::default())?;
    let angles = task.trial.angles.select(model.angle_dofs())?;
    let mut drive = XpDrive::new(
        synergies.primitives.clone(),
        &synergies.mapping,
        &subject.mtu_set()?,
    )?;
    // The frames of the validation stances, with each frame's stance.
    let time = angles.time();
    let mut frames = Vec::new();
    for s in &task.validation {
        let a = time.partition_point(|&t| t < s.start);
        let b = time.partition_point(|&t| t <= s.end);
        frames.extend((a..b).map(|k| (k, *s)));
    }
    anyhow::ensure!(!frames.is_empty(), "no frames to time");
    let rows: Vec<Vec<f64>> = frames.iter().map(|&(k, _)| angles.row(k)).collect();
    let mut excitations = vec![0.0; subject.mtus.len()];
    let mut per_frame = Vec::with_capacity(batches);
    let mut sink = 0.0;
    for _ in 0..batches {
        let started = Instant::now();
        for i in 0..BATCH {
            let j = i % frames.len();
            let (k, stance) = frames[j];
            drive.excitations_at(time[k] - stance.start, stance.duration(), &mut excitations)?;
            let out = model.step(&rows[j], &excitations)?;
            sink += out.moments()[0];
        }
        per_frame.push(started.elapsed().as_secs_f64() * 1e6 / BATCH as f64);
    }
    std::hint::black_box(sink);
    Ok(mean_sd(&per_frame)?)
}

/// Reports Test 5.
pub fn report_timing(
    calibration: CalibrationSeconds,
    frame: (f64, f64),
    report: &mut Report,
) -> Result<()> {
    report.section("Test 5: calibration and execution time");
    let mut t = Table::new(
        "test5_timing",
        "Test 5: wall times",
        &["figure", "Impulso", "paper", "paper / Impulso"],
    );
    for (name, s) in [
        ("calibration, XP-driven", calibration.xp),
        ("calibration, EMG-driven", calibration.emg),
    ] {
        t.row(vec![
            name.into(),
            format!("{s:.1} s"),
            "21 h 24 min".into(),
            format!("{:.0}×", paper::CALIBRATION_S / s.max(1e-9)),
        ]);
    }
    t.row(vec![
        "open loop per frame (6 DOF moments, 34 MTUs)".into(),
        format!("{:.1} ± {:.1} µs", frame.0, frame.1),
        "20.32 ± 0.2 ms".into(),
        format!("{:.0}×", paper::FRAME_US / frame.0.max(1e-9)),
    ]);
    t.note("Impulso: this machine (2 shared cores), the build `cargo xtask` uses (dev profile: opt-level 1 for the workspace, 3 for dependencies); the paper: an Intel i7 in 2013, 8 calibration trials. Ratios across machines and budgets are indicative only.");
    t.note("open loop: the calibrated XP-driven model stepped frame by frame (primitives, B-spline kinematics, activation, elastic-tendon Hill model, moments), one thread, batches of 1000 frames.");
    report.table(t)?;
    Ok(())
}
