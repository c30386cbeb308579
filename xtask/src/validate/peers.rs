//! Where the results stand against CEINMS 0.9 run on the same data (`shared/PEERS.md`):
//! walk36, t = 0.01–10.00 s, 34 gait2392 MTUs with generic parameters, the nine channels
//! mapped as the CEINMS-RT subject maps them, calibrated and scored in-sample on those frames.
//! Impulso's EMG-driven model was calibrated on other stances (12.0 s and 36.1 s of walk36,
//! and walk45, run81): on these frames its figures are out-of-sample.

use anyhow::{Context, Result};
use impulso_core::Agreement;
use impulso_model::{Model, ModelOptions, Subject};

use super::calibrate::Calibrated;
use super::data::TaskData;
use super::pipeline::PreparedTask;
use super::report::Report;
use super::table::Table;

/// CEINMS 0.9's figures (PEERS.md): stiff, then elastic-equilibrium tendon.
struct Ceinms {
    calibration_s: [f64; 2],
    per_evaluation_ms: [f64; 2],
    frame_us_6dof: [f64; 2],
    r2_hip_knee_ankle: [[f64; 3]; 2],
}

const CEINMS: Ceinms = Ceinms {
    calibration_s: [24.5, 172.1],
    per_evaluation_ms: [1.19, 8.36],
    frame_us_6dof: [6.4, 171.0],
    r2_hip_knee_ankle: [[0.60, 0.59, 0.79], [0.60, 0.60, 0.80]],
};

const DOFS: [&str; 3] = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"];

/// R² and NRMSD of the calibrated EMG-driven model on walk36, t = 0.01–10.00 s, every frame.
fn walk36_first_10s(
    subject: &Subject,
    task: &TaskData,
    prepared: &PreparedTask,
) -> Result<Vec<Agreement>> {
    let time = prepared.emg.time();
    let first = time.partition_point(|&t| t < 0.01 - 1e-9);
    let last = time.partition_point(|&t| t <= 10.0 + 1e-9);
    let window = prepared.emg.slice(first, last)?;
    let model = Model::for_trial(subject, &window, ModelOptions::default())?;
    let out = model.simulate(&window)?;
    let experimental = task
        .trial
        .moments
        .as_ref()
        .context("no moments")?
        .slice_time(
            window.time()[0] - 0.1,
            window.time()[window.len() - 1] + 0.1,
        )
        .resample_at(window.time())?;
    DOFS.iter()
        .map(|dof| {
            let d = out
                .dof_names()
                .iter()
                .position(|n| n == dof)
                .context("DOF")?;
            Ok(Agreement::between(
                out.moment(d),
                experimental.column(dof)?,
            )?)
        })
        .collect()
}

/// Reports the comparison with CEINMS.
pub fn run(
    emg: &Calibrated,
    frame_us: f64,
    tasks: &[TaskData],
    prepared: &[PreparedTask],
    report: &mut Report,
) -> Result<()> {
    report.section("Against CEINMS 0.9 on the same data (PEERS.md)");
    let walk36 = tasks
        .iter()
        .zip(prepared)
        .find(|(t, _)| t.trial.name == "walk36")
        .context("walk36")?;
    let ours = walk36_first_10s(&emg.subject, walk36.0, walk36.1)?;
    let mut t = Table::new(
        "ceinms",
        "EMG-driven model against CEINMS 0.9 (walk36, t = 0.01–10.00 s, 1000 frames)",
        &[
            "figure",
            "Impulso (elastic tendon)",
            "CEINMS stiff",
            "CEINMS elastic",
        ],
    );
    let r2 = |a: &[Agreement]| {
        a.iter()
            .map(|x| format!("{:.2}", x.r2))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let fmt3 = |v: [f64; 3]| format!("{:.2} / {:.2} / {:.2}", v[0], v[1], v[2]);
    t.row(vec![
        "R² hip / knee / ankle flexion, every frame".into(),
        format!("{} (out-of-sample)", r2(&ours)),
        format!("{} (in-sample)", fmt3(CEINMS.r2_hip_knee_ankle[0])),
        format!("{} (in-sample)", fmt3(CEINMS.r2_hip_knee_ankle[1])),
    ]);
    t.row(vec![
        "calibration wall time".into(),
        format!(
            "{:.1} s ({} parameters, {} evaluations)",
            emg.seconds, emg.parameters, emg.evaluations
        ),
        format!(
            "{} s (147 parameters, 20 581 evaluations)",
            CEINMS.calibration_s[0]
        ),
        format!("{} s", CEINMS.calibration_s[1]),
    ]);
    let per_eval = 1e3 * emg.seconds / emg.evaluations.max(1) as f64;
    t.row(vec![
        "per calibration evaluation".into(),
        format!("{per_eval:.3} ms"),
        format!(
            "{} ms ({:.1}× Impulso)",
            CEINMS.per_evaluation_ms[0],
            CEINMS.per_evaluation_ms[0] / per_eval
        ),
        format!(
            "{} ms ({:.1}× Impulso)",
            CEINMS.per_evaluation_ms[1],
            CEINMS.per_evaluation_ms[1] / per_eval
        ),
    ]);
    t.row(vec![
        "open loop per frame (6 DOFs)".into(),
        format!("{frame_us:.1} µs (XP-driven, with the primitives)"),
        format!(
            "{} µs ({:.2}× Impulso)",
            CEINMS.frame_us_6dof[0],
            CEINMS.frame_us_6dof[0] / frame_us
        ),
        format!(
            "{} µs ({:.1}× Impulso)",
            CEINMS.frame_us_6dof[1],
            CEINMS.frame_us_6dof[1] / frame_us
        ),
    ]);
    t.note("CEINMS was calibrated on exactly these frames (3 DOFs); Impulso on 6 other stances of the three tasks (6 DOFs), so its R² here is out-of-sample.");
    t.note("CEINMS: Release -O3 on this kind of machine; Impulso: the dev profile `cargo xtask` builds (opt-level 1), calibrated on other windows with another budget: the time ratios are indicative.");
    report.table(t)?;
    Ok(())
}
