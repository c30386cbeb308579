//! `target/bench/summary.md`: one table per benchmark group.

use std::fmt::Write;

use super::records::{Record, Summary, Throughput, format_rate, format_time};

/// The machine line: processor, CPUs, load before and after, commit, compiler.
pub fn machine_line(summary: &Summary) -> String {
    let m = &summary.machine;
    let load = |l: [f64; 3]| format!("{:.2} / {:.2} / {:.2}", l[0], l[1], l[2]);
    format!(
        "{} ({} CPUs); load average (1/5/15 min) {} before, {} after; commit {}; {}",
        m.cpu,
        m.cpus,
        load(m.load_before),
        load(m.load_after),
        m.commit,
        m.rustc
    )
}

/// The summary table in Markdown.
pub fn summary_markdown(summary: &Summary) -> String {
    let mut out = String::from("# Benchmark summary\n\n");
    let _ = writeln!(out, "{}\n", machine_line(summary));
    out.push_str(
        "Medians per iteration with their 95 % confidence interval (criterion). `cpu` figures \
         are the benchmark thread's CPU time, which other jobs on the machine do not inflate. \
         Per element: the median divided by the declared throughput (frames, samples, \
         MTU-frames…).\n",
    );
    let mut group = None;
    for r in &summary.records {
        if group != Some(&r.group) {
            group = Some(&r.group);
            let _ = write!(
                out,
                "\n## {}\n\n| benchmark | clock | median | 95 % interval | per element | throughput |\n\
                 |---|---|---|---|---|---|\n",
                r.group
            );
        }
        let _ = writeln!(out, "{}", row(r));
    }
    out
}

/// One table row.
fn row(r: &Record) -> String {
    let name = match (r.function.is_empty(), r.parameter.is_empty()) {
        (false, false) => format!("{} / {}", r.function, r.parameter),
        (false, true) => r.function.clone(),
        (true, false) => r.parameter.clone(),
        (true, true) => "—".into(),
    };
    let (per_element, rate) = match r.throughput {
        Some(t) => {
            let n = t.count().max(1) as f64;
            let unit = match t {
                Throughput::Elements(_) => "elem",
                Throughput::Bytes(_) => "B",
            };
            (
                format!("{} ({})", format_time(r.median_ns / n), n as u64),
                format_rate(n * 1e9 / r.median_ns, unit),
            )
        }
        None => ("".into(), "".into()),
    };
    format!(
        "| {name} | {} | {} | {} – {} | {per_element} | {rate} |",
        if r.is_cpu_time() { "cpu" } else { "wall" },
        format_time(r.median_ns),
        format_time(r.median_interval_ns[0]),
        format_time(r.median_interval_ns[1]),
    )
}

#[cfg(test)]
mod tests {
    use super::super::records::{Machine, tests::record};
    use super::*;

    #[test]
    fn one_table_per_group_with_throughput() {
        let summary = Summary::new(
            Machine {
                cpu: "Xeon".into(),
                cpus: 2,
                ..Machine::default()
            },
            vec![
                record("g1/rigid/34", 34_000.0, [33_000.0, 35_000.0], Some(1000)),
                record(
                    "g1/elastic/34",
                    340_000.0,
                    [330_000.0, 350_000.0],
                    Some(1000),
                ),
                record("g2", 5e6, [4e6, 6e6], None),
            ],
        );
        let md = summary_markdown(&summary);
        assert!(md.contains("Xeon (2 CPUs)"));
        assert_eq!(md.matches("\n## ").count(), 2);
        assert!(
            md.contains("| rigid / 34 | wall | 34.0 µs | 33.0 µs – 35.0 µs | 34.0 ns (1000) |")
        );
        assert!(md.contains("29.412 Melem/s"));
        assert!(md.contains("| — | wall | 5.00 ms | 4.00 ms – 6.00 ms |  |  |"));
    }
}
