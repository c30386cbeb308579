//! One run's figures: what criterion estimated for each benchmark, and the machine it ran on.

use anyhow::Result;
use serde::{Deserialize, Serialize};

/// Format tag of the summary and baseline files.
pub const FORMAT: &str = "impulso-bench";
/// Version of that format.
pub const VERSION: u32 = 1;

/// What criterion declared per iteration (`Throughput`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Throughput {
    /// Elements (frames, samples, MTU-frames…) per iteration.
    Elements(u64),
    /// Bytes per iteration.
    Bytes(u64),
}

impl Throughput {
    /// The count per iteration.
    pub fn count(self) -> u64 {
        match self {
            Throughput::Elements(n) | Throughput::Bytes(n) => n,
        }
    }
}

/// One benchmark's estimates, ns per iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Criterion's full id: `group/function/parameter`.
    pub id: String,
    /// The group.
    pub group: String,
    /// The function (may be empty).
    pub function: String,
    /// The parameter (`BenchmarkId` value, may be empty).
    pub parameter: String,
    /// Median, ns per iteration.
    pub median_ns: f64,
    /// 95 % confidence interval of the median, ns.
    pub median_interval_ns: [f64; 2],
    /// Mean, ns per iteration.
    pub mean_ns: f64,
    /// Elements or bytes per iteration, when declared.
    pub throughput: Option<Throughput>,
}

impl Record {
    /// Median time per element (ns), when a throughput is declared.
    pub fn per_element_ns(&self) -> Option<f64> {
        self.throughput
            .map(|t| self.median_ns / t.count().max(1) as f64)
    }

    /// The parameter as a number, when it is one.
    pub fn parameter_value(&self) -> Option<f64> {
        self.parameter.parse().ok()
    }

    /// Whether the figure is a thread-CPU time (the `cpu` clock of `benches/src/lib.rs`).
    pub fn is_cpu_time(&self) -> bool {
        self.id
            .split('/')
            .any(|part| part == "cpu" || part.ends_with(" cpu"))
    }
}

/// The machine and its state during a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Machine {
    /// `model name` of /proc/cpuinfo.
    pub cpu: String,
    /// Logical CPUs.
    pub cpus: usize,
    /// 1-, 5- and 15-minute load averages at the start of the run.
    pub load_before: [f64; 3],
    /// The same at its end.
    pub load_after: [f64; 3],
    /// `git describe --always --dirty` of the workspace.
    pub commit: String,
    /// `rustc --version`.
    pub rustc: String,
    /// Seconds since the Unix epoch at the end of the run.
    pub finished_unix: u64,
}

/// A run: the machine and every benchmark, sorted by id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// Where and when.
    pub machine: Machine,
    /// The figures.
    pub records: Vec<Record>,
}

impl Summary {
    /// A summary of `records` (sorted here).
    pub fn new(machine: Machine, mut records: Vec<Record>) -> Summary {
        records.sort_by(|a, b| a.id.cmp(&b.id));
        Summary {
            format: FORMAT.into(),
            version: VERSION,
            machine,
            records,
        }
    }

    /// The record of `id`.
    pub fn get(&self, id: &str) -> Option<&Record> {
        self.records.iter().find(|r| r.id == id)
    }

    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> Result<Vec<u8>> {
        let mut bytes = serde_json::to_vec_pretty(self)?;
        bytes.push(b'\n');
        Ok(bytes)
    }
}

/// Formats a time in ns with a unit that keeps 3 significant figures.
pub fn format_time(ns: f64) -> String {
    let (value, unit) = match ns.abs() {
        t if t < 1e3 => (ns, "ns"),
        t if t < 1e6 => (ns / 1e3, "µs"),
        t if t < 1e9 => (ns / 1e6, "ms"),
        _ => (ns / 1e9, "s"),
    };
    let digits = match value.abs() {
        v if v >= 100.0 => 0,
        v if v >= 10.0 => 1,
        _ => 2,
    };
    format!("{value:.digits$} {unit}")
}

/// Formats a rate (per second) with an SI prefix.
pub fn format_rate(per_second: f64, unit: &str) -> String {
    let (value, prefix) = match per_second {
        r if r >= 1e9 => (r / 1e9, "G"),
        r if r >= 1e6 => (r / 1e6, "M"),
        r if r >= 1e3 => (r / 1e3, "k"),
        r => (r, ""),
    };
    format!("{value:.3} {prefix}{unit}/s")
}

#[cfg(test)]
pub mod tests {
    use super::*;

    /// A record for tests: `group/function/parameter` (the group may hold `/`), or a bare
    /// group.
    pub fn record(id: &str, median: f64, interval: [f64; 2], elements: Option<u64>) -> Record {
        let parts: Vec<&str> = id.rsplitn(3, '/').collect();
        let (group, function, parameter) = match parts[..] {
            [p, f, g] => (g, f, p),
            [f, g] => (g, f, ""),
            _ => (id, "", ""),
        };
        Record {
            id: id.into(),
            group: group.into(),
            function: function.into(),
            parameter: parameter.into(),
            median_ns: median,
            median_interval_ns: interval,
            mean_ns: median,
            throughput: elements.map(Throughput::Elements),
        }
    }

    #[test]
    fn times_and_rates_are_formatted_with_units() {
        assert_eq!(format_time(512.0), "512 ns");
        assert_eq!(format_time(6_100.0), "6.10 µs");
        assert_eq!(format_time(20_320_000.0), "20.3 ms");
        assert_eq!(format_time(77_040e9), "77040 s");
        assert_eq!(format_rate(2.5e6, "frames"), "2.500 Mframes/s");
        assert_eq!(format_rate(12.0, "x"), "12.000 x/s");
    }

    #[test]
    fn per_element_time_and_json_round_trip() {
        let r = record("g/f/34", 3400.0, [3300.0, 3500.0], Some(34));
        assert_eq!(r.per_element_ns(), Some(100.0));
        assert_eq!(r.parameter_value(), Some(34.0));
        let s = Summary::new(
            Machine::default(),
            vec![r.clone(), record("a", 1.0, [1.0, 1.0], None)],
        );
        assert_eq!(s.records[0].id, "a");
        let back: Summary = serde_json::from_slice(&s.to_json().unwrap()).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.get("g/f/34"), Some(&r));
        assert!(!r.is_cpu_time());
        assert!(record("cpu/hill/34", 1.0, [1.0, 1.0], None).is_cpu_time());
        assert!(record("model/elastic cpu/1000", 1.0, [1.0, 1.0], None).is_cpu_time());
    }
}
