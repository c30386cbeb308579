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
    /// The vertical force column (default: found for --foot among the usual layouts).
    #[arg(long)]
    column: Option<String>,
    /// The foot whose vertical force column is looked for: `ground_force_r_vy`,
    /// `R_ground_force_vy`, `r_ground_force_vy`, then `ground_force_vy` for r;
    /// `ground_force_l_vy`, `L_ground_force_vy`, `l_ground_force_vy`, then
    /// `1_ground_force_vy` for l (OpenSim's example files put the second plate's force,
    /// the left foot's, under `1_`).
    #[arg(long, value_enum, default_value_t = Foot::R)]
    foot: Foot,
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
    let column = match &args.column {
        Some(c) => c.clone(),
        None => {
            let found = vertical_force_column(series.names(), args.foot)
                .with_context(|| format!("{}", args.file.display()))?;
            writeln!(
                std::io::stderr().lock(),
                "note: {}: vertical force of foot {}: column '{found}'",
                args.file.display(),
                args.foot.labels().0
            )?;
            found
        }
    };
    let force = series
        .column(&column)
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

/// Which foot's vertical force is looked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Foot {
    /// The right foot.
    R,
    /// The left foot.
    L,
}

impl Foot {
    /// The letter of the foot in OpenSim's column names, lower and upper case, and the prefix
    /// of its force plate in OpenSim's example files.
    fn labels(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Foot::R => ("r", "R", ""),
            Foot::L => ("l", "L", "1_"),
        }
    }
}

/// The vertical force column of `foot` among `names`, in the order of the `--foot` help.
pub fn vertical_force_column(names: &[String], foot: Foot) -> Result<String> {
    let (foot, upper, plate) = foot.labels();
    let candidates = [
        format!("ground_force_{foot}_vy"),
        format!("{upper}_ground_force_vy"),
        format!("{foot}_ground_force_vy"),
        format!("{plate}ground_force_vy"),
    ];
    candidates
        .iter()
        .find(|c| names.iter().any(|n| n == *c))
        .cloned()
        .with_context(|| {
            let vertical: Vec<&str> = names
                .iter()
                .map(String::as_str)
                .filter(|n| n.ends_with("vy"))
                .collect();
            format!(
                "no vertical force column of foot {foot} (looked for {}; columns ending in 'vy': {}); name it with --column",
                candidates.join(", "),
                if vertical.is_empty() { "none".to_string() } else { vertical.join(", ") }
            )
        })
}

#[cfg(test)]
mod tests {
    use super::{Foot, vertical_force_column};

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_usual_layouts_are_found_for_either_foot() {
        let rajagopal = names(&["time", "ground_force_r_vy", "ground_force_l_vy"]);
        assert_eq!(
            vertical_force_column(&rajagopal, Foot::R).unwrap(),
            "ground_force_r_vy"
        );
        assert_eq!(
            vertical_force_column(&rajagopal, Foot::L).unwrap(),
            "ground_force_l_vy"
        );
        let sides = names(&["R_ground_force_vy", "L_ground_force_vy"]);
        assert_eq!(
            vertical_force_column(&sides, Foot::L).unwrap(),
            "L_ground_force_vy"
        );
        let plates = names(&["ground_force_vy", "1_ground_force_vy"]);
        assert_eq!(
            vertical_force_column(&plates, Foot::R).unwrap(),
            "ground_force_vy"
        );
        assert_eq!(
            vertical_force_column(&plates, Foot::L).unwrap(),
            "1_ground_force_vy"
        );
        let err = format!(
            "{:#}",
            vertical_force_column(&names(&["time", "Fz"]), Foot::R).unwrap_err()
        );
        assert!(
            err.contains("looked for ground_force_r_vy") && err.contains("--column"),
            "{err}"
        );
    }
}
