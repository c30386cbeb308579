//! Shared helpers of the criterion benchmarks in `benches/benches/`: where the fixtures are, a
//! thread-CPU-time clock for a machine shared with other jobs, and the gait2392 subjects the
//! model and scaling benchmarks run.
//!
//! Each stage has one bench file (`benches/benches/<stage>.rs`), sizes as `BenchmarkId`
//! parameters, fixed seeds, data built outside the timed closure. Run them all with
//! `cargo bench -p impulso-benches`, or through `cargo xtask bench` (a summary table under
//! `target/bench/`, saved baselines and comparisons: `docs/performance.md`).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::Throughput;
use criterion::measurement::{Measurement, ValueFormatter};

pub mod calibration;
pub mod subjects;

/// Benchmarks one `MtuEvaluator` frame as `id` in `group`, cycling through `poses` (so that no
/// branch predictor learns one pose).
pub fn bench_mtu_frames<M: Measurement>(
    group: &mut criterion::BenchmarkGroup<'_, M>,
    id: criterion::BenchmarkId,
    evaluator: &mut impulso_osim::MtuEvaluator,
    poses: &[Vec<f64>],
) {
    let mut i = 0;
    group.bench_function(id, |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            let frame = evaluator
                .evaluate(black_box(&poses[i]))
                .expect("finite pose");
            black_box(frame.moment_arms().first().copied());
            black_box(frame.length(0))
        })
    });
}

/// The repository's `fixtures/` folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fixtures")
}

/// The calling thread's CPU time, ns, from `/proc/thread-self/schedstat` (Linux). Other jobs
/// on the machine do not inflate it (only cache and memory-bandwidth contention remain).
pub fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .expect("/proc/thread-self/schedstat (Linux) gives the thread's CPU time")
}

/// `iters` runs of `f` timed by the calling thread's CPU time: for criterion's `iter_custom`.
/// Only for work done on the calling thread (a one-thread rayon pool's `install` runs on that
/// pool's thread: call this inside it).
pub fn cpu_time<R>(iters: u64, mut f: impl FnMut() -> R) -> Duration {
    let start = thread_cpu_ns();
    for _ in 0..iters {
        black_box(f());
    }
    Duration::from_nanos(thread_cpu_ns().saturating_sub(start))
}

/// The whole process's CPU time, ns: `/proc/self/task/*/schedstat` summed over its threads
/// (rayon's workers included), what `/usr/bin/time` reports as user + system time of a
/// command, to compare a library benchmark with a whole process on a shared machine.
pub fn process_cpu_ns() -> u64 {
    std::fs::read_dir("/proc/self/task")
        .expect("/proc/self/task (Linux) lists the process's threads")
        .filter_map(|task| {
            let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
            stat.split_whitespace().next()?.parse::<u64>().ok()
        })
        .sum()
}

/// `iters` runs of `f` timed by the process's CPU time ([`process_cpu_ns`]): for criterion's
/// `iter_custom`, for work spread over threads.
pub fn process_cpu_time<R>(iters: u64, mut f: impl FnMut() -> R) -> Duration {
    let start = process_cpu_ns();
    for _ in 0..iters {
        black_box(f());
    }
    Duration::from_nanos(process_cpu_ns().saturating_sub(start))
}

/// A criterion [`Measurement`]: the benchmark thread's CPU time in ns ([`thread_cpu_ns`]).
/// Use with `SamplingMode::Flat` and long samples: the clock ticks at scheduler resolution.
pub struct ThreadCpu;

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Prints [`ThreadCpu`] values as `… cpu` times and throughputs.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (divisor, unit) = match typical {
            t if t < 1e3 => (1.0, "ns cpu"),
            t if t < 1e6 => (1e3, "µs cpu"),
            t if t < 1e9 => (1e6, "ms cpu"),
            _ => (1e9, "s cpu"),
        };
        values.iter_mut().for_each(|v| *v /= divisor);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match t {
            Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => *n,
            _ => 1,
        } as f64;
        values.iter_mut().for_each(|v| *v = n * 1e3 / *v);
        "M/s cpu"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}
