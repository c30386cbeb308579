//! SVG figures (plotters' SVG backend): grids of panels, each with curves and optional ± SD
//! bands, and grouped bar charts (the paper's weight panels).

use anyhow::{Result, anyhow};
use plotters::prelude::*;

/// Colours of the three sources every figure compares.
pub const EXPERIMENTAL: RGBColor = RGBColor(0, 0, 0);
/// XP-driven model.
pub const XP: RGBColor = RGBColor(200, 40, 40);
/// EMG-driven model.
pub const EMG: RGBColor = RGBColor(30, 90, 200);
/// EMG-assisted (hybrid) model.
pub const HYBRID: RGBColor = RGBColor(30, 150, 70);
/// A fourth colour (fits, thresholds).
pub const ACCENT: RGBColor = RGBColor(230, 140, 0);

/// Distinct colours for factors / bars.
pub const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// y values at the panel's x.
    pub y: Vec<f64>,
    /// ± band drawn around `y` when given.
    pub sd: Option<Vec<f64>>,
    /// Draw markers at the points instead of a bare line.
    pub markers: bool,
}

impl Curve {
    /// A curve without band.
    pub fn line(label: impl Into<String>, color: RGBColor, y: Vec<f64>) -> Self {
        Curve {
            label: label.into(),
            color,
            y,
            sd: None,
            markers: false,
        }
    }

    /// A curve with a ± SD band.
    pub fn with_sd(label: impl Into<String>, color: RGBColor, y: Vec<f64>, sd: Vec<f64>) -> Self {
        Curve {
            sd: Some(sd),
            ..Curve::line(label, color, y)
        }
    }
}

/// One panel: a title, an x axis shared by its curves, the curves, optional horizontal
/// reference line.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// x values.
    pub x: Vec<f64>,
    /// The curves.
    pub curves: Vec<Curve>,
    /// A dashed horizontal line (e.g. the VAF threshold).
    pub reference: Option<f64>,
}

/// A grid of panels with common axis labels and a legend in the first panel.
pub struct Grid<'a> {
    /// The panels, row by row.
    pub panels: &'a [Panel],
    /// Panels per row.
    pub columns: usize,
    /// x-axis label.
    pub x_label: &'a str,
    /// y-axis label.
    pub y_label: &'a str,
    /// Panel size in pixels.
    pub panel_size: (u32, u32),
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting: {e}")
}

fn y_range(panel: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in &panel.curves {
        for (i, &v) in c.y.iter().enumerate() {
            let s = c.sd.as_ref().map_or(0.0, |s| s[i]);
            lo = lo.min(v - s);
            hi = hi.max(v + s);
        }
    }
    if let Some(r) = panel.reference {
        lo = lo.min(r);
        hi = hi.max(r);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad, hi + pad)
}

impl Grid<'_> {
    /// Renders the grid as an SVG document.
    pub fn render(&self) -> Result<String> {
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let (w, h) = self.panel_size;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (w * columns as u32, h * rows as u32))
                .into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let areas = root.split_evenly((rows, columns));
            // The legend goes on the first panel with the most curves.
            let most = self
                .panels
                .iter()
                .map(|p| p.curves.len())
                .max()
                .unwrap_or(0);
            let legend = self.panels.iter().position(|p| p.curves.len() == most);
            for (index, (panel, area)) in self.panels.iter().zip(areas.iter()).enumerate() {
                draw_panel(
                    panel,
                    area,
                    self.x_label,
                    self.y_label,
                    Some(index) == legend,
                )?;
            }
            root.present().map_err(err)?;
        }
        Ok(svg)
    }
}

fn draw_panel(
    panel: &Panel,
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    x_label: &str,
    y_label: &str,
    legend: bool,
) -> Result<()> {
    let (x0, x1) = match (panel.x.first(), panel.x.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        _ => (0.0, 1.0),
    };
    let (y0, y1) = y_range(panel);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 14))
        .margin(6)
        .x_label_area_size(28)
        .y_label_area_size(44)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(6)
        .y_labels(5)
        .light_line_style(WHITE)
        .label_style(("sans-serif", 10))
        .draw()
        .map_err(err)?;
    if let Some(r) = panel.reference {
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, r), (x1, r)],
                4,
                3,
                ACCENT.stroke_width(1),
            ))
            .map_err(err)?;
    }
    for c in &panel.curves {
        if let Some(sd) = &c.sd {
            let band: Vec<(f64, f64)> = panel
                .x
                .iter()
                .zip(c.y.iter().zip(sd))
                .map(|(&x, (m, s))| (x, m + s))
                .chain(
                    panel
                        .x
                        .iter()
                        .zip(c.y.iter().zip(sd))
                        .rev()
                        .map(|(&x, (m, s))| (x, m - s)),
                )
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band,
                    c.color.mix(0.15).filled(),
                )))
                .map_err(err)?;
        }
        let points: Vec<(f64, f64)> = panel.x.iter().copied().zip(c.y.iter().copied()).collect();
        let color = c.color;
        let series = chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(err)?;
        series.label(c.label.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
        });
        if c.markers {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(err)?;
        }
    }
    if legend && panel.curves.iter().any(|c| !c.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 10))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// A grouped bar chart: one group of bars per category, one bar per series (values ≥ 0).
pub struct Bars<'a> {
    /// Title.
    pub title: &'a str,
    /// Category names (x axis).
    pub categories: &'a [String],
    /// Series names (legend).
    pub series: &'a [String],
    /// `values[s][c]`.
    pub values: &'a [Vec<f64>],
    /// y-axis label.
    pub y_label: &'a str,
    /// A dashed horizontal line (the 0.4 cut-off).
    pub reference: Option<f64>,
}

impl Bars<'_> {
    /// Renders the chart as an SVG document.
    pub fn render(&self) -> Result<String> {
        let n_cat = self.categories.len().max(1);
        let n_ser = self.series.len().max(1);
        let width = (80 + 26 * n_cat * (n_ser + 1)).max(480) as u32;
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (width, 320)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let top = self
                .values
                .iter()
                .flatten()
                .copied()
                .fold(self.reference.unwrap_or(0.0), f64::max)
                .max(1e-9)
                * 1.55;
            let mut chart = ChartBuilder::on(&root)
                .caption(self.title, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(34)
                .y_label_area_size(44)
                .build_cartesian_2d(0.0..n_cat as f64, 0.0..top)
                .map_err(err)?;
            let categories = self.categories.to_vec();
            chart
                .configure_mesh()
                .disable_x_mesh()
                // Label positions fall on half-integers: the centres of the groups.
                .x_labels(2 * n_cat + 1)
                .x_label_formatter(&|x| {
                    if (x - x.floor() - 0.5).abs() < 1e-6 {
                        categories
                            .get(x.floor() as usize)
                            .cloned()
                            .unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_desc(self.y_label)
                .light_line_style(WHITE)
                .label_style(("sans-serif", 10))
                .draw()
                .map_err(err)?;
            let bar = 1.0 / (n_ser as f64 + 1.0);
            for (s, (name, values)) in self.series.iter().zip(self.values).enumerate() {
                let color = PALETTE[s % PALETTE.len()];
                chart
                    .draw_series(values.iter().enumerate().map(|(c, &v)| {
                        let x = c as f64 + bar * (s as f64 + 0.5);
                        Rectangle::new([(x, 0.0), (x + bar, v)], color.filled())
                    }))
                    .map_err(err)?
                    .label(name.clone())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 4), (x + 12, y + 4)], color.filled())
                    });
            }
            if let Some(r) = self.reference {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0.0, r), (n_cat as f64, r)],
                        4,
                        3,
                        BLACK.stroke_width(1),
                    ))
                    .map_err(err)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 10))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .draw()
                .map_err(err)?;
            root.present().map_err(err)?;
        }
        Ok(svg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_and_a_bar_chart_render() {
        let panel = Panel {
            title: "HipFE".into(),
            x: vec![0.0, 50.0, 100.0],
            curves: vec![
                Curve::with_sd(
                    "experimental",
                    EXPERIMENTAL,
                    vec![1.0, 2.0, 1.0],
                    vec![0.1; 3],
                ),
                Curve::line("XP", XP, vec![1.1, 1.9, 0.8]),
            ],
            reference: Some(1.5),
        };
        let svg = Grid {
            panels: &[panel.clone(), panel],
            columns: 2,
            x_label: "% stance",
            y_label: "N·m",
            panel_size: (300, 220),
        }
        .render()
        .unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("HipFE") && svg.contains("experimental"));
        let svg = Bars {
            title: "weights",
            categories: &["sol".into(), "tibant".into()],
            series: &["XP1".into(), "XP2".into()],
            values: &[vec![1.0, 0.2], vec![0.1, 1.0]],
            y_label: "W̄",
            reference: Some(0.4),
        }
        .render()
        .unwrap();
        assert!(svg.contains("tibant") && svg.contains("XP2"));
    }
}
