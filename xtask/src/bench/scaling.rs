//! `cargo xtask bench --scaling`: the figures of `benches/benches/scaling.rs` as SVG charts
//! under `docs/figures/` and a table with least-squares slopes (`target/bench/scaling.md`).

use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

use anyhow::Result;

use super::peers::PeerFigure;
use super::plot::{Chart, Series};
use super::records::{Record, Summary};
use super::report::machine_line;

/// One chart's worth: which group, how to read x and y.
struct Figure {
    /// Benchmark group (criterion's `group_id`).
    group: &'static str,
    /// SVG file under docs/figures/.
    file: &'static str,
    title: &'static str,
    x_label: &'static str,
    y_label: &'static str,
    log: bool,
    /// y from a record (seconds → the chart's unit).
    y: fn(&Record) -> Option<f64>,
    /// Peer series: (legend, key prefix; the key ends with the x value, e.g. `…16x4000 …`).
    peer: Option<(&'static str, &'static str, &'static str)>,
}

const FIGURES: &[Figure] = &[
    Figure {
        group: "scaling/model frame",
        file: "scaling-model-frame.svg",
        title: "One model frame (Model::step) against the number of MTUs",
        x_label: "MTUs",
        y_label: "µs per frame (thread CPU time)",
        log: false,
        y: |r| r.per_element_ns().map(|ns| ns / 1e3),
        peer: None,
    },
    Figure {
        group: "scaling/nmf 16 x n, k 5, 50 iterations",
        file: "scaling-nmf.svg",
        title: "NMF of a 16 x n matrix, k = 5, 50 HALS iterations",
        x_label: "n (samples)",
        y_label: "ms per factorisation",
        log: true,
        y: |r| Some(r.median_ns / 1e6),
        peer: Some((
            "scikit-learn (faster BLAS thread count)",
            "scikit-learn/nmf 16x",
            " 50 iterations",
        )),
    },
    Figure {
        group: "scaling/calibration evaluation, trials",
        file: "scaling-calibration-trials.svg",
        title: "One calibration objective evaluation against the number of trials",
        x_label: "trials (stance windows)",
        y_label: "µs per evaluation",
        log: false,
        y: |r| Some(r.median_ns / 1e3),
        peer: None,
    },
    Figure {
        group: "scaling/calibration evaluation, parameters",
        file: "scaling-calibration-parameters.svg",
        title: "One calibration objective evaluation against the number of parameters",
        x_label: "calibrated parameters",
        y_label: "µs per evaluation",
        log: false,
        y: |r| Some(r.median_ns / 1e3),
        peer: None,
    },
    Figure {
        group: "scaling/calibration run, parameters",
        file: "scaling-calibration-run.svg",
        title: "One temperature of annealing (20 n evaluations) against the parameters n",
        x_label: "calibrated parameters n",
        y_label: "ms per temperature",
        log: false,
        y: |r| Some(r.median_ns / 1e6),
        peer: None,
    },
];

/// Least-squares line `y = a + b x` through the points (None below two distinct x).
pub fn linear_fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| {
        let b = sxy / sxx;
        (my - b * mx, b)
    })
}

/// The slope of log y against log x: 1 for linear growth.
pub fn log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    linear_fit(&logs).map(|(_, b)| b)
}

/// Series of one group: function → points (parameter, y), in x order.
fn series_of(summary: &Summary, figure: &Figure) -> BTreeMap<String, Vec<(f64, f64)>> {
    let mut out: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for r in summary.records.iter().filter(|r| r.group == figure.group) {
        if let (Some(x), Some(y)) = (r.parameter_value(), (figure.y)(r)) {
            out.entry(r.function.clone()).or_default().push((x, y));
        }
    }
    for points in out.values_mut() {
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out
}

/// The peer series of a figure, from keys `<prefix><x><suffix>` (seconds → ms).
fn peer_series(figure: &Figure, peers: &[PeerFigure]) -> Option<Series> {
    let (label, prefix, suffix) = figure.peer?;
    let mut points: Vec<(f64, f64)> = peers
        .iter()
        .filter_map(|p| {
            let x = p
                .key
                .strip_prefix(prefix)?
                .strip_suffix(suffix)?
                .parse()
                .ok()?;
            Some((x, p.seconds * 1e3))
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    (!points.is_empty()).then(|| Series {
        label: label.into(),
        points,
        line: true,
    })
}

/// Writes the charts that have data under `docs/figures/` and returns the Markdown table.
pub fn write(root: &Path, summary: &Summary, peers: &[PeerFigure]) -> Result<String> {
    let mut md = String::from("# Scaling\n\n");
    let _ = writeln!(md, "{}\n", machine_line(summary));
    for figure in FIGURES {
        let series = series_of(summary, figure);
        if series.is_empty() {
            let _ = writeln!(md, "## {}\n\nno figures in this run\n", figure.title);
            continue;
        }
        let _ = writeln!(
            md,
            "## {}\n\n![{}](../../docs/figures/{})\n\n| series | points (x: y) | fit |\n|---|---|---|",
            figure.title, figure.title, figure.file
        );
        let mut chart = Chart {
            title: figure.title.into(),
            x_label: figure.x_label.into(),
            y_label: figure.y_label.into(),
            log_x: figure.log,
            log_y: figure.log,
            series: Vec::new(),
        };
        let peer = peer_series(figure, peers);
        for (label, points) in series
            .iter()
            .map(|(l, p)| (l.clone(), p.clone()))
            .chain(peer.iter().map(|s| (s.label.clone(), s.points.clone())))
        {
            let listed: Vec<String> = points.iter().map(|(x, y)| format!("{x}: {y:.4}")).collect();
            let fit = if figure.log {
                log_slope(&points).map_or(String::new(), |b| format!("log-log slope {b:.3}"))
            } else {
                linear_fit(&points).map_or(String::new(), |(a, b)| {
                    format!("{a:.3} + {b:.4} per unit of x")
                })
            };
            let _ = writeln!(md, "| {label} | {} | {fit} |", listed.join(", "));
            chart.series.push(Series {
                line: points.len() > 1,
                label,
                points,
            });
        }
        md.push('\n');
        let svg = chart.render((760, 460))?;
        super::write(&root.join("docs/figures").join(figure.file), svg.as_bytes())?;
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::super::records::{Machine, tests::record};
    use super::*;

    #[test]
    fn fits_recover_lines_and_powers() {
        let points: Vec<(f64, f64)> = [34.0, 68.0, 300.0]
            .iter()
            .map(|&n| (n, 2.0 + 0.5 * n))
            .collect();
        let (a, b) = linear_fit(&points).unwrap();
        assert!((a - 2.0).abs() < 1e-9 && (b - 0.5).abs() < 1e-12);
        let power: Vec<(f64, f64)> = [1e3, 1e4, 1e5]
            .iter()
            .map(|&n: &f64| (n, 3.0 * n.powf(1.2)))
            .collect();
        assert!((log_slope(&power).unwrap() - 1.2).abs() < 1e-9);
        assert!(linear_fit(&[(1.0, 1.0)]).is_none());
        assert!(linear_fit(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }

    #[test]
    fn writes_the_charts_with_data() {
        let dir = tempfile::tempdir().unwrap();
        let summary = Summary::new(
            Machine::default(),
            vec![
                record(
                    "scaling/model frame/elastic, replicated, cpu/34",
                    4e6,
                    [4e6, 4e6],
                    Some(200),
                ),
                record(
                    "scaling/model frame/elastic, replicated, cpu/68",
                    8e6,
                    [8e6, 8e6],
                    Some(200),
                ),
                record(
                    "scaling/model frame/elastic, gait2392 92, cpu/92",
                    11e6,
                    [1.1e7, 1.1e7],
                    Some(200),
                ),
                record(
                    "scaling/nmf 16 x n, k 5, 50 iterations/rayon/1000",
                    1e6,
                    [1e6, 1e6],
                    Some(1000),
                ),
                record(
                    "scaling/nmf 16 x n, k 5, 50 iterations/rayon/4000",
                    4e6,
                    [4e6, 4e6],
                    Some(4000),
                ),
            ],
        );
        let peers = vec![PeerFigure {
            key: "scikit-learn/nmf 16x4000 50 iterations".into(),
            seconds: 0.02,
            peer: "scikit-learn".into(),
            note: String::new(),
        }];
        let md = write(dir.path(), &summary, &peers).unwrap();
        // 4 ms / 200 frames = 20 µs per frame; 8 ms → 40 µs: 0 + 0.5882 per MTU.
        assert!(md.contains("| elastic, replicated, cpu | 34: 20.0000, 68: 40.0000 | 0.000 + 0.5882 per unit of x |"), "{md}");
        assert!(
            md.contains("| scikit-learn (faster BLAS thread count) | 4000: 20.0000 |"),
            "{md}"
        );
        assert!(md.contains("log-log slope 1.000"));
        assert!(md.contains("no figures in this run"));
        let figures = dir.path().join("docs/figures");
        assert!(figures.join("scaling-model-frame.svg").is_file());
        assert!(figures.join("scaling-nmf.svg").is_file());
        assert!(!figures.join("scaling-calibration-trials.svg").exists());
    }
}
