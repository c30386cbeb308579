//! What makes `cargo xtask validate` fail: floors no working implementation misses (VAF ≥ 0.8
//! at the chosen k; every output present and finite; moment R² > 0 on every calibrated DOF),
//! and, in `--quick` mode, a regression of any figure beyond a set margin from
//! `fixtures/validation-baseline.json`.
//!
//! The baseline holds the figures of a quick run with the reason they were last moved. It is
//! moved deliberately with `cargo xtask validate --quick --write-baseline "REASON"`, in the
//! commit that moves the figures.

use std::path::Path;

use anyhow::{Context, Result};
use impulso_core::Agreement;
use serde::{Deserialize, Serialize};

use super::curves::TaskCurves;
use super::report::Report;
use super::summary::{ByTask, Summary};

/// Where the baseline lives, relative to the workspace root.
pub const BASELINE: &str = "fixtures/validation-baseline.json";

/// How far a figure may move the wrong way before the run fails.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// Largest allowed fall of one R² (moments, activations, primitives).
    pub r2_drop: f64,
    /// Largest allowed rise of one NRMSD.
    pub nrmsd_rise: f64,
    /// Largest allowed fall of the mean moment R² of a model.
    pub mean_r2_drop: f64,
    /// Largest allowed rise of the mean moment NRMSD of a model.
    pub mean_nrmsd_rise: f64,
    /// Largest allowed fall of a VAF.
    pub vaf_drop: f64,
}

impl Default for Margins {
    fn default() -> Self {
        // One comparison may move by chance when the annealer takes another path (another
        // CPU's rounding); the means over 18 comparisons may not.
        Margins {
            r2_drop: 0.10,
            nrmsd_rise: 0.05,
            mean_r2_drop: 0.03,
            mean_nrmsd_rise: 0.02,
            vaf_drop: 0.005,
        }
    }
}

/// `fixtures/validation-baseline.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// Why the figures were last moved.
    pub reason: String,
    /// The margins.
    pub margins: Margins,
    /// The figures of the quick run (its timings are not compared).
    pub summary: Summary,
}

/// The tables and figures every run writes (`<stem>.md` and `<stem>.csv`, or `<stem>.svg`),
/// besides the per-task Test 4 tables.
pub const OUTPUTS: [&str; 27] = [
    "stances.md",
    "test1_vaf.md",
    "test1_primitives.md",
    "table_a1.md",
    "table_1.md",
    "calibration.md",
    "calibration_in_sample.md",
    "calibration_strength.md",
    "table_a2.md",
    "table_a3.md",
    "table_a4.md",
    "test3_overall.md",
    "test3_bars.md",
    "table_2.md",
    "test4_emg.md",
    "test3_hybrid.md",
    "test2_hybrid.md",
    "test4_hybrid.md",
    "test5_timing.md",
    "ceinms.md",
    "vaf_curve.svg",
    "fig2_factors.svg",
    "fig2_weights.svg",
    "fig3_activations.svg",
    "fig5_moments.svg",
    "primitives.json",
    "xp_mapping.json",
];

/// The outputs of [`OUTPUTS`] that are missing or empty in `dir` (a `.md` table must also have
/// its `.csv`).
pub fn missing_outputs(dir: &Path) -> Vec<String> {
    let mut missing = Vec::new();
    for name in OUTPUTS {
        let mut names = vec![name.to_string()];
        if let Some(stem) = name.strip_suffix(".md") {
            names.push(format!("{stem}.csv"));
        }
        for n in names {
            let ok = std::fs::metadata(dir.join(&n)).is_ok_and(|m| m.len() > 0);
            if !ok {
                missing.push(format!("output {n} missing or empty"));
            }
        }
    }
    missing
}

/// The floors: every failure, as a sentence. `curves` are the per-stance curves the model
/// tests compared.
pub fn floors(
    summary: &Summary,
    calibrated_dofs: &[String],
    tasks: &[String],
    curves: &[TaskCurves],
) -> Vec<String> {
    let mut failures = Vec::new();
    for t in curves {
        for (what, c) in [
            ("inverse-dynamics moments", &t.experimental),
            ("XP-driven moments", &t.xp.moments),
            ("XP-driven activations", &t.xp.activations),
            ("EMG-driven moments", &t.emg.moments),
            ("EMG-driven activations", &t.emg.activations),
            ("EMG-assisted moments", &t.hybrid.moments),
            ("EMG-assisted activations", &t.hybrid.activations),
        ] {
            if c.n_stances() == 0 {
                failures.push(format!("{}: no {what}", t.task));
            } else if !c.all_finite() {
                failures.push(format!("{}: {what} not finite", t.task));
            }
        }
    }
    if summary.nmf.vaf < 0.8 {
        failures.push(format!(
            "VAF {:.4} < 0.8 at the chosen k = {}",
            summary.nmf.vaf, summary.nmf.k
        ));
    }
    let mut finite = |what: String, v: f64| {
        if !v.is_finite() {
            failures.push(format!("{what} is not finite ({v})"));
        }
    };
    finite("nmf.vaf".into(), summary.nmf.vaf);
    for (k, v) in summary.nmf.vaf_curve.iter().enumerate() {
        finite(format!("VAF at k = {}", k + 1), *v);
    }
    for (j, p) in summary.primitives.iter().enumerate() {
        for (name, v) in [
            ("h", p.h),
            ("b", p.b),
            ("c", p.c),
            ("s", p.s),
            ("r2", p.r2),
            ("nrmsd", p.nrmsd),
        ] {
            finite(format!("primitive {} {name}", j + 1), v);
        }
    }
    finite(
        "calibration_seconds.xp".into(),
        summary.calibration_seconds.xp,
    );
    finite(
        "calibration_seconds.emg".into(),
        summary.calibration_seconds.emg,
    );
    finite("frame_us".into(), summary.frame_us);
    for (task, by_mtu) in &summary.activations {
        for (mtu, a) in by_mtu {
            finite(format!("activation R² {task} {mtu}"), a.r2);
            finite(format!("activation NRMSD {task} {mtu}"), a.nrmsd);
        }
    }
    if summary.primitives.is_empty() {
        failures.push("no primitives".into());
    }
    if summary.activations.is_empty() {
        failures.push("no activation comparisons".into());
    }
    for model in ["xp", "emg", "hybrid"] {
        for task in tasks {
            for dof in calibrated_dofs {
                match summary
                    .moments
                    .get(model)
                    .and_then(|m| m.get(task))
                    .and_then(|m| m.get(dof))
                {
                    None => failures.push(format!("no {model} moment comparison for {task} {dof}")),
                    Some(a) if !(a.r2.is_finite() && a.nrmsd.is_finite()) => {
                        failures.push(format!("{model} {task} {dof}: non-finite R²/NRMSD"))
                    }
                    Some(a) if a.r2 <= 0.0 => failures.push(format!(
                        "{model} {task} {dof}: moment R² {} is not > 0",
                        a.r2
                    )),
                    Some(_) => {}
                }
            }
        }
    }
    if summary.calibration_seconds.xp <= 0.0 || summary.calibration_seconds.emg <= 0.0 {
        failures.push("a calibration took no time: it did not run".into());
    }
    if summary.frame_us <= 0.0 {
        failures.push("the open-loop frame time is not positive".into());
    }
    failures
}

fn compare(
    what: &str,
    current: &ByTask,
    baseline: &ByTask,
    margins: &Margins,
    failures: &mut Vec<String>,
) {
    for (task, by_name) in baseline {
        for (name, b) in by_name {
            match current.get(task).and_then(|m| m.get(name)) {
                None => failures.push(format!(
                    "{what} {task} {name}: in the baseline, missing now"
                )),
                Some(c) => check_pair(
                    &format!("{what} {task} {name}"),
                    c,
                    b,
                    margins.r2_drop,
                    margins.nrmsd_rise,
                    failures,
                ),
            }
        }
    }
}

fn check_pair(
    what: &str,
    c: &Agreement,
    b: &Agreement,
    r2_drop: f64,
    nrmsd_rise: f64,
    failures: &mut Vec<String>,
) {
    if c.r2 < b.r2 - r2_drop {
        failures.push(format!(
            "{what}: R² {:.3} fell below the baseline {:.3} by more than {r2_drop}",
            c.r2, b.r2
        ));
    }
    if c.nrmsd > b.nrmsd + nrmsd_rise {
        failures.push(format!(
            "{what}: NRMSD {:.3} rose above the baseline {:.3} by more than {nrmsd_rise}",
            c.nrmsd, b.nrmsd
        ));
    }
}

fn mean(by_task: &ByTask) -> Option<Agreement> {
    let all: Vec<&Agreement> = by_task.values().flat_map(|m| m.values()).collect();
    if all.is_empty() {
        return None;
    }
    let n = all.len() as f64;
    Some(Agreement {
        r2: all.iter().map(|a| a.r2).sum::<f64>() / n,
        nrmsd: all.iter().map(|a| a.nrmsd).sum::<f64>() / n,
    })
}

/// The regressions of `summary` against `baseline`.
pub fn regressions(summary: &Summary, baseline: &Baseline) -> Vec<String> {
    let m = &baseline.margins;
    let b = &baseline.summary;
    let mut failures = Vec::new();
    if summary.nmf.vaf < b.nmf.vaf - m.vaf_drop {
        failures.push(format!(
            "VAF {:.4} fell below the baseline {:.4}",
            summary.nmf.vaf, b.nmf.vaf
        ));
    }
    for (k, (c, v)) in summary
        .nmf
        .vaf_curve
        .iter()
        .zip(&b.nmf.vaf_curve)
        .enumerate()
    {
        if *c < v - m.vaf_drop {
            failures.push(format!(
                "VAF at k = {} {c:.4} fell below the baseline {v:.4}",
                k + 1
            ));
        }
    }
    for (j, (c, p)) in summary.primitives.iter().zip(&b.primitives).enumerate() {
        check_pair(
            &format!("primitive {} fit", j + 1),
            &Agreement {
                r2: c.r2,
                nrmsd: c.nrmsd,
            },
            &Agreement {
                r2: p.r2,
                nrmsd: p.nrmsd,
            },
            m.r2_drop,
            m.nrmsd_rise,
            &mut failures,
        );
    }
    for (model, by_task) in &b.moments {
        let current = summary.moments.get(model).cloned().unwrap_or_default();
        compare(
            &format!("{model} moment"),
            &current,
            by_task,
            m,
            &mut failures,
        );
        if let (Some(c), Some(bm)) = (mean(&current), mean(by_task)) {
            check_pair(
                &format!("{model} moments, mean over DOFs and tasks"),
                &c,
                &bm,
                m.mean_r2_drop,
                m.mean_nrmsd_rise,
                &mut failures,
            );
        }
    }
    compare(
        "activation",
        &summary.activations,
        &b.activations,
        m,
        &mut failures,
    );
    failures
}

/// Reads the baseline, if there is one.
pub fn read_baseline(root: &Path) -> Result<Option<Baseline>> {
    let path = root.join(BASELINE);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    Ok(Some(
        serde_json::from_str(&text).with_context(|| path.display().to_string())?,
    ))
}

/// Writes `summary` as the new baseline, with the reason.
pub fn write_baseline(root: &Path, summary: &Summary, reason: &str) -> Result<()> {
    let baseline = Baseline {
        reason: reason.to_string(),
        margins: Margins::default(),
        summary: summary.clone(),
    };
    let path = root.join(BASELINE);
    impulso_io::atomic_write(
        &path,
        (serde_json::to_string_pretty(&baseline)? + "\n").as_bytes(),
    )?;
    Ok(())
}

/// Reports the checks; returns the failures.
pub fn report_checks(
    floor_failures: &[String],
    regressions: Option<&[String]>,
    baseline_reason: Option<&str>,
    report: &mut Report,
) -> Vec<String> {
    report.section("Checks");
    if floor_failures.is_empty() {
        report.text("Floors met: VAF ≥ 0.8 at the chosen k; every output present and finite; moment R² > 0 on every calibrated DOF of every task, all three models.");
    } else {
        report.text(format!(
            "FLOORS MISSED ({}):\n{}",
            floor_failures.len(),
            floor_failures.join("\n")
        ));
    }
    match (regressions, baseline_reason) {
        (Some([]), Some(reason)) => report.text(format!(
            "No figure regressed beyond its margin from {BASELINE} (last moved: {reason})."
        )),
        (Some(r), _) if !r.is_empty() => report.text(format!(
            "REGRESSIONS from {BASELINE} ({}):\n{}",
            r.len(),
            r.join("\n")
        )),
        (None, _) => report.text(format!(
            "No regression check ({BASELINE} is for --quick runs)."
        )),
        _ => {}
    }
    let mut all = floor_failures.to_vec();
    if let Some(r) = regressions {
        all.extend(r.iter().cloned());
    }
    all
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::validate::summary::{CalibrationSeconds, NmfSummary, PrimitiveSummary};

    fn agreement(r2: f64, nrmsd: f64) -> Agreement {
        Agreement { r2, nrmsd }
    }

    fn summary(r2: f64, nrmsd: f64) -> Summary {
        let by_dof: BTreeMap<String, Agreement> = ["HipFE", "KneeFE"]
            .iter()
            .map(|d| (d.to_string(), agreement(r2, nrmsd)))
            .collect();
        let by_task: ByTask = [("walk36".to_string(), by_dof)].into_iter().collect();
        Summary {
            mode: "quick".into(),
            nmf: NmfSummary {
                k: 1,
                vaf: 0.85,
                vaf_curve: vec![0.85, 0.93],
            },
            primitives: vec![PrimitiveSummary {
                h: 0.3,
                b: 40.0,
                c: 10.0,
                s: 0.0,
                r2: 0.9,
                nrmsd: 0.05,
            }],
            moments: [
                ("xp".to_string(), by_task.clone()),
                ("emg".to_string(), by_task.clone()),
                ("hybrid".to_string(), by_task.clone()),
            ]
            .into_iter()
            .collect(),
            activations: by_task,
            calibration_seconds: CalibrationSeconds { xp: 5.0, emg: 6.0 },
            frame_us: 20.0,
            stances: BTreeMap::new(),
            rajagopal_walk: None,
        }
    }

    fn dofs() -> Vec<String> {
        vec!["HipFE".into(), "KneeFE".into()]
    }

    #[test]
    fn floors_catch_what_no_working_run_misses() {
        let tasks = vec!["walk36".to_string()];
        assert!(floors(&summary(0.5, 0.2), &dofs(), &tasks, &[]).is_empty());
        let mut s = summary(0.5, 0.2);
        s.nmf.vaf = 0.7;
        s.frame_us = f64::NAN;
        let f = floors(&s, &dofs(), &tasks, &[]);
        assert_eq!(f.len(), 2, "{f:?}"); // VAF; frame_us not finite
        // A DOF without a comparison, and R² = 0.
        let f = floors(
            &summary(0.0, 0.2),
            &["HipAA".into(), "KneeFE".into()],
            &tasks,
            &[],
        );
        assert!(
            f.iter()
                .any(|m| m.contains("no xp moment comparison for walk36 HipAA")),
            "{f:?}"
        );
        assert!(
            f.iter()
                .any(|m| m.contains("KneeFE: moment R² 0 is not > 0")),
            "{f:?}"
        );
    }

    #[test]
    fn regressions_beyond_the_margins_fail_improvements_do_not() {
        let baseline = Baseline {
            reason: "test".into(),
            margins: Margins::default(),
            summary: summary(0.6, 0.2),
        };
        assert!(regressions(&summary(0.6, 0.2), &baseline).is_empty());
        assert!(regressions(&summary(0.9, 0.1), &baseline).is_empty());
        // Within the per-comparison margin but beyond the margin of the mean.
        let r = regressions(&summary(0.55, 0.2), &baseline);
        assert!(
            r.iter().all(|m| m.contains("mean over DOFs and tasks")) && r.len() == 3,
            "{r:?}"
        );
        // Beyond both.
        let r = regressions(&summary(0.6, 0.3), &baseline);
        assert!(
            r.iter()
                .any(|m| m.contains("xp moment walk36 HipFE: NRMSD")),
            "{r:?}"
        );
        assert!(
            r.iter()
                .any(|m| m.contains("activation walk36 KneeFE: NRMSD")),
            "{r:?}"
        );
        // A comparison that disappeared.
        let mut gone = summary(0.6, 0.2);
        gone.activations.clear();
        let r = regressions(&gone, &baseline);
        assert!(r.iter().any(|m| m.contains("missing now")), "{r:?}");
    }

    #[test]
    fn missing_outputs_are_named() {
        let dir = std::env::temp_dir().join(format!("impulso-outputs-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let all = missing_outputs(&dir);
        assert!(all.iter().any(|m| m.contains("table_a3.csv")));
        std::fs::write(dir.join("table_a3.md"), "x").unwrap();
        std::fs::write(dir.join("table_a3.csv"), "").unwrap();
        let now = missing_outputs(&dir);
        assert_eq!(now.len(), all.len() - 1);
        assert!(
            now.iter()
                .any(|m| m == "output table_a3.csv missing or empty")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_baseline_round_trips() {
        let b = Baseline {
            reason: "why".into(),
            margins: Margins::default(),
            summary: summary(0.6, 0.2),
        };
        let json = serde_json::to_string(&b).unwrap();
        assert_eq!(serde_json::from_str::<Baseline>(&json).unwrap(), b);
    }
}
