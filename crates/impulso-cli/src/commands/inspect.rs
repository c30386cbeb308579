//! `impulso inspect`: what a data file holds.

use std::path::PathBuf;

use std::io::Write as _;

use anyhow::Result;
use impulso_io::format_significant;
use impulso_io::storage::HeaderStyle;

/// Show what an OpenSim storage (.sto, .mot) or CSV file holds: its columns, units, sample
/// rate and time span. A quick way to check a file before giving it to another command.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The files (.sto, .mot or .csv with time in the first column).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

/// Prints a summary of each file.
pub fn run(args: Args) -> Result<()> {
    let mut out = std::io::stdout().lock();
    for path in &args.files {
        let is_csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let (series, header) = if is_csv {
            (impulso_io::read_series(path)?, None)
        } else {
            let storage = impulso_io::read_storage(path)?;
            (storage.series, Some(storage.header))
        };
        writeln!(out, "{}", path.display())?;
        if let Some(h) = header {
            let style = match h.style {
                HeaderStyle::Version1 => "OpenSim version-1 header",
                HeaderStyle::Legacy => "legacy (datacolumns/datarows) header",
            };
            writeln!(out, "  name:        {}", h.name)?;
            writeln!(out, "  header:      {style}")?;
            let degrees = match h.in_degrees {
                Some(true) => "degrees (converted to radians on use)",
                Some(false) => "radians",
                None => "not stated",
            };
            writeln!(out, "  angles:      {degrees}")?;
        }
        let (start, end) = series.span().unwrap_or((0.0, 0.0));
        writeln!(out, "  samples:     {}", series.len())?;
        writeln!(out, "  time:        {start} s to {end} s")?;
        match series.sample_rate() {
            Some(rate) => writeln!(out, "  sample rate: {} Hz (uniform)", decimals(rate, 6))?,
            None => writeln!(out, "  sample rate: not uniform")?,
        }
        writeln!(out, "  columns:     {}", series.n_columns())?;
        for (i, name) in series.names().iter().enumerate() {
            let column = series.column_at(i);
            let (lo, hi) = column
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            writeln!(
                out,
                "    {name:<28} {:>14} .. {:<14} {:?}",
                decimals(lo, 6),
                decimals(hi, 6),
                series.unit(i)
            )?;
        }
    }
    Ok(())
}

/// `value` with `places` decimals when it is of an ordinary magnitude, else with 7
/// significant digits in exponent notation (1e300 is one short field, not 300 digits).
fn decimals(value: f64, places: usize) -> String {
    if value == 0.0 || (1e-4..1e7).contains(&value.abs()) {
        format!("{value:.places$}")
    } else {
        format_significant(value, 7)
    }
}
