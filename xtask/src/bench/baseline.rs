//! Saved baselines and the comparison of a run with one.
//!
//! A baseline is a summary JSON ([`Summary::to_json`]). A benchmark *regressed* when its
//! median is slower than the baseline's by more than the threshold **and** the two medians'
//! 95 % confidence intervals do not overlap (so that a noisy pair of runs is reported as
//! noise, not as a regression); it *improved* symmetrically.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::records::{FORMAT, Record, Summary, format_time};
use super::report::machine_line;

/// Where baseline `name` lives: `target/bench/baselines/<name>.json`, or `name` itself
/// (relative to the workspace root) when it has a `/` or ends in `.json`.
pub fn path(root: &Path, name: &str) -> PathBuf {
    if name.contains('/') || name.ends_with(".json") {
        root.join(name)
    } else {
        root.join("target/bench/baselines")
            .join(format!("{name}.json"))
    }
}

/// Reads a baseline.
pub fn load(path: &Path) -> Result<Summary> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "reading baseline {} (save one with `cargo xtask bench --save NAME`)",
            path.display()
        )
    })?;
    let summary: Summary = serde_json::from_str(&text)
        .with_context(|| format!("parsing baseline {}", path.display()))?;
    if summary.format != FORMAT {
        bail!(
            "{}: format '{}', expected '{FORMAT}'",
            path.display(),
            summary.format
        );
    }
    Ok(summary)
}

/// How one benchmark moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Slower beyond the threshold, intervals apart.
    Regressed,
    /// Faster beyond the threshold, intervals apart.
    Improved,
    /// Within the threshold, or intervals overlapping.
    Unchanged,
}

/// One benchmark in both runs.
#[derive(Debug, Clone)]
pub struct Change {
    /// Benchmark id.
    pub id: String,
    /// Baseline median, ns.
    pub before: f64,
    /// This run's median, ns.
    pub after: f64,
    /// `after / before`.
    pub ratio: f64,
    /// The verdict.
    pub verdict: Verdict,
}

/// A run against a baseline.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Threshold, percent.
    pub threshold: f64,
    /// Baseline machine line.
    pub baseline_machine: String,
    /// This run's machine line.
    pub machine: String,
    /// Benchmarks in both.
    pub changes: Vec<Change>,
    /// In this run only.
    pub new: Vec<String>,
    /// In the baseline only (not run now).
    pub missing: Vec<String>,
}

fn verdict(before: &Record, after: &Record, threshold: f64) -> Verdict {
    let ratio = after.median_ns / before.median_ns;
    let t = threshold / 100.0;
    if ratio > 1.0 + t && after.median_interval_ns[0] > before.median_interval_ns[1] {
        Verdict::Regressed
    } else if ratio < 1.0 / (1.0 + t) && after.median_interval_ns[1] < before.median_interval_ns[0]
    {
        Verdict::Improved
    } else {
        Verdict::Unchanged
    }
}

/// Compares `run` with `baseline` benchmark by benchmark (by id).
pub fn compare(baseline: &Summary, run: &Summary, threshold: f64) -> Comparison {
    let mut changes = Vec::new();
    let mut new = Vec::new();
    for after in &run.records {
        match baseline.get(&after.id) {
            Some(before) => changes.push(Change {
                id: after.id.clone(),
                before: before.median_ns,
                after: after.median_ns,
                ratio: after.median_ns / before.median_ns,
                verdict: verdict(before, after, threshold),
            }),
            None => new.push(after.id.clone()),
        }
    }
    let missing = baseline
        .records
        .iter()
        .filter(|r| run.get(&r.id).is_none())
        .map(|r| r.id.clone())
        .collect();
    Comparison {
        threshold,
        baseline_machine: machine_line(baseline),
        machine: machine_line(run),
        changes,
        new,
        missing,
    }
}

impl Comparison {
    /// The regressions.
    pub fn regressions(&self) -> Vec<&Change> {
        self.changes
            .iter()
            .filter(|c| c.verdict == Verdict::Regressed)
            .collect()
    }

    /// An error (so `cargo xtask bench` exits with status 1) when any benchmark regressed;
    /// `name` is the baseline as given, `report` where the comparison was written.
    pub fn check(&self, name: &str, report: &Path) -> Result<()> {
        let regressions = self.regressions();
        if !regressions.is_empty() {
            let ids: Vec<&str> = regressions.iter().map(|c| c.id.as_str()).collect();
            bail!(
                "{} benchmark(s) regressed by more than {} % against '{name}' ({}): {}",
                regressions.len(),
                self.threshold,
                report.display(),
                ids.join(", ")
            );
        }
        Ok(())
    }

    /// The report in Markdown.
    pub fn markdown(&self) -> String {
        let mut out = String::from("# Benchmarks against a baseline\n\n");
        let _ = writeln!(out, "* baseline: {}", self.baseline_machine);
        let _ = writeln!(out, "* this run: {}", self.machine);
        let _ = writeln!(
            out,
            "* threshold {} %: a change counts when beyond it and the 95 % intervals of the \
             medians do not overlap\n",
            self.threshold
        );
        let count = |v: Verdict| self.changes.iter().filter(|c| c.verdict == v).count();
        let _ = writeln!(
            out,
            "{} regressed, {} improved, {} unchanged; {} new, {} not run\n",
            count(Verdict::Regressed),
            count(Verdict::Improved),
            count(Verdict::Unchanged),
            self.new.len(),
            self.missing.len()
        );
        out.push_str("| benchmark | baseline | now | now / baseline | |\n|---|---|---|---|---|\n");
        for c in &self.changes {
            let mark = match c.verdict {
                Verdict::Regressed => "**regressed**",
                Verdict::Improved => "improved",
                Verdict::Unchanged => "",
            };
            let _ = writeln!(
                out,
                "| {} | {} | {} | {:.3} | {mark} |",
                c.id,
                format_time(c.before),
                format_time(c.after),
                c.ratio
            );
        }
        for (title, ids) in [
            ("New (no baseline figure)", &self.new),
            ("In the baseline, not run now", &self.missing),
        ] {
            if !ids.is_empty() {
                let _ = writeln!(out, "\n{title}:");
                for id in ids {
                    let _ = writeln!(out, "* {id}");
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::records::{Machine, tests::record};
    use super::*;

    fn summary(records: Vec<Record>) -> Summary {
        Summary::new(Machine::default(), records)
    }

    #[test]
    fn names_and_paths() {
        let root = Path::new("/w");
        assert_eq!(
            path(root, "main"),
            Path::new("/w/target/bench/baselines/main.json")
        );
        assert_eq!(
            path(root, "benches/baselines/xeon.json"),
            Path::new("/w/benches/baselines/xeon.json")
        );
        assert_eq!(path(root, "x.json"), Path::new("/w/x.json"));
    }

    #[test]
    fn regressions_need_the_threshold_and_separate_intervals() {
        let base = summary(vec![
            record("a", 100.0, [98.0, 102.0], None),
            record("b", 100.0, [98.0, 102.0], None),
            record("c", 100.0, [98.0, 102.0], None),
            record("d", 100.0, [98.0, 102.0], None),
            record("gone", 1.0, [1.0, 1.0], None),
        ]);
        let run = summary(vec![
            record("a", 115.0, [113.0, 117.0], None), // 15 % slower, apart: regressed
            record("b", 115.0, [90.0, 140.0], None),  // 15 % slower, noisy: unchanged
            record("c", 105.0, [104.0, 106.0], None), // 5 % slower: unchanged
            record("d", 80.0, [79.0, 81.0], None),    // 20 % faster: improved
            record("fresh", 1.0, [1.0, 1.0], None),
        ]);
        let cmp = compare(&base, &run, 10.0);
        let verdicts: Vec<Verdict> = cmp.changes.iter().map(|c| c.verdict).collect();
        assert_eq!(
            verdicts,
            [
                Verdict::Regressed,
                Verdict::Unchanged,
                Verdict::Unchanged,
                Verdict::Improved
            ]
        );
        assert_eq!(cmp.regressions().len(), 1);
        assert!((cmp.changes[0].ratio - 1.15).abs() < 1e-12);
        assert_eq!(cmp.new, ["fresh"]);
        assert_eq!(cmp.missing, ["gone"]);
        let md = cmp.markdown();
        assert!(md.contains("1 regressed, 1 improved, 2 unchanged; 1 new, 1 not run"));
        assert!(md.contains("| a | 100 ns | 115 ns | 1.150 | **regressed** |"));
        // A stricter threshold catches c as well; a looser one lets a pass.
        assert_eq!(compare(&base, &run, 4.0).regressions().len(), 2);
        assert!(compare(&base, &run, 20.0).regressions().is_empty());
        // The exit status: an error naming the regressed benchmarks, or none.
        let err = cmp.check("main", Path::new("compare.md")).unwrap_err();
        assert!(
            err.to_string()
                .contains("1 benchmark(s) regressed by more than 10 % against 'main'"),
            "{err}"
        );
        assert!(err.to_string().ends_with(": a"), "{err}");
        assert!(
            compare(&base, &run, 20.0)
                .check("main", Path::new("compare.md"))
                .is_ok()
        );
        assert!(
            compare(&base, &base, 0.0)
                .check("main", Path::new("x"))
                .is_ok()
        );
    }

    #[test]
    fn a_baseline_round_trips_through_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("b.json");
        let s = summary(vec![record("a", 1.0, [1.0, 1.0], None)]);
        std::fs::write(&file, s.to_json().unwrap()).unwrap();
        assert_eq!(load(&file).unwrap(), s);
        std::fs::write(&file, "{\"format\": \"other\"}").unwrap();
        assert!(load(&file).is_err());
        assert!(load(&dir.path().join("none.json")).is_err());
    }
}
