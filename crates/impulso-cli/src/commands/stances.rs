//! `impulso stances`: stance phases from the vertical ground reaction force.

use std::path::PathBuf;

use std::io::Write as _;

use anyhow::{Context, Result};
use impulso_core::StanceDetector;

/// List the stance phases (foot strike to foot off) found in a ground reaction file.
///
/// A stance starts when the vertical force rises through THRESHOLD and ends when it falls
/// through THRESHOLD - HYSTERESIS; contacts shorter than MIN_DURATION or cut by the ends of the
/// recording are dropped, and so are the other foot's contacts on a shared treadmill belt
/// (stances of one foot start at least 70 % of a stride apart).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Ground reactions (.mot, .sto or .csv), e.g. the CEINMS-RT `XLD.mot`.
    file: PathBuf,
    /// The vertical force column.
    #[arg(long, default_value = "ground_force_vy")]
    column: String,
    /// Force that starts a stance, N.
    #[arg(long, default_value_t = 20.0)]
    threshold: f64,
    /// How far below the threshold the force must fall to end a stance, N.
    #[arg(long, default_value_t = 5.0)]
    hysteresis: f64,
    /// Shortest stance kept, s.
    #[arg(long, default_value_t = 0.2)]
    min_duration: f64,
    /// Minimum spacing of two stances of one foot, as a fraction of the stride (0 keeps all).
    #[arg(long, default_value_t = 0.7)]
    min_stride_fraction: f64,
}

/// Prints one line per stance.
pub fn run(args: Args) -> Result<()> {
    let mut out = std::io::stdout().lock();
    let detector = StanceDetector::new(
        args.threshold,
        args.hysteresis,
        args.min_duration,
        args.min_stride_fraction,
    )?;
    let series = impulso_io::read_series(&args.file)?;
    let force = series
        .column(&args.column)
        .with_context(|| format!("{}", args.file.display()))?;
    let stances = detector.detect(series.time(), force)?;
    writeln!(
        out,
        "# {} stances in {}",
        stances.len(),
        args.file.display()
    )?;
    writeln!(out, "index\tfoot_strike_s\tfoot_off_s\tduration_s")?;
    for (i, s) in stances.iter().enumerate() {
        writeln!(
            out,
            "{i}\t{:.4}\t{:.4}\t{:.4}",
            s.start,
            s.end,
            s.duration()
        )?;
    }
    Ok(())
}
