//! The command line of `cargo xtask bench`.

/// Runs the criterion benchmarks of benches/ (release profile) and writes
/// target/bench/summary.md and summary.json.
#[derive(Debug, Clone, clap::Args)]
pub struct Options {
    /// Only this bench file (benches/benches/NAME.rs); repeatable.
    #[arg(long = "bench", value_name = "NAME", conflicts_with = "scaling")]
    pub benches: Vec<String>,
    /// Only the benchmarks whose id matches (criterion's filter).
    #[arg(long, value_name = "REGEX")]
    pub filter: Option<String>,
    /// Criterion's --quick: fewer samples, for a fast check.
    #[arg(long)]
    pub quick: bool,
    /// Do not run: summarise the newest results under target/criterion.
    #[arg(long)]
    pub no_run: bool,
    /// Save the summary as baseline NAME (target/bench/baselines/NAME.json; a NAME with '/'
    /// or ending in .json is a path, e.g. benches/baselines/xeon-2vcpu.json to commit it).
    #[arg(long, value_name = "NAME")]
    pub save: Option<String>,
    /// Compare with a saved baseline (same lookup): ratios in target/bench/compare.md; exit
    /// status 1 when a benchmark is slower by more than the threshold and the 95 % intervals
    /// do not overlap.
    #[arg(long, value_name = "BASELINE")]
    pub compare: Option<String>,
    /// The regression threshold of --compare, percent.
    #[arg(long, value_name = "PCT", default_value_t = 10.0, value_parser = percentage)]
    pub threshold: f64,
    /// Pair the figures with the peers' (JSON lines written by scripts/peers/run_all.sh;
    /// --peers alone: target/bench/peers.jsonl): target/bench/peers.md.
    #[arg(long, value_name = "FILE", num_args = 0..=1, require_equals = true,
          default_missing_value = DEFAULT_PEERS)]
    pub peers: Option<String>,
    /// Run benches/benches/scaling.rs only and plot it into docs/figures/scaling-*.svg
    /// (target/bench/scaling.md: slopes).
    #[arg(long)]
    pub scaling: bool,
}

/// Where `scripts/peers/run_all.sh` writes the peers' figures.
pub const DEFAULT_PEERS: &str = "target/bench/peers.jsonl";

fn percentage(text: &str) -> Result<f64, String> {
    text.parse()
        .ok()
        .filter(|t: &f64| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| format!("'{text}': a percentage, 0 or more"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Bench {
        #[command(flatten)]
        options: Options,
    }

    fn parse(args: &[&str]) -> Result<Options, clap::Error> {
        Bench::try_parse_from(std::iter::once("bench").chain(args.iter().copied()))
            .map(|b| b.options)
    }

    #[test]
    fn defaults_and_values() {
        let o = parse(&[]).unwrap();
        assert_eq!(o.threshold, 10.0);
        assert!(o.benches.is_empty() && o.save.is_none() && !o.scaling);
        let o = parse(&[
            "--bench",
            "nmf",
            "--bench",
            "hill",
            "--filter",
            "cpu/",
            "--save",
            "main",
            "--compare",
            "old",
            "--threshold",
            "5",
            "--peers",
        ])
        .unwrap();
        assert_eq!(o.benches, ["nmf", "hill"]);
        assert_eq!(o.filter.as_deref(), Some("cpu/"));
        assert_eq!(o.save.as_deref(), Some("main"));
        assert_eq!(o.compare.as_deref(), Some("old"));
        assert_eq!(o.threshold, 5.0);
        assert_eq!(o.peers.as_deref(), Some(DEFAULT_PEERS));
        let o = parse(&["--peers=x.jsonl"]).unwrap();
        assert_eq!(o.peers.as_deref(), Some("x.jsonl"));
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(parse(&["--threshold", "-1"]).is_err());
        assert!(parse(&["--threshold", "ten"]).is_err());
        assert!(parse(&["--save"]).is_err());
        assert!(parse(&["--frobnicate"]).is_err());
        assert!(parse(&["--scaling", "--bench", "nmf"]).is_err());
    }
}
