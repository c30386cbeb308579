//! `cargo xtask bench`: runs the criterion benchmarks of `benches/`, writes a summary table,
//! saves and compares baselines, pairs the figures with the peers' and plots the scaling
//! benchmarks. How to use it: `docs/performance.md`.
//!
//! * Running: `cargo bench -p impulso-benches [--bench B]… -- [FILTER] --noplot [--quick]`;
//!   then every `target/criterion/**/new/{benchmark,estimates}.json` written by that run
//!   (newer than its start) is read: criterion's own output files, so nothing depends on its
//!   console format.
//! * Summary: `target/bench/summary.md` and `summary.json` (median with its 95 % interval,
//!   time per element and throughput where the benchmark declares one, the machine and its
//!   load).
//! * Baselines: `--save NAME` copies the summary JSON to `target/bench/baselines/NAME.json`
//!   (a NAME with a `/` or ending in `.json` is a path, e.g. a committed
//!   `benches/baselines/<machine>.json`); `--compare BASELINE` (same lookup) writes
//!   `target/bench/compare.md` and fails when a benchmark regressed beyond `--threshold`
//!   (percent, default 10) with non-overlapping confidence intervals.
//! * `--peers FILE` adds the ratios to the peer figures `scripts/peers/run_all.sh` measured
//!   (`target/bench/peers.md`); `--scaling` runs `benches/benches/scaling.rs` and plots it
//!   into `docs/figures/` (`target/bench/scaling.md` has the fitted slopes).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

mod baseline;
mod options;
mod peers;
mod plot;
mod records;
mod report;
mod runner;
mod scaling;

pub use options::Options;

/// Entry point of `cargo xtask bench`.
pub fn run(options: Options) -> Result<()> {
    let root = workspace_root()?;
    let out = root.join("target/bench");
    let mut options = options;
    if options.scaling {
        options.benches = vec!["scaling".into()];
    }
    let summary = if options.no_run {
        runner::collect(&root, None)?
    } else {
        runner::run(&root, &options)?
    };
    if summary.records.is_empty() {
        bail!(
            "no criterion results found under {} (nothing matched the filter?)",
            root.join("target/criterion").display()
        );
    }
    let summary_md = out.join("summary.md");
    write(&summary_md, report::summary_markdown(&summary).as_bytes())?;
    write(&out.join("summary.json"), &summary.to_json()?)?;
    println!(
        "{} benchmarks: {}",
        summary.records.len(),
        summary_md.display()
    );
    if let Some(name) = &options.save {
        let path = baseline::path(&root, name);
        write(&path, &summary.to_json()?)?;
        println!("baseline saved: {}", path.display());
    }
    if let Some(file) = &options.peers {
        let peers_file = root.join(file);
        let peers = peers::read(&peers_file)?;
        let note = peers::machine_note(&peers_file);
        let table = peers::table(&summary, &peers, note.as_deref());
        let path = out.join("peers.md");
        write(&path, table.as_bytes())?;
        println!("ratios to the peers: {}", path.display());
    }
    if options.scaling {
        let peers = match &options.peers {
            Some(file) => peers::read(&root.join(file))?,
            None => Vec::new(),
        };
        let text = scaling::write(&root, &summary, &peers)?;
        write(&out.join("scaling.md"), text.as_bytes())?;
        println!("scaling: {}", out.join("scaling.md").display());
    }
    if let Some(name) = &options.compare {
        let base = baseline::load(&baseline::path(&root, name))?;
        let comparison = baseline::compare(&base, &summary, options.threshold);
        let path = out.join("compare.md");
        write(&path, comparison.markdown().as_bytes())?;
        print!("{}", comparison.markdown());
        comparison.check(name, &path)?;
    }
    Ok(())
}

/// The workspace root: the parent of this crate's manifest directory.
fn workspace_root() -> Result<PathBuf> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .map(Path::to_path_buf)
        .context("xtask lives inside the workspace")
}

/// Writes atomically, creating the folder.
fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    impulso_io::atomic_write(path, bytes).with_context(|| format!("writing {}", path.display()))
}
