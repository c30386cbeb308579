//! Test 3: predicted against inverse-dynamics moments, R² and NRMSD per DOF and task, for both
//! models (Tables A3 and A4: the ensemble means over the validation stances of each task) and
//! the EMG-assisted one (which tracks those moments, so is no prediction of them),
//! the mean ± SD over all DOFs and tasks next to the paper's, the acceptance bars for every
//! DOF and task, and Figure 5.

use std::collections::BTreeMap;

use anyhow::Result;
use impulso_core::metrics::{Agreement, NRMSD_ACCEPTABLE, R2_ACCEPTABLE, mean_sd};

use super::PAPER;
use super::curves::{Curves, TaskCurves, agreement_of_means, cell};
use super::ensemble::percent_axis;
use super::paper;
use super::plot::{self, Curve, Grid, Panel};
use super::report::Report;
use super::summary::ByTask;
use super::table::Table;

/// The models' agreements: model (`xp`, `emg`, `hybrid`) → task → DOF.
pub type MomentAgreements = BTreeMap<String, ByTask>;

fn agreements(tasks: &[TaskCurves], pick: impl Fn(&TaskCurves) -> &Curves) -> Result<ByTask> {
    let mut out = ByTask::new();
    for t in tasks {
        let predicted = pick(t);
        let mut by_dof = BTreeMap::new();
        for (d, name) in t.experimental.names.iter().enumerate() {
            let p = predicted.ensemble(predicted.index(name)?)?;
            let e = t.experimental.ensemble(d)?;
            if let Some(a) = agreement_of_means(&p, &e) {
                by_dof.insert(name.clone(), a);
            }
        }
        out.insert(t.task.clone(), by_dof);
    }
    Ok(out)
}

fn table(
    stem: &str,
    title: &str,
    tasks: &[TaskCurves],
    by_task: &ByTask,
    published: &[(&str, [paper::Pair; 4])],
) -> Table {
    let mut header = vec!["DOF".to_string()];
    header.extend(tasks.iter().map(|t| format!("{} (R²/NRMSD)", t.task)));
    header.push("paper FW (S1; S2)".into());
    header.push("paper RN (S1; S2)".into());
    let mut table = Table::new(stem, title, &header);
    if let Some(first) = tasks.first() {
        for dof in &first.experimental.names {
            let mut row = vec![dof.clone()];
            for t in tasks {
                row.push(cell(by_task.get(&t.task).and_then(|m| m.get(dof)).copied()));
            }
            if let Some(p) = paper::row(published, dof) {
                row.push(paper::two(p[0], p[1]));
                row.push(paper::two(p[2], p[3]));
            }
            table.row(row);
        }
    }
    table.note(format!(
        "Ensemble means over each task's validation stances (as the paper's tables); * misses a bar (R² ≥ {R2_ACCEPTABLE}, NRMSD ≤ {NRMSD_ACCEPTABLE})."
    ));
    table.note("paper: fast walking (FW) and running (RN), subjects 1 and 2 (its sidestepping and crossover tasks have no counterpart here).");
    table
}

/// Mean ± SD of NRMSD and R² over every DOF and task, and how many meet both bars.
pub struct Overall {
    /// NRMSD mean and SD.
    pub nrmsd: (f64, f64),
    /// R² mean and SD.
    pub r2: (f64, f64),
    /// Comparisons meeting both bars.
    pub met: usize,
    /// Comparisons.
    pub n: usize,
}

/// The overall figures of one model.
pub fn overall(by_task: &ByTask) -> Result<Overall> {
    let all: Vec<Agreement> = by_task.values().flat_map(|m| m.values().copied()).collect();
    let nrmsd: Vec<f64> = all.iter().map(|a| a.nrmsd).collect();
    let r2: Vec<f64> = all.iter().map(|a| a.r2).collect();
    Ok(Overall {
        nrmsd: mean_sd(&nrmsd)?,
        r2: mean_sd(&r2)?,
        met: all.iter().filter(|a| a.acceptable()).count(),
        n: all.len(),
    })
}

/// Runs Test 3 and reports it; returns the agreements for the summary.
pub fn run(tasks: &[TaskCurves], report: &mut Report) -> Result<MomentAgreements> {
    report.section(
        "Test 3: predicted against inverse-dynamics joint moments (Tables A3, A4, Figure 5)",
    );
    let xp = agreements(tasks, |t| &t.xp.moments)?;
    let emg = agreements(tasks, |t| &t.emg.moments)?;
    let hybrid = agreements(tasks, |t| &t.hybrid.moments)?;
    report.table(table(
        "table_a3",
        "Table A3: XP-driven moments against inverse dynamics",
        tasks,
        &xp,
        &paper::TABLE_A3,
    ))?;
    report.table(table(
        "table_a4",
        "Table A4: EMG-driven moments against inverse dynamics",
        tasks,
        &emg,
        &paper::TABLE_A4,
    ))?;
    let mut h = table(
        "test3_hybrid",
        "Test 3: EMG-assisted moments against inverse dynamics (not a prediction: it tracks them)",
        tasks,
        &hybrid,
        &paper::TABLE_A4,
    );
    h.note("EMG-assisted: the calibrated EMG-driven subject, its 11 MTUs with EMG adjusted and the 23 without synthesised at every frame to minimise α·Σ(M − M_ID)² + β·Σe² + γ·Σ|e − e_EMG| (α, β, γ = 1, 2, 10), from 0.5 s before each stance. It is fitted to the moments it is compared with: its agreement measures how far the MTUs can reach them, not a prediction (docs/validation.md). The paper columns are Table A4's (EMG-driven).");
    report.table(h)?;
    let mut t = Table::new(
        "test3_overall",
        "Test 3: mean ± SD over all DOFs and tasks",
        &[
            "model",
            "NRMSD",
            "R²",
            "both bars met",
            "paper NRMSD",
            "paper R²",
        ],
    );
    for (name, by_task, paper) in [
        ("XP-driven", &xp, paper::MEANS_XP),
        ("EMG-driven", &emg, paper::MEANS_EMG),
        ("EMG-assisted (tracks ID)", &hybrid, paper::MEANS_EMG),
    ] {
        let o = overall(by_task)?;
        t.row(vec![
            name.into(),
            format!("{:.2} ± {:.2}", o.nrmsd.0, o.nrmsd.1),
            format!("{:.2} ± {:.2}", o.r2.0, o.r2.1),
            format!("{} of {}", o.met, o.n),
            format!("{:.2} ± {:.2}", paper.0, paper.1),
            format!("{:.2} ± {:.2}", paper.2, paper.3),
        ]);
    }
    t.note(format!(
        "paper: {PAPER}, 6 DOFs × 4 tasks × 2 subjects; here 6 DOFs × {} tasks × 1 subject.",
        tasks.len()
    ));
    report.table(t)?;
    report.table(bars_table(tasks, &xp, &emg))?;
    report.figure(
        "fig5_moments",
        "Figure 5-like: joint moments over stance, experimental (black), XP-driven (red), EMG-driven (blue), EMG-assisted (green, tracks the experimental moments), mean ± SD over the validation stances of each task",
        figure(tasks)?,
    )?;
    let mut out = MomentAgreements::new();
    out.insert("xp".into(), xp);
    out.insert("emg".into(), emg);
    out.insert("hybrid".into(), hybrid);
    Ok(out)
}

/// Test 3's second row (issue 20): both models of the best out-of-sample configuration of the
/// ablation (`label`), mean ± SD over every DOF and task next to the paper's, and Tables A3
/// and A4 for it. Returns its XP- and EMG-driven overall figures.
pub fn best(
    label: &str,
    tasks: &[TaskCurves],
    seconds: (f64, f64),
    report: &mut Report,
) -> Result<(Overall, Overall)> {
    let xp = agreements(tasks, |t| &t.xp.moments)?;
    let emg = agreements(tasks, |t| &t.emg.moments)?;
    let n: usize = tasks.iter().map(|t| t.experimental.n_stances()).sum();
    let mut t = Table::new(
        "test3_best",
        format!(
            "Test 3, second row — best out-of-sample configuration ({label}): mean ± SD over all DOFs and tasks"
        ),
        &[
            "model",
            "NRMSD",
            "R²",
            "both bars met",
            "calibration (wall, subjects side by side)",
            "paper NRMSD",
            "paper R²",
        ],
    );
    let (o_xp, o_emg) = (overall(&xp)?, overall(&emg)?);
    for (name, o, s, paper) in [
        ("XP-driven", &o_xp, seconds.0, paper::MEANS_XP),
        ("EMG-driven", &o_emg, seconds.1, paper::MEANS_EMG),
    ] {
        t.row(vec![
            name.into(),
            format!("{:.2} ± {:.2}", o.nrmsd.0, o.nrmsd.1),
            format!("{:.2} ± {:.2}", o.r2.0, o.r2.1),
            format!("{} of {}", o.met, o.n),
            format!("{s:.1} s"),
            format!("{:.2} ± {:.2}", paper.0, paper.1),
            format!("{:.2} ± {:.2}", paper.2, paper.3),
        ]);
    }
    t.note(format!("Not the paper's method (the headline above is): the ablation's best configuration out of sample (docs/validation.md), on the {n} validation stances it does not calibrate on."));
    report.table(t)?;
    report.table(table(
        "table_a3_best",
        &format!("Table A3, second row — {label}: XP-driven moments against inverse dynamics"),
        tasks,
        &xp,
        &paper::TABLE_A3,
    ))?;
    report.table(table(
        "table_a4_best",
        &format!("Table A4, second row — {label}: EMG-driven moments against inverse dynamics"),
        tasks,
        &emg,
        &paper::TABLE_A4,
    ))?;
    Ok((o_xp, o_emg))
}

fn verdict(a: Option<&Agreement>) -> String {
    match a {
        None => "–".into(),
        Some(a) => match (a.r2 >= R2_ACCEPTABLE, a.nrmsd <= NRMSD_ACCEPTABLE) {
            (true, true) => "met".into(),
            (false, true) => format!("R² {:.2} < {R2_ACCEPTABLE}*", a.r2),
            (true, false) => format!("NRMSD {:.2} > {NRMSD_ACCEPTABLE}*", a.nrmsd),
            (false, false) => format!("both missed ({:.2}, {:.2})*", a.r2, a.nrmsd),
        },
    }
}

fn bars_table(tasks: &[TaskCurves], xp: &ByTask, emg: &ByTask) -> Table {
    let mut header = vec!["DOF".to_string()];
    for t in tasks {
        header.push(format!("{} XP", t.task));
        header.push(format!("{} EMG", t.task));
    }
    let mut table = Table::new(
        "test3_bars",
        format!(
            "Test 3: the paper's acceptance bars (R² ≥ {R2_ACCEPTABLE}, NRMSD ≤ {NRMSD_ACCEPTABLE}) for every DOF and task"
        ),
        &header,
    );
    if let Some(first) = tasks.first() {
        for dof in &first.experimental.names {
            let mut row = vec![dof.clone()];
            for t in tasks {
                row.push(verdict(xp.get(&t.task).and_then(|m| m.get(dof))));
                row.push(verdict(emg.get(&t.task).and_then(|m| m.get(dof))));
            }
            table.row(row);
        }
    }
    table
}

fn figure(tasks: &[TaskCurves]) -> Result<String> {
    let x = percent_axis();
    let mut panels = Vec::new();
    let Some(first) = tasks.first() else {
        return Ok(String::new());
    };
    for (d, dof) in first.experimental.names.iter().enumerate() {
        for t in tasks {
            let e = t.experimental.ensemble(d)?;
            let xp = t.xp.moments.ensemble(t.xp.moments.index(dof)?)?;
            let emg = t.emg.moments.ensemble(t.emg.moments.index(dof)?)?;
            let hybrid = t.hybrid.moments.ensemble(t.hybrid.moments.index(dof)?)?;
            panels.push(Panel {
                title: format!("{dof}, {} (N·m)", t.task),
                x: x.clone(),
                curves: vec![
                    Curve::with_sd("inverse dynamics", plot::EXPERIMENTAL, e.mean, e.sd),
                    Curve::with_sd("XP-driven", plot::XP, xp.mean, xp.sd),
                    Curve::with_sd("EMG-driven", plot::EMG, emg.mean, emg.sd),
                    Curve::with_sd("EMG-assisted", plot::HYBRID, hybrid.mean, hybrid.sd),
                ],
                reference: None,
            });
        }
    }
    Grid {
        panels: &panels,
        columns: tasks.len(),
        x_label: "% of stance",
        y_label: "moment (N·m)",
        panel_size: (380, 240),
    }
    .render()
}
