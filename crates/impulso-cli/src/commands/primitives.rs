//! `impulso primitives`: Gaussian excitation primitives fitted to the factors of a synergy
//! directory, the XP→MTU mapping derived from its weights, and `show` for a saved set.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::ids::gait2392;
use impulso_core::{Stance, StanceDetector};
use impulso_io::csv::read_table;
use impulso_io::output::OutputFormat;
use impulso_primitives::{
    Anatomy, Averaging, Factorisation, FitParams, Labelling, MtuMapping, Origin, Primitive,
    PrimitiveSet, Segment, Weights, fit_factor, label_factors,
};

/// Fit the paper's Gaussian excitation primitives to the factors of a synergy directory.
///
/// Reads DIR/weights.csv, DIR/activations.sto and DIR/segments.csv (as `impulso synergies`
/// writes them), cuts the factors into stances (time-normalised to POINTS samples), averages
/// them, fits g(t) = h·exp(−(t − b)²/(2c²)) − s to each mean by simulated annealing plus a
/// Nelder–Mead polish, labels the factors as the paper's XP1–XP5 by their dominant muscles, and
/// derives the XP→MTU mapping for the 34 gait2392 MTUs (W̄ ≥ CUTOFF; MTUs without EMG take
/// their anatomical module, then their Table 1 module). Writes the primitives and the mapping
/// as JSON and prints a report. `impulso primitives show FILE` prints a saved set.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    show: Option<Show>,
    /// The synergy directory.
    #[arg(required = true)]
    synergy_dir: Option<PathBuf>,
    /// Where to write the primitives (JSON).
    #[arg(short, long, default_value = "primitives.json")]
    output: PathBuf,
    /// Where to write the XP→MTU mapping (JSON); default: beside the output, `<stem>_mapping.json`.
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// Ground reactions (vertical force `ground_force_vy`) of each whole-file segment's source,
    /// once per source in order of appearance; needed only when H was not stance-normalised.
    #[arg(long = "grf")]
    grf: Vec<PathBuf>,
    /// Samples per stance.
    #[arg(long, default_value_t = 101)]
    points: usize,
    /// Weigh every stance the same (`stances`) or every source the same (`sources`).
    #[arg(long, value_enum, default_value_t = Average::Stances)]
    average: Average,
    /// Keep H's scale as written (default: rescale so that each factor's largest weight is 1,
    /// which puts H in the units of the envelopes; W·H is unchanged).
    #[arg(long)]
    keep_scale: bool,
    /// Where one Gaussian does not describe a factor, evaluate the two-Gaussian fit instead
    /// (default: keep the single Gaussian of the paper's method and say so).
    #[arg(long)]
    two_impulses: bool,
    /// Derive the mapping from the weights (`weights`) or use the paper's Table 1 (`table1`).
    #[arg(long, value_enum, default_value_t = MappingFrom::Weights)]
    mapping_from: MappingFrom,
    /// The weight cut-off of a module.
    #[arg(long, default_value_t = impulso_primitives::MODULE_CUTOFF)]
    cutoff: f64,
    /// Seed of the annealer.
    #[arg(long, default_value_t = FitParams::default().seed)]
    seed: u64,
}

#[derive(Debug, clap::Subcommand)]
enum Show {
    /// Print a saved primitive set: h, b, c, s, R², NRMSD; optionally plot it (SVG).
    Show(ShowArgs),
}

#[derive(Debug, clap::Args)]
struct ShowArgs {
    /// A primitives file written by `impulso primitives`.
    file: PathBuf,
    /// Plot every factor (mean ± SD) with its fitted primitive, like Figure 2B of the paper.
    #[arg(long)]
    svg: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if let Some(Show::Show(show)) = args.show {
        return run_show(&show);
    }
    let dir = args
        .synergy_dir
        .clone()
        .context("a synergy directory is needed")?;
    run_fit(&args, &dir)
}

/// The parts of a synergy directory.
struct SynergyDir {
    weights: Weights,
    factorisation: Factorisation,
}

fn read_synergy_dir(dir: &Path) -> Result<SynergyDir> {
    let weights_path = dir.join("weights.csv");
    let table = read_table(&weights_path)?;
    let factors: Vec<String> = table
        .headers()
        .iter()
        .filter(|h| h.starts_with("factor") && !h.ends_with("_normalised"))
        .cloned()
        .collect();
    if factors.is_empty() {
        bail!("{}: no factor columns", weights_path.display());
    }
    let groups: Vec<String> = table
        .text_column("group")?
        .iter()
        .map(|s| s.to_string())
        .collect();
    let columns = factors
        .iter()
        .map(|f| table.column(f))
        .collect::<Result<Vec<_>, _>>()?;
    let values = (0..groups.len())
        .map(|i| columns.iter().map(|c| c[i]).collect())
        .collect();
    let weights = Weights::new(groups, factors.clone(), values)
        .with_context(|| weights_path.display().to_string())?;

    let activations_path = dir.join("activations.sto");
    let activations = impulso_io::read_series(&activations_path)?;
    let h = factors
        .iter()
        .map(|f| activations.column(f).map(<[f64]>::to_vec))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| activations_path.display().to_string())?;

    let segments_path = dir.join("segments.csv");
    let table = read_table(&segments_path)?;
    let text = |name: &str| -> Result<Vec<String>> {
        Ok(table
            .text_column(name)?
            .iter()
            .map(|s| s.to_string())
            .collect())
    };
    let (source, trial, normalised) = (text("source")?, text("trial")?, text("normalised")?);
    let (start, end) = (table.column("start_s")?, table.column("end_s")?);
    let (first, count) = (table.column("first_sample")?, table.column("n_samples")?);
    let mut segments = Vec::with_capacity(source.len());
    for i in 0..source.len() {
        let line = table.line_of(i);
        let index = |v: f64, what: &str| -> Result<usize> {
            if v >= 0.0 && v.fract() == 0.0 {
                Ok(v as usize)
            } else {
                bail!(
                    "{}:{line}: {what} = {v} is not a sample index",
                    segments_path.display()
                )
            }
        };
        let normalised = match normalised[i].as_str() {
            "true" => true,
            "false" => false,
            other => bail!(
                "{}:{line}: normalised = '{other}' (true or false)",
                segments_path.display()
            ),
        };
        segments.push(Segment {
            source: source[i].clone(),
            trial: trial[i].clone(),
            start_s: start[i],
            end_s: end[i],
            first_sample: index(first[i], "first_sample")?,
            n_samples: index(count[i], "n_samples")?,
            normalised,
        });
    }
    let factorisation =
        Factorisation::new(factors, h, segments).with_context(|| dir.display().to_string())?;
    Ok(SynergyDir {
        weights,
        factorisation,
    })
}

/// The stances of every whole-file source, from the `--grf` files in order.
fn whole_file_stances(
    factorisation: &Factorisation,
    grf: &[PathBuf],
) -> Result<BTreeMap<String, Vec<Stance>>> {
    let mut sources: Vec<&str> = Vec::new();
    for s in factorisation.segments().iter().filter(|s| !s.normalised) {
        if !sources.contains(&s.source.as_str()) {
            sources.push(&s.source);
        }
    }
    if sources.len() != grf.len() {
        bail!(
            "{} whole-file source(s) ({}) need as many --grf files, {} given",
            sources.len(),
            sources.join(", "),
            grf.len()
        );
    }
    let detector = StanceDetector::default();
    let mut out = BTreeMap::new();
    for (source, path) in sources.iter().zip(grf) {
        let series = impulso_io::read_series(path)?;
        let force = series
            .column("ground_force_vy")
            .with_context(|| path.display().to_string())?;
        out.insert(source.to_string(), detector.detect(series.time(), force)?);
    }
    Ok(out)
}

/// Where the mapping goes: --mapping, or `<stem>_mapping.json` beside the output.
fn mapping_path(args: &Args) -> PathBuf {
    args.mapping
        .clone()
        .unwrap_or_else(|| crate::files::mapping_beside(&args.output))
}

fn run_fit(args: &Args, dir: &Path) -> Result<()> {
    // The outputs are checked (and their folders created) before the work.
    let mapping_path = mapping_path(args);
    let inputs = [
        dir.join("weights.csv"),
        dir.join("activations.sto"),
        dir.join("segments.csv"),
    ];
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    for path in [&args.output, &mapping_path] {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| parent.display().to_string())?;
        }
        crate::files::output_file(path, OutputFormat::Json, &inputs)?;
    }
    let mut err = std::io::stderr().lock();
    let SynergyDir {
        mut weights,
        mut factorisation,
    } = read_synergy_dir(dir)?;
    if !args.keep_scale {
        let scales = weights.unit_peak_scales();
        if scales.iter().all(|s| *s > 0.0) {
            weights.rescale(&scales)?;
            factorisation.rescale(&scales)?;
        }
    }
    let stances = whole_file_stances(&factorisation, &args.grf)?;
    let curves = factorisation.stance_curves(&stances, args.points)?;
    let averaged = curves.average(match args.average {
        Average::Stances => Averaging::Stances,
        Average::Sources => Averaging::Sources,
    })?;
    let settings = FitParams {
        seed: args.seed,
        ..Default::default()
    }
    .check()?;
    let mtus = gait2392::mtus();
    let anatomy = Anatomy::sartori2013();
    let labelling = label_factors(&weights, &anatomy, &mtus);
    let mut primitives = Vec::with_capacity(averaged.factors.len());
    let mut fits = Vec::with_capacity(averaged.factors.len());
    for (j, factor) in averaged.factors.iter().enumerate() {
        write!(
            err,
            "fitting {} ({} stances) ... ",
            factor.name, factor.n_stances
        )?;
        err.flush()?;
        let fit = fit_factor(&factor.name, &averaged.percent, &factor.mean, &settings)?;
        match &fit.pattern {
            None => writeln!(err, "R² {:.3}", fit.single.quality.r2)?,
            Some(p) => writeln!(err, "not one impulse ({p})")?,
        }
        let mut primitive =
            Primitive::from_fit(&fit, Some(factor), &averaged.percent, args.two_impulses);
        primitive.labels = labelling.factors[j].xps.clone();
        primitives.push(primitive);
        fits.push(fit);
    }
    let set = PrimitiveSet::new(primitives)?;
    let (mapping, ignored) = match args.mapping_from {
        MappingFrom::Table1 => (MtuMapping::sartori2013(), Vec::new()),
        MappingFrom::Weights => {
            let d = MtuMapping::from_weights(&weights, &labelling, &anatomy, &mtus, args.cutoff)?;
            (d.mapping, d.ignored_channels)
        }
    };
    // The mapping must drive the 34 MTUs with this set.
    mapping.resolve(&mtus, &set)?;
    impulso_io::atomic_write(&args.output, serde_json::to_string_pretty(&set)?.as_bytes())?;
    impulso_io::atomic_write(
        &mapping_path,
        serde_json::to_string_pretty(&mapping)?.as_bytes(),
    )?;

    let mut report = String::new();
    writeln!(
        report,
        "# impulso primitives: {} ({} factors, {} stances, {}; H {})",
        dir.display(),
        set.len(),
        curves.pieces.len(),
        match args.average {
            Average::Stances => "every stance weighs the same",
            Average::Sources => "every source weighs the same",
        },
        if args.keep_scale {
            "as written"
        } else {
            "scaled so that each factor's largest weight is 1"
        }
    )?;
    report.push_str(&table(&set));
    writeln!(
        report,
        "paper (Sartori et al. 2013, Figure 2B): R² 0.74–0.94, NRMSD 0.0003–0.25"
    )?;
    report.push_str(&notes(&set));
    report.push_str(&labels(&labelling, &weights));
    report.push_str(&modules(&mapping, args.mapping_from, args.cutoff));
    if !ignored.is_empty() {
        writeln!(
            report,
            "channels not used (unknown to the anatomy, or all weights 0): {}",
            ignored.join(", ")
        )?;
    }
    writeln!(
        report,
        "wrote {} and {}",
        args.output.display(),
        mapping_path.display()
    )?;
    let mut out = std::io::stdout().lock();
    out.write_all(report.as_bytes())?;
    Ok(())
}

fn table(set: &PrimitiveSet) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<10} {:<9} {:>8} {:>8} {:>8} {:>9} {:>7} {:>8}",
        "primitive", "XP", "h", "b (%)", "c (%)", "s", "R²", "NRMSD"
    );
    for p in set.primitives() {
        let label = if p.labels.is_empty() {
            "-".to_string()
        } else {
            p.labels.join(",")
        };
        let _ = writeln!(
            s,
            "{:<10} {:<9} {:>8.4} {:>8.2} {:>8.2} {:>9.4} {:>7.3} {:>8.4}",
            p.name, label, p.h, p.b, p.c, p.s, p.r2, p.nrmsd
        );
        if let Some(second) = &p.second {
            let _ = writeln!(
                s,
                "{:<10} {:<9} {:>8.4} {:>8.2} {:>8.2}   (second impulse)",
                "", "", second.h, second.b, second.c
            );
        }
    }
    s
}

fn notes(set: &PrimitiveSet) -> String {
    let mut s = String::new();
    let defaults = FitParams::default();
    for p in set.primitives() {
        if let Some(n) = &p.not_single_impulse {
            let [a, b] = n.two;
            let _ = writeln!(
                s,
                "{}: NOT ONE IMPULSE: {}; one Gaussian R² {:.3}, NRMSD {:.4}; two Gaussians (h, b, c = {:.3}, {:.1}, {:.1} and {:.3}, {:.1}, {:.1}; s = {:.4}) R² {:.3}, NRMSD {:.4}{}",
                p.name,
                n.pattern,
                n.single_fit.r2,
                n.single_fit.nrmsd,
                a.h,
                a.b,
                a.c,
                b.h,
                b.b,
                b.c,
                n.two_s,
                n.two_fit.r2,
                n.two_fit.nrmsd,
                if n.using_two {
                    " (used)"
                } else {
                    " (not used: --two-impulses uses it)"
                }
            );
        }
        if (p.c - defaults.max_width).abs() < 1e-6 {
            let _ = writeln!(
                s,
                "{}: width at its bound c = {} %: the factor is broader than one impulse",
                p.name, defaults.max_width
            );
        }
        if p.b.abs() < 1e-6 || (p.b - 100.0).abs() < 1e-6 {
            let _ = writeln!(
                s,
                "{}: centre at the edge of stance (b = {:.0} %): the burst peaks at or beyond it",
                p.name, p.b
            );
        }
        if let Some(f) = &p.factor
            && f.mean.iter().any(|v| *v > 1.0)
        {
            let _ = writeln!(
                s,
                "{}: the factor exceeds 1 where the excitation is clamped",
                p.name
            );
        }
    }
    s
}

fn labels(labelling: &Labelling, weights: &Weights) -> String {
    let mut s =
        String::from("which factor stands for each of the paper's XPs (by dominant muscles):\n");
    for m in &labelling.xps {
        let _ = match m.factor {
            Some(j) => writeln!(
                s,
                "  {} → {} (its defining groups recorded: {}; mean weight {:.2})",
                m.xp,
                weights.factors()[j],
                m.channels.join(", "),
                m.score
            ),
            None => writeln!(
                s,
                "  {} → none (none of its defining groups was recorded)",
                m.xp
            ),
        };
    }
    for f in &labelling.factors {
        let dominant: Vec<String> = f
            .dominant
            .iter()
            .map(|(g, w)| format!("{g} {w:.2}"))
            .collect();
        let _ = writeln!(
            s,
            "  {}: dominated by {}{}",
            f.factor,
            dominant.join(", "),
            if f.xps.is_empty() {
                " (stands for no XP of the paper)".to_string()
            } else {
                String::new()
            }
        );
    }
    s
}

/// How `--average` weighs the stances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Average {
    /// Every stance the same.
    Stances,
    /// Every source the same.
    Sources,
}

/// Where `--mapping-from` takes the XP→MTU mapping from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MappingFrom {
    /// Derived from the weights.
    Weights,
    /// The paper's Table 1.
    #[value(name = "table1")]
    Table1,
}

fn modules(mapping: &MtuMapping, from: MappingFrom, cutoff: f64) -> String {
    let mut s = if from == MappingFrom::Table1 {
        String::from("XP→MTU mapping: the paper's Table 1\n")
    } else {
        format!(
            "XP→MTU mapping from the weights (W̄ ≥ {cutoff}; no EMG: anatomical module, then Table 1):\n"
        )
    };
    for module in &mapping.modules {
        let members: Vec<String> = module
            .mtus
            .iter()
            .map(|m| match &m.origin {
                Origin::Emg { channels } if channels.len() == 1 && channels[0] == m.mtu => {
                    format!("{} (EMG)", m.mtu)
                }
                Origin::Emg { channels } => format!("{} (EMG {})", m.mtu, channels.join("+")),
                Origin::Anatomy { channels } => {
                    format!("{} (anatomy: {})", m.mtu, channels.join("+"))
                }
                Origin::Table1 => format!("{} (Table 1)", m.mtu),
            })
            .collect();
        let _ = writeln!(
            s,
            "  {} = {}: {}",
            module.name,
            if module.primitives.len() == 1 {
                module.primitives[0].clone()
            } else {
                format!(
                    "({})/{}",
                    module.primitives.join(" + "),
                    module.primitives.len()
                )
            },
            members.join(", ")
        );
    }
    s
}

fn run_show(args: &ShowArgs) -> Result<()> {
    if let Some(svg) = &args.svg {
        crate::files::output_file(svg, OutputFormat::Svg, &[&args.file])?;
    }
    let set: PrimitiveSet = crate::files::read_json(&args.file)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "# {} ({} primitives)", args.file.display(), set.len())?;
    out.write_all(table(&set).as_bytes())?;
    out.write_all(notes(&set).as_bytes())?;
    if let Some(svg) = &args.svg {
        let figure = plot(&set)?;
        impulso_io::atomic_write(svg, figure.as_bytes())?;
        writeln!(out, "wrote {}", svg.display())?;
    }
    Ok(())
}

/// Figure 2B of the paper: each factor's mean ± SD across stances with its primitive.
fn plot(set: &PrimitiveSet) -> Result<String> {
    use plotters::prelude::*;
    let n = set.len();
    let columns = n.min(3);
    let rows = n.div_ceil(columns);
    let (width, height) = (360 * columns as u32, 260 * rows as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
        let panels = root.split_evenly((rows, columns));
        for (p, area) in set.primitives().iter().zip(panels.iter()) {
            let percent: Vec<f64> = (0..=200).map(|i| f64::from(i) / 2.0).collect();
            let fitted: Vec<(f64, f64)> = percent
                .iter()
                .map(|&t| (t, p.curve(t).clamp(0.0, 1.0)))
                .collect();
            let mut top = fitted.iter().map(|v| v.1).fold(0.0, f64::max);
            if let Some(f) = &p.factor {
                top = f
                    .mean
                    .iter()
                    .zip(&f.sd)
                    .map(|(m, s)| m + s)
                    .fold(top, f64::max);
            }
            let top = if top > 0.0 { 1.1 * top } else { 1.0 };
            let label = if p.labels.is_empty() {
                String::new()
            } else {
                format!(" ({})", p.labels.join(", "))
            };
            let caption = format!("{}{}: R² {:.3}, NRMSD {:.3}", p.name, label, p.r2, p.nrmsd);
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(0.0..100.0, 0.0..top)
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            chart
                .configure_mesh()
                .x_desc("% of stance")
                .y_desc("excitation")
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| anyhow::anyhow!("{e}"))?;
            if let Some(f) = &p.factor {
                let band: Vec<(f64, f64)> = f
                    .percent
                    .iter()
                    .zip(f.mean.iter().zip(&f.sd))
                    .map(|(&t, (m, s))| (t, m + s))
                    .chain(
                        f.percent
                            .iter()
                            .zip(f.mean.iter().zip(&f.sd))
                            .rev()
                            .map(|(&t, (m, s))| (t, (m - s).max(0.0))),
                    )
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band,
                        RGBColor(180, 180, 180).mix(0.5).filled(),
                    )))
                    .map_err(|e| anyhow::anyhow!("{e}"))?
                    .label("factor ± SD")
                    .legend(|(x, y)| {
                        Rectangle::new(
                            [(x, y - 4), (x + 16, y + 4)],
                            RGBColor(180, 180, 180).mix(0.5).filled(),
                        )
                    });
                chart
                    .draw_series(LineSeries::new(
                        f.percent.iter().copied().zip(f.mean.iter().copied()),
                        BLACK.stroke_width(2),
                    ))
                    .map_err(|e| anyhow::anyhow!("{e}"))?
                    .label(format!("factor mean ({} stances)", f.n_stances))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(2))
                    });
            }
            chart
                .draw_series(LineSeries::new(fitted, RED.stroke_width(2)))
                .map_err(|e| anyhow::anyhow!("{e}"))?
                .label("primitive")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], RED.stroke_width(2)));
            if let Some(n) = p.not_single_impulse.as_ref().filter(|n| !n.using_two) {
                let two: Vec<(f64, f64)> = percent
                    .iter()
                    .map(|&t| {
                        (
                            t,
                            (n.two[0].value(t) + n.two[1].value(t) - n.two_s).clamp(0.0, 1.0),
                        )
                    })
                    .collect();
                chart
                    .draw_series(LineSeries::new(two, BLUE.stroke_width(1)))
                    .map_err(|e| anyhow::anyhow!("{e}"))?
                    .label(format!("two Gaussians, R² {:.3}", n.two_fit.r2))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], BLUE.stroke_width(1))
                    });
                chart
                    .configure_series_labels()
                    .label_font(("sans-serif", 11))
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK.mix(0.3))
                    .draw()
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
            }
        }
        root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(svg)
}
