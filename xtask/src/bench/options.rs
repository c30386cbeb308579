//! The command line of `cargo xtask bench`.

use anyhow::{Context, Result, bail};

/// Printed by `cargo xtask bench --help`.
pub const USAGE: &str = "\
usage: cargo xtask bench [options]

Runs the criterion benchmarks of benches/ (release profile) and writes
target/bench/summary.md and summary.json.

options:
  --bench NAME        only this bench file (benches/benches/NAME.rs); repeatable
  --filter REGEX      only the benchmarks whose id matches (criterion's filter)
  --quick             criterion's --quick: fewer samples, for a fast check
  --no-run            do not run: summarise the newest results under target/criterion
  --save NAME         save the summary as baseline NAME (target/bench/baselines/NAME.json;
                      a NAME with '/' or ending in .json is a path, e.g.
                      benches/baselines/xeon-2vcpu.json to commit it)
  --compare BASELINE  compare with a saved baseline (same lookup): ratios in
                      target/bench/compare.md; exit status 1 when a benchmark is slower
                      by more than the threshold and the 95 % intervals do not overlap
  --threshold PCT     the regression threshold of --compare, percent (default 10)
  --peers FILE        pair the figures with the peers' (JSON lines written by
                      scripts/peers/run_all.sh, default target/bench/peers.jsonl):
                      target/bench/peers.md
  --scaling           run benches/benches/scaling.rs only and plot it into
                      docs/figures/scaling-*.svg (target/bench/scaling.md: slopes)
";

/// Parsed options.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Bench files to run (all when empty).
    pub benches: Vec<String>,
    /// Criterion filter.
    pub filter: Option<String>,
    /// Criterion's quick mode.
    pub quick: bool,
    /// Summarise existing results only.
    pub no_run: bool,
    /// Baseline to save.
    pub save: Option<String>,
    /// Baseline to compare with.
    pub compare: Option<String>,
    /// Regression threshold, percent.
    pub threshold: f64,
    /// Peer figures (JSON lines).
    pub peers: Option<String>,
    /// Run and plot the scaling benchmarks.
    pub scaling: bool,
    /// Print the usage.
    pub help: bool,
}

/// Where `scripts/peers/run_all.sh` writes the peers' figures.
pub const DEFAULT_PEERS: &str = "target/bench/peers.jsonl";

impl Options {
    /// Parses the arguments after `bench`.
    pub fn parse(args: &[String]) -> Result<Options> {
        let mut options = Options {
            threshold: 10.0,
            ..Options::default()
        };
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let mut value = |name: &str| {
                it.next()
                    .cloned()
                    .with_context(|| format!("{name} needs a value\n{USAGE}"))
            };
            match arg.as_str() {
                "--bench" => options.benches.push(value("--bench")?),
                "--filter" => options.filter = Some(value("--filter")?),
                "--quick" => options.quick = true,
                "--no-run" => options.no_run = true,
                "--save" => options.save = Some(value("--save")?),
                "--compare" => options.compare = Some(value("--compare")?),
                "--threshold" => {
                    let text = value("--threshold")?;
                    options.threshold = text
                        .parse()
                        .ok()
                        .filter(|t: &f64| t.is_finite() && *t >= 0.0)
                        .with_context(|| {
                            format!("--threshold '{text}': a percentage, 0 or more")
                        })?;
                }
                "--peers" => {
                    // The value is optional: the default file when the next word is an option.
                    options.peers = Some(DEFAULT_PEERS.into());
                }
                "--scaling" => options.scaling = true,
                "--help" | "-h" => options.help = true,
                other if other.starts_with("--peers=") => {
                    options.peers = Some(other["--peers=".len()..].into());
                }
                other => bail!("unknown option '{other}'\n{USAGE}"),
            }
        }
        if options.scaling && !options.benches.is_empty() {
            bail!("--scaling runs benches/benches/scaling.rs only: leave out --bench");
        }
        Ok(options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Options> {
        Options::parse(&args.iter().map(|s| s.to_string()).collect::<Vec<_>>())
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
