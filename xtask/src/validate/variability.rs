//! Test 4: the standard-deviation envelopes of the moments (Table 2): R² and NRMSD between the
//! predicted and the experimental upper (mean + SD) and lower (mean − SD) curves, over all
//! validation stances of all tasks (the paper's Table 2 is per subject, over its tasks), and
//! per task (the paper's Figure 5); the SD curves themselves are compared too.

use anyhow::Result;
use impulso_core::metrics::Agreement;

use super::curves::{Curves, TaskCurves, cell};
use super::paper;
use super::report::Report;
use super::table::Table;

fn row(
    dof: &str,
    predicted: &Curves,
    experimental: &Curves,
    with_paper: bool,
) -> Result<Vec<String>> {
    let e = experimental.ensemble(experimental.index(dof)?)?;
    let p = predicted.ensemble(predicted.index(dof)?)?;
    let upper = Agreement::between(&p.upper(), &e.upper()).ok();
    let lower = Agreement::between(&p.lower(), &e.lower()).ok();
    let sd = Agreement::between(&p.sd, &e.sd).ok();
    let mut row = vec![dof.to_string(), cell(upper), cell(lower), cell(sd)];
    if with_paper && let Some(p) = paper::row(&paper::TABLE_2, dof) {
        row.push(paper::two(p[0], p[2]));
        row.push(paper::two(p[1], p[3]));
    }
    Ok(row)
}

fn table(
    stem: &str,
    title: String,
    t: &TaskCurves,
    pick: impl Fn(&TaskCurves) -> &Curves,
    with_paper: bool,
) -> Result<Table> {
    let mut header = vec![
        "DOF",
        "upper SD (R²/NRMSD)",
        "lower SD (R²/NRMSD)",
        "SD curve (R²/NRMSD)",
    ];
    if with_paper {
        header.extend(["paper upper SD (S1; S2)", "paper lower SD (S1; S2)"]);
    }
    let mut table = Table::new(stem, title, &header);
    for dof in &t.experimental.names {
        table.row(row(dof, pick(t), &t.experimental, with_paper)?);
    }
    Ok(table)
}

/// Runs Test 4 and reports it.
pub fn run(tasks: &[TaskCurves], pooled: &TaskCurves, report: &mut Report) -> Result<()> {
    report.section("Test 4: standard-deviation envelopes of the moments (Table 2)");
    let mut t = table(
        "table_2",
        format!(
            "Table 2: XP-driven against experimental moment SD envelopes, all {} validation stances",
            pooled.experimental.n_stances()
        ),
        pooled,
        |t| &t.xp.moments,
        true,
    )?;
    t.note("upper SD = mean + SD, lower SD = mean − SD over the stances; SD curve: the SD alone. * misses a bar.");
    t.note("paper: Table 2, subjects 1 and 2, each over all its tasks.");
    report.table(t)?;
    report.table(table(
        "test4_emg",
        "Test 4: EMG-driven against experimental moment SD envelopes, all validation stances"
            .into(),
        pooled,
        |t| &t.emg.moments,
        false,
    )?)?;
    report.table(table(
        "test4_hybrid",
        "Test 4: EMG-assisted (tracks the moments) against experimental moment SD envelopes, all validation stances"
            .into(),
        pooled,
        |t| &t.hybrid.moments,
        false,
    )?)?;
    for task in tasks {
        report.table(table(
            &format!("test4_xp_{}", task.task),
            format!(
                "Test 4: XP-driven against experimental SD envelopes, {}",
                task.task
            ),
            task,
            |t| &t.xp.moments,
            false,
        )?)?;
    }
    Ok(())
}

/// Test 4's second row (issue 20): Table 2 for both models of the best out-of-sample
/// configuration of the ablation (`label`), pooled over its validation stances.
pub fn best(label: &str, pooled: &TaskCurves, report: &mut Report) -> Result<()> {
    for (stem, model, pick) in [
        (
            "test4_best_xp",
            "XP-driven",
            (|t: &TaskCurves| &t.xp.moments) as fn(&TaskCurves) -> &Curves,
        ),
        ("test4_best_emg", "EMG-driven", |t: &TaskCurves| {
            &t.emg.moments
        }),
    ] {
        let mut t = table(
            stem,
            format!(
                "Test 4, second row — best out-of-sample configuration ({label}): {model} against experimental moment SD envelopes, {} validation stances",
                pooled.experimental.n_stances()
            ),
            pooled,
            pick,
            true,
        )?;
        t.note("Not the paper's method: the ablation's best configuration (docs/validation.md). The headline is Table 2 above.");
        report.table(t)?;
    }
    Ok(())
}
