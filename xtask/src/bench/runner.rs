//! Runs `cargo bench` and reads criterion's result files.
//!
//! Criterion writes, per benchmark, `target/criterion/<dir>/new/benchmark.json` (group,
//! function, parameter, throughput) and `new/estimates.json` (mean, median, … in ns per
//! iteration, whatever the measurement: the thread-CPU clock of `benches/src/lib.rs` counts ns
//! too). A run keeps the files it wrote, those newer than its start.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use super::Options;
use super::records::{Machine, Record, Summary, Throughput};

/// `benchmark.json`, the fields used.
#[derive(Deserialize)]
struct BenchmarkFile {
    group_id: String,
    function_id: Option<String>,
    value_str: Option<String>,
    throughput: Option<ThroughputFile>,
    full_id: String,
}

/// Criterion's serialised `Throughput`.
#[derive(Deserialize)]
enum ThroughputFile {
    Elements(u64),
    Bytes(u64),
    BytesDecimal(u64),
    /// Criterion's `ElementsAndBytes`: the elements are what a time per element means.
    ElementsAndBytes {
        elements: u64,
    },
}

/// `estimates.json`, the fields used.
#[derive(Deserialize)]
struct EstimatesFile {
    mean: Estimate,
    median: Estimate,
}

#[derive(Deserialize)]
struct Estimate {
    point_estimate: f64,
    confidence_interval: Interval,
}

#[derive(Deserialize)]
struct Interval {
    lower_bound: f64,
    upper_bound: f64,
}

/// Runs the benchmarks the options select, then collects what that run wrote.
pub fn run(root: &Path, options: &Options) -> Result<Summary> {
    let load_before = load_average();
    let start = SystemTime::now();
    let mut cargo = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cargo
        .current_dir(root)
        .args(["bench", "-p", "impulso-benches"]);
    for bench in &options.benches {
        cargo.args(["--bench", bench]);
    }
    cargo.arg("--");
    if let Some(filter) = &options.filter {
        cargo.arg(filter);
    }
    cargo.arg("--noplot");
    if options.quick {
        cargo.arg("--quick");
    }
    eprintln!("running: {cargo:?}");
    let status = cargo.status().context("running cargo bench")?;
    if !status.success() {
        bail!("cargo bench failed ({status})");
    }
    let mut summary = collect(root, Some(start))?;
    summary.machine.load_before = load_before;
    Ok(summary)
}

/// Reads every criterion result under `target/criterion` (only those written after `since`,
/// when given).
pub fn collect(root: &Path, since: Option<SystemTime>) -> Result<Summary> {
    let dir = root.join("target/criterion");
    let mut files = Vec::new();
    if dir.is_dir() {
        find_results(&dir, &mut files)?;
    }
    let mut records = Vec::new();
    for new in files {
        let estimates = new.join("estimates.json");
        if let Some(since) = since {
            let modified = std::fs::metadata(&estimates)
                .and_then(|m| m.modified())
                .with_context(|| format!("reading the time of {}", estimates.display()))?;
            if modified < since {
                continue;
            }
        }
        records.push(read_record(&new)?);
    }
    let load = load_average();
    let machine = Machine {
        cpu: cpu_model(),
        cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
        load_before: load,
        load_after: load,
        commit: command_output(root, "git", &["describe", "--always", "--dirty"]),
        rustc: command_output(root, "rustc", &["--version"]),
        finished_unix: SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs()),
    };
    Ok(Summary::new(machine, records))
}

/// Every `…/new` folder holding both result files.
fn find_results(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    for entry in std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let path = entry?.path();
        if !path.is_dir() {
            continue;
        }
        if path.file_name().is_some_and(|n| n == "new") {
            if path.join("benchmark.json").is_file() && path.join("estimates.json").is_file() {
                out.push(path);
            }
        } else if path.file_name().is_none_or(|n| n != "report") {
            find_results(&path, out)?;
        }
    }
    Ok(())
}

/// One benchmark from its `new` folder.
fn read_record(new: &Path) -> Result<Record> {
    let read = |name: &str| -> Result<String> {
        let path = new.join(name);
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))
    };
    let benchmark: BenchmarkFile = serde_json::from_str(&read("benchmark.json")?)
        .with_context(|| format!("parsing {}/benchmark.json", new.display()))?;
    let estimates: EstimatesFile = serde_json::from_str(&read("estimates.json")?)
        .with_context(|| format!("parsing {}/estimates.json", new.display()))?;
    let throughput = benchmark.throughput.map(|t| match t {
        ThroughputFile::Elements(n) | ThroughputFile::ElementsAndBytes { elements: n, .. } => {
            Throughput::Elements(n)
        }
        ThroughputFile::Bytes(n) | ThroughputFile::BytesDecimal(n) => Throughput::Bytes(n),
    });
    let median = &estimates.median;
    Ok(Record {
        id: benchmark.full_id,
        group: benchmark.group_id,
        function: benchmark.function_id.unwrap_or_default(),
        parameter: benchmark.value_str.unwrap_or_default(),
        median_ns: median.point_estimate,
        median_interval_ns: [
            median.confidence_interval.lower_bound,
            median.confidence_interval.upper_bound,
        ],
        mean_ns: estimates.mean.point_estimate,
        throughput,
    })
}

/// The 1-, 5- and 15-minute load averages (zeros where /proc/loadavg is missing).
pub fn load_average() -> [f64; 3] {
    let text = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let mut values = text.split_whitespace().map(|v| v.parse().unwrap_or(0.0));
    [(); 3].map(|_| values.next().unwrap_or(0.0))
}

/// The processor's model name (Linux), or "unknown".
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// A command's first output line, or "unknown".
fn command_output(root: &Path, program: &str, args: &[&str]) -> String {
    Command::new(program)
        .current_dir(root)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .map(str::to_string)
        })
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Criterion's files as criterion 0.8 writes them (copied from a run).
    const BENCHMARK: &str = r#"{"group_id":"cpu/hill step (34 MTUs x 1000 frames)","function_id":"elastic","value_str":"34","throughput":{"Elements":34000},"full_id":"cpu/hill step (34 MTUs x 1000 frames)/elastic/34","directory_name":"cpu_hill step (34 MTUs x 1000 frames)/elastic/34","title":"cpu/hill step (34 MTUs x 1000 frames)/elastic/34"}"#;
    const ESTIMATES: &str = r#"{"mean":{"confidence_interval":{"confidence_level":0.95,"lower_bound":7766198.2,"upper_bound":10004484.9},"point_estimate":8582402.41,"standard_error":642769.8},"median":{"confidence_interval":{"confidence_level":0.95,"lower_bound":7632180.75,"upper_bound":7962179.5},"point_estimate":7721977.5,"standard_error":81704.6},"median_abs_dev":{"confidence_interval":{"confidence_level":0.95,"lower_bound":471353.7,"upper_bound":1470507.4},"point_estimate":1234354.7,"standard_error":231553.9},"slope":null,"std_dev":{"confidence_interval":{"confidence_level":0.95,"lower_bound":1053813.0,"upper_bound":11035806.2},"point_estimate":6499794.5,"standard_error":3506867.0}}"#;

    #[test]
    fn reads_criterion_result_files() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let new = root.join("target/criterion/cpu_hill/elastic/34/new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::write(new.join("benchmark.json"), BENCHMARK).unwrap();
        std::fs::write(new.join("estimates.json"), ESTIMATES).unwrap();
        // A report folder and a base folder are not results.
        let base = root.join("target/criterion/cpu_hill/elastic/34/base");
        std::fs::create_dir_all(&base).unwrap();
        std::fs::write(base.join("benchmark.json"), BENCHMARK).unwrap();
        std::fs::write(base.join("estimates.json"), ESTIMATES).unwrap();
        std::fs::create_dir_all(root.join("target/criterion/report/new")).unwrap();

        let summary = collect(&root, None).unwrap();
        assert_eq!(summary.records.len(), 1);
        let r = &summary.records[0];
        assert_eq!(r.id, "cpu/hill step (34 MTUs x 1000 frames)/elastic/34");
        assert_eq!(r.function, "elastic");
        assert_eq!(r.parameter, "34");
        assert_eq!(r.median_ns, 7721977.5);
        assert_eq!(r.median_interval_ns, [7632180.75, 7962179.5]);
        assert_eq!(r.throughput, Some(Throughput::Elements(34000)));
        assert!(r.is_cpu_time());
        // Results older than the run are left out.
        let later = SystemTime::now() + std::time::Duration::from_secs(60);
        assert!(collect(&root, Some(later)).unwrap().records.is_empty());
    }

    #[test]
    fn load_average_has_three_values() {
        assert!(load_average().iter().all(|v| v.is_finite() && *v >= 0.0));
    }
}
