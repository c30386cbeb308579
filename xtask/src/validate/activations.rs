//! Test 2: XP- against EMG-driven MTU activations, R² and NRMSD of the ensemble means per
//! MTU, per task and over all tasks (Table A2), and Figure 3.
//!
//! Only MTUs that the EMG-driven model excites can be compared: the others have zero
//! excitation there (passive force only, as the paper's iliacus and psoas), so their EMG-driven
//! activation is constant and R² undefined.

use std::collections::BTreeMap;

use anyhow::Result;
use impulso_core::metrics::Agreement;

use super::curves::{Curves, TaskCurves, agreement_of_means, cell};
use super::ensemble::percent_axis;
use super::paper;
use super::plot::{self, Curve, Grid, Panel};
use super::report::Report;
use super::summary::ByTask;
use super::synergies::short_mtu;
use super::table::Table;

/// Runs Test 2 on the tasks and their pooling; returns task (and `all`) → MTU → agreement.
pub fn run(tasks: &[TaskCurves], pooled: &TaskCurves, report: &mut Report) -> Result<ByTask> {
    report.section("Test 2: XP- against EMG-driven activations (Table A2, Figure 3)");
    let mut out = ByTask::new();
    let all: Vec<&TaskCurves> = tasks.iter().chain(std::iter::once(pooled)).collect();
    for t in &all {
        out.insert(
            t.task.clone(),
            by_mtu(&t.emg.activations, &t.xp.activations)?,
        );
    }
    let mut header = vec!["MTU".to_string()];
    header.extend(tasks.iter().map(|t| format!("{} (R²/NRMSD)", t.task)));
    header.push("all tasks".into());
    header.push("paper, all tasks".into());
    let mut table = Table::new(
        "table_a2",
        "Table A2: XP-driven against EMG-driven MTU activations",
        &header,
    );
    let mut compared = 0;
    for name in &pooled.emg.activations.names {
        let short = short_mtu(name);
        let cells: Vec<Option<_>> = all
            .iter()
            .map(|t| out.get(&t.task).and_then(|m| m.get(&short)).copied())
            .collect();
        if cells.iter().all(Option::is_none) {
            continue;
        }
        compared += 1;
        let published = paper::row(&paper::TABLE_A2_ALL, &short).map_or("–".into(), paper::one);
        let mut row = vec![short];
        row.extend(cells.into_iter().map(cell));
        row.push(published);
        table.row(row);
    }
    let uncompared: Vec<String> = pooled
        .emg
        .activations
        .names
        .iter()
        .map(|n| short_mtu(n))
        .filter(|s| !out.values().any(|m| m.contains_key(s)))
        .collect();
    table.note(
        "Ensemble means over the validation stances; * misses a bar (R² ≥ 0.7, NRMSD ≤ 0.3). \
         paper: Table A2, subjects 1 and 2, all four tasks.",
    );
    table.note(format!(
        "{compared} MTUs compared; not compared (no EMG channel, zero excitation in the EMG-driven model): {}.",
        uncompared.join(", ")
    ));
    report.table(table)?;
    report.table(hybrid_table(tasks, pooled)?)?;
    report.figure(
        "fig3_activations",
        "Figure 3-like: MTU activations over stance, XP-driven (red), EMG-driven (blue) and EMG-assisted (green), mean ± SD over all validation stances of all tasks",
        figure(pooled)?,
    )?;
    Ok(out)
}

/// MTU (short name) → agreement of the XP-driven activations' ensemble mean with the
/// EMG-driven one's, for the MTUs whose EMG-driven activation is not constant.
pub fn by_mtu(emg: &Curves, xp: &Curves) -> Result<BTreeMap<String, Agreement>> {
    let mut out = BTreeMap::new();
    for (m, name) in emg.names.iter().enumerate() {
        let e = emg.ensemble(m)?;
        let x = xp.ensemble(xp.index(name)?)?;
        if let Some(a) = agreement_of_means(&x, &e) {
            out.insert(short_mtu(name), a);
        }
    }
    Ok(out)
}

/// What the EMG-assisted model did to the activations: against the EMG-driven ones, for the
/// MTUs with EMG (adjusted), and the peak of the synthesised ones.
fn hybrid_table(tasks: &[TaskCurves], pooled: &TaskCurves) -> Result<Table> {
    let all: Vec<&TaskCurves> = tasks.iter().chain(std::iter::once(pooled)).collect();
    let mut header = vec!["MTU".to_string()];
    header.extend(tasks.iter().map(|t| format!("{} (R²/NRMSD)", t.task)));
    header.push("all tasks".into());
    header.push("peak of the mean, all tasks (EMG-driven → EMG-assisted)".into());
    let mut table = Table::new(
        "test2_hybrid",
        "Test 2: EMG-assisted against EMG-driven MTU activations",
        &header,
    );
    for (m, name) in pooled.hybrid.activations.names.iter().enumerate() {
        let e = pooled.emg.activations.index(name)?;
        let mut row = vec![short_mtu(name)];
        for t in &all {
            let h = t.hybrid.activations.ensemble(m)?;
            let emg = t.emg.activations.ensemble(e)?;
            row.push(cell(agreement_of_means(&h, &emg)));
        }
        let peak = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        row.push(format!(
            "{:.2} → {:.2}",
            peak(&pooled.emg.activations.ensemble(e)?.mean),
            peak(&pooled.hybrid.activations.ensemble(m)?.mean)
        ));
        table.row(row);
    }
    table.note("Adjusted MTUs (with EMG) compare with their EMG-driven activations; synthesised ones (no EMG) have a constant EMG-driven activation (–) and their peak shows what the optimisation gave them.");
    Ok(table)
}

fn figure(pooled: &TaskCurves) -> Result<String> {
    let x = percent_axis();
    let mut panels = Vec::new();
    for (m, name) in pooled.xp.activations.names.iter().enumerate() {
        let xp = pooled.xp.activations.ensemble(m)?;
        let mut curves = vec![Curve::with_sd("XP-driven", plot::XP, xp.mean, xp.sd)];
        if let Ok(e) = pooled.emg.activations.index(name) {
            let emg = pooled.emg.activations.ensemble(e)?;
            if emg.mean.iter().any(|v| *v != 0.0) {
                curves.push(Curve::with_sd("EMG-driven", plot::EMG, emg.mean, emg.sd));
            }
        }
        if let Ok(h) = pooled.hybrid.activations.index(name) {
            let hybrid = pooled.hybrid.activations.ensemble(h)?;
            curves.push(Curve::with_sd(
                "EMG-assisted",
                plot::HYBRID,
                hybrid.mean,
                hybrid.sd,
            ));
        }
        panels.push(Panel {
            title: short_mtu(name),
            x: x.clone(),
            curves,
            reference: None,
        });
    }
    Grid {
        panels: &panels,
        columns: 6,
        x_label: "% of stance",
        y_label: "activation",
        panel_size: (260, 190),
    }
    .render()
}
