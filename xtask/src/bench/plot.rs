//! One SVG chart of measured series (plotters' SVG backend): each series its own points,
//! linear or logarithmic axes.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// Series colours.
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(127, 127, 127),
];

/// One measured series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points, in x order.
    pub points: Vec<(f64, f64)>,
    /// Join the points with a line (else markers only).
    pub line: bool,
}

/// A chart: title, axis labels, scales, series.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e}")
}

/// The range of the points along one axis, padded (a factor on a log axis).
fn range(values: impl Iterator<Item = f64>, log: bool, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        if from_zero {
            lo = lo.min(0.0);
        }
        if hi - lo < 1e-12 {
            hi = lo + 1.0;
        }
        let pad = 0.06 * (hi - lo);
        (if from_zero { lo } else { lo - pad }, hi + pad)
    }
}

/// An axis label without trailing zeros: `1000000`, `2.5`, `0.02`.
fn tick(v: &f64) -> String {
    let text = if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
    };
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

impl Chart {
    /// Renders the chart as an SVG document of `size` pixels.
    pub fn render(&self, size: (u32, u32)) -> Result<String> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let points = || self.series.iter().flat_map(|s| s.points.iter().copied());
            let x = range(points().map(|p| p.0), self.log_x, !self.log_x);
            let y = range(points().map(|p| p.1), self.log_y, !self.log_y);
            match (self.log_x, self.log_y) {
                (false, false) => self.draw(&root, x.0..x.1, y.0..y.1)?,
                (true, false) => self.draw(&root, (x.0..x.1).log_scale(), y.0..y.1)?,
                (false, true) => self.draw(&root, x.0..x.1, (y.0..y.1).log_scale())?,
                (true, true) => self.draw(&root, (x.0..x.1).log_scale(), (y.0..y.1).log_scale())?,
            }
            root.present().map_err(err)?;
        }
        Ok(svg)
    }

    fn draw<X, Y>(&self, root: &DrawingArea<SVGBackend<'_>, Shift>, x: X, y: Y) -> Result<()>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x, y)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        for (i, s) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            if s.line {
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))
                    .map_err(err)?;
            }
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?
                .label(s.label.as_str())
                .legend(move |(x, y)| Circle::new((x + 8, y), 4, color.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_linear_and_log_charts() {
        let mut chart = Chart {
            title: "cost".into(),
            x_label: "MTUs".into(),
            y_label: "µs per frame".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series {
                    label: "elastic".into(),
                    points: vec![(34.0, 20.0), (68.0, 40.0), (300.0, 180.0)],
                    line: true,
                },
                Series {
                    label: "full body".into(),
                    points: vec![(92.0, 60.0)],
                    line: false,
                },
            ],
        };
        let svg = chart.render((640, 400)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("elastic") && svg.contains("full body"));
        chart.log_x = true;
        chart.log_y = true;
        assert!(chart.render((640, 400)).unwrap().contains("MTUs"));
    }

    #[test]
    fn ticks_are_compact() {
        assert_eq!(tick(&1_000_000.0), "1000000");
        assert_eq!(tick(&50.0), "50");
        assert_eq!(tick(&2.5), "2.5");
        assert_eq!(tick(&0.02), "0.02");
    }

    #[test]
    fn ranges_are_padded_and_survive_empty_data() {
        assert_eq!(
            range([1.0, 10.0].into_iter(), true, false),
            (1.0 / 1.5, 15.0)
        );
        let (lo, hi) = range([34.0, 300.0].into_iter(), false, true);
        assert_eq!(lo, 0.0);
        assert!(hi > 300.0);
        assert_eq!(range(std::iter::empty(), false, false), (0.0, 1.0));
        assert_eq!(range([f64::NAN].into_iter(), true, false), (1.0, 10.0));
    }
}
