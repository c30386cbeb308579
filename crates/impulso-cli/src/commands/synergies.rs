//! `impulso synergies`: muscle synergies (W, H) of envelope files by NMF, written as the
//! synergy output directory of the contracts (weights.csv, activations.sto, segments.csv,
//! vaf.csv, summary.txt).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::{StanceDetector, TimeSeries, Unit};
use impulso_io::output::StagedFolder;
use impulso_io::storage::{Storage, WriteOptions, format_storage};
use impulso_io::{atomic_write, format_number};
use impulso_nmf::segments::{MatrixBuilder, SegmentedMatrix};
use impulso_nmf::weights::{self, Modules};
use impulso_nmf::{
    Factorisation, NmfError, NmfSettings, RankChoice, RankSelection, Solver, Stopping, select_rank,
};

/// Extract muscle synergies from EMG envelopes by non-negative matrix factorisation,
/// V ≈ W·H (Sartori et al. 2013): V holds one row per muscle group (column of the envelope
/// files), W the weights of each synergy in each group, H the synergies' activations.
///
/// Without --grf each file is used whole; with --grf (once per envelope file, in the same
/// order) each file is cut into stances (vertical ground reaction force above 20 N) and each
/// stance is time-normalised to --points samples before concatenation. The VAF curve is
/// computed for k = 1..m; k is either given (-k) or the smallest whose VAF reaches --vaf.
///
/// Writes DIR/weights.csv, activations.sto, segments.csv, vaf.csv and summary.txt.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("rank").required(true).args(["k", "vaf"])))]
pub struct Args {
    /// Envelope files (.sto, .mot or .csv with time first): one column per muscle group,
    /// values >= 0, the same columns in every file.
    #[arg(required = true)]
    envelopes: Vec<PathBuf>,
    /// Number of synergies.
    #[arg(short = 'k', long = "rank")]
    k: Option<usize>,
    /// Choose k as the smallest whose (uncentred) VAF reaches this value, e.g. 0.8.
    #[arg(long)]
    vaf: Option<f64>,
    /// Output directory: new, empty or an earlier output, replaced whole once every file is
    /// written (docs/reliability.md).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Ground reactions of each envelope file (same order), to cut it into stances.
    #[arg(long = "grf")]
    grf: Vec<PathBuf>,
    /// The vertical force column of the --grf files.
    #[arg(long, default_value = "ground_force_vy")]
    vertical_force: String,
    /// Samples per time-normalised stance (0–100 %).
    #[arg(long, default_value_t = 101)]
    points: usize,
    /// Starts per k: NNDSVDa, then random ones; the best is kept.
    #[arg(long, default_value_t = 4)]
    starts: usize,
    /// Seed of the random starts.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Update rule: hals (coordinate descent, fast) or mu (multiplicative, reference).
    #[arg(long, value_enum, default_value_t = SolverArg::Hals)]
    solver: SolverArg,
    /// Stop when the loss falls by less than this fraction over one iteration.
    #[arg(long, default_value_t = 1e-6)]
    tol: f64,
    /// Most iterations per start.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// A group belongs to a synergy when its normalised weight reaches this.
    #[arg(long, default_value_t = weights::CUT_OFF)]
    cut_off: f64,
    /// Set negative envelope samples (the undershoot of zero-phase filters) to zero instead
    /// of refusing the file; how many, and the most negative, go in the summary.
    #[arg(long)]
    clip_negative: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SolverArg {
    Hals,
    Mu,
}

/// Builds V, factorises it for k = 1..m and writes the output directory.
pub fn run(args: Args) -> Result<()> {
    let inputs: Vec<&Path> = args
        .envelopes
        .iter()
        .chain(&args.grf)
        .map(PathBuf::as_path)
        .collect();
    let staged = crate::files::output_folder(&args.output, &inputs)?;
    if !args.grf.is_empty() && args.grf.len() != args.envelopes.len() {
        bail!(
            "--grf was given {} times for {} envelope files: give it once per envelope file, \
             in the same order (or not at all to use whole files)",
            args.grf.len(),
            args.envelopes.len()
        );
    }
    let built = build_matrix(&args).map_err(|e| match e.downcast_ref::<NmfError>() {
        Some(NmfError::Negative { .. }) => e.context(
            "NMF needs non-negative data: fix the envelopes, or pass --clip-negative to set \
             negative samples to zero",
        ),
        _ => e,
    })?;
    let v = &built.matrix;
    eprintln!(
        "V: {} muscle groups × {} samples from {} segments",
        v.n_groups(),
        v.n_samples(),
        built.segments.len()
    );
    let template = NmfSettings {
        solver: match args.solver {
            SolverArg::Hals => Solver::Hals,
            SolverArg::Mu => Solver::Multiplicative,
        },
        starts: args.starts,
        seed: args.seed,
        stopping: Stopping::RelativeLoss { tol: args.tol },
        max_iterations: args.max_iter,
        ..NmfSettings::new(1)
    };
    template.check()?;
    let choice = match (args.k, args.vaf) {
        (Some(k), _) => RankChoice::Fixed(k),
        (None, Some(t)) => RankChoice::Threshold(t),
        (None, None) => bail!("give either -k K or --vaf THRESHOLD"),
    };
    let mut selection = select_rank(v, &template, choice, |p| {
        let limit = if p.converged {
            ""
        } else {
            " (iteration limit)"
        };
        eprintln!(
            "k = {:>2}: VAF {:.4} (centred {:.4}), {} iterations{limit}",
            p.rank, p.vaf, p.vaf_centred, p.iterations
        );
    })?;
    match built.stance_points() {
        Some(points) => selection.chosen.order_by_peak_phase(points)?,
        None => selection.chosen.order_by_energy()?,
    }
    let modules = Modules::assign(
        &weights::normalised(&selection.chosen.weights()),
        selection.chosen.groups(),
        args.cut_off,
    )?;
    let f = &selection.chosen;
    write(&staged, "weights.csv", &weights_csv(f))?;
    write(&staged, "activations.sto", &activations_sto(f, &built)?)?;
    write(&staged, "segments.csv", &segments_csv(&built)?)?;
    write(&staged, "vaf.csv", &vaf_csv(&selection))?;
    let summary = summary(&args, &built, &selection, &modules, template.stopping);
    write(&staged, "summary.txt", &summary)?;
    staged.commit()?;
    print!("{summary}");
    Ok(())
}

fn write(staged: &StagedFolder, name: &str, text: &str) -> Result<()> {
    atomic_write(&staged.path().join(name), text.as_bytes())
        .with_context(|| crate::files::unkept(staged))
}

/// The trial name of each file: its stem, or its folder's name when stems repeat (the
/// CEINMS-RT layout has `walk36/emgFilt.sto`, `run81/emgFilt.sto`, …).
fn trial_names(paths: &[PathBuf]) -> Vec<String> {
    let stem = |p: &PathBuf| {
        p.file_stem().map_or_else(
            || p.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        )
    };
    let stems: Vec<String> = paths.iter().map(stem).collect();
    stems
        .iter()
        .zip(paths)
        .map(|(s, p)| {
            let repeated = stems.iter().filter(|t| *t == s).count() > 1;
            let folder = p.canonicalize().ok().and_then(|c| {
                c.parent()
                    .and_then(Path::file_name)
                    .map(|f| f.to_string_lossy().into_owned())
            });
            match (repeated, folder) {
                (true, Some(folder)) => folder,
                _ => s.clone(),
            }
        })
        .collect()
}

fn build_matrix(args: &Args) -> Result<SegmentedMatrix> {
    let mut builder = MatrixBuilder::new().clip_negative(args.clip_negative);
    let detector = StanceDetector::default();
    let trials = trial_names(&args.envelopes);
    for (index, (path, trial)) in args.envelopes.iter().zip(&trials).enumerate() {
        let envelopes = impulso_io::read_series(path)?;
        let source = path.display().to_string();
        match args.grf.get(index) {
            None => builder.add_whole(&source, trial, &envelopes)?,
            Some(grf_path) => {
                let grf = impulso_io::read_series(grf_path)?;
                let force = grf
                    .column(&args.vertical_force)
                    .with_context(|| grf_path.display().to_string())?;
                let stances = detector
                    .detect(grf.time(), force)
                    .with_context(|| grf_path.display().to_string())?;
                if stances.is_empty() {
                    bail!(
                        "{}: no complete stance (vertical force '{}' above {} N)",
                        grf_path.display(),
                        args.vertical_force,
                        detector.threshold
                    );
                }
                let n = builder.add_stances(&source, trial, &envelopes, &stances, args.points)?;
                eprintln!("{source}: {n} stances");
            }
        }
    }
    Ok(builder.build()?)
}

fn weights_csv(f: &Factorisation) -> String {
    let k = f.rank();
    let mut out = String::from("group");
    for j in 1..=k {
        let _ = write!(out, ",factor{j}");
    }
    for j in 1..=k {
        let _ = write!(out, ",factor{j}_normalised");
    }
    out.push('\n');
    let raw = f.weights();
    let bar = weights::normalised(&raw);
    for ((group, w), b) in f.groups().iter().zip(&raw).zip(&bar) {
        out.push_str(&csv_field(group));
        for x in w.iter().chain(b) {
            out.push(',');
            out.push_str(&format_number(*x));
        }
        out.push('\n');
    }
    out
}

fn activations_sto(f: &Factorisation, built: &SegmentedMatrix) -> Result<String> {
    let names: Vec<String> = (1..=f.rank()).map(|j| format!("factor{j}")).collect();
    let columns: Vec<Vec<f64>> = (0..f.rank()).map(|j| f.activation(j)).collect();
    let (time, note) = match &built.time {
        Some(time) => (time.clone(), None),
        None => (
            (0..f.n_samples()).map(|i| i as f64).collect(),
            Some(
                "time is the running sample index (0, 1, 2, ...) of the concatenated segments, \
                 not seconds: see segments.csv",
            ),
        ),
    };
    let series = TimeSeries::new(time, names, columns)?.with_units(Unit::Dimensionless);
    let mut storage = Storage::new("Synergy activations (rows of H, unit norm)", series);
    if let Some(note) = note {
        storage.header.extra.push(note.to_string());
    }
    Ok(format_storage(&storage, &WriteOptions::default()))
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn segments_csv(built: &SegmentedMatrix) -> Result<String> {
    let mut out =
        String::from("segment,source,trial,start_s,end_s,first_sample,n_samples,normalised\n");
    for (i, s) in built.segments.iter().enumerate() {
        writeln!(
            out,
            "{i},{},{},{},{},{},{},{}",
            csv_field(&s.source),
            csv_field(&s.trial),
            format_number(s.start_s),
            format_number(s.end_s),
            s.first_sample,
            s.n_samples,
            s.normalised
        )?;
    }
    Ok(out)
}

fn vaf_csv(selection: &RankSelection) -> String {
    let mut out = String::from("k,vaf_uncentred,vaf_centred\n");
    for p in &selection.curve {
        let _ = writeln!(
            out,
            "{},{},{}",
            p.rank,
            format_number(p.vaf),
            format_number(p.vaf_centred)
        );
    }
    out
}

fn table(out: &mut String, title: &str, groups: &[String], rows: &[Vec<f64>]) {
    let k = rows.first().map_or(0, Vec::len);
    let width = groups.iter().map(String::len).max().unwrap_or(5).max(5);
    let _ = writeln!(out, "\n{title}");
    let _ = write!(out, "  {:<width$}", "group");
    for j in 1..=k {
        let _ = write!(out, " {:>6}", format!("XP{j}"));
    }
    out.push('\n');
    for (g, row) in groups.iter().zip(rows) {
        let _ = write!(out, "  {g:<width$}");
        for x in row {
            let _ = write!(out, " {x:>6.2}");
        }
        out.push('\n');
    }
}

fn summary(
    args: &Args,
    built: &SegmentedMatrix,
    selection: &RankSelection,
    modules: &Modules,
    stopping: Stopping,
) -> String {
    let f = &selection.chosen;
    let v = &built.matrix;
    let mut out = String::new();
    let _ = writeln!(out, "Muscle synergies by NMF (impulso synergies)");
    let _ = writeln!(
        out,
        "V: {} muscle groups x {} samples: {}",
        v.n_groups(),
        v.n_samples(),
        match built.stance_points() {
            Some(p) => format!(
                "{} stances time-normalised to {p} points",
                built.segments.len()
            ),
            None => format!("{} whole file(s)", built.segments.len()),
        }
    );
    for path in &args.envelopes {
        let n = built
            .segments
            .iter()
            .filter(|s| s.source == path.display().to_string())
            .count();
        let _ = writeln!(out, "  {} ({n} segments)", path.display());
    }
    if built.clipped > 0 {
        let _ = writeln!(
            out,
            "  {} negative input samples (down to {}) were set to 0 (--clip-negative)",
            built.clipped,
            format_number(built.most_negative)
        );
    }
    if built.clamped > 0 {
        let _ = writeln!(
            out,
            "  {} values of the time-normalised stances dipped below 0 (cubic-spline overshoot) \
             and were set to 0",
            built.clamped
        );
    }
    let _ = writeln!(
        out,
        "Solver: {:?}, {} starts per k (seed {}), stop at relative loss change < {}, at most {} \
         iterations",
        f.init,
        args.starts,
        args.seed,
        stopping.tolerance(),
        args.max_iter
    );
    let _ = writeln!(out, "\nVAF by number of synergies (uncentred, centred)");
    for p in &selection.curve {
        let chosen = if p.rank == f.rank() {
            "  <- chosen"
        } else {
            ""
        };
        let (k, vaf, centred) = (p.rank, p.vaf, p.vaf_centred);
        let _ = writeln!(out, "  k = {k:>2}  {vaf:.4}  {centred:.4}{chosen}");
    }
    let reason = match (args.k, args.vaf) {
        (Some(_), _) => "given with -k".to_string(),
        (None, Some(t)) if selection.threshold_reached => {
            format!("the smallest k with VAF >= {t}")
        }
        (None, Some(t)) => format!("no k reached VAF {t}: the largest k is used"),
        (None, None) => String::new(),
    };
    let _ = writeln!(
        out,
        "\nk = {} ({reason}): VAF {:.4}, centred {:.4}, start {} kept, {} iterations",
        f.rank(),
        f.vaf,
        f.vaf_centred,
        f.start,
        f.iterations
    );
    let labels = weights::factor_labels(&f.weights(), f.groups());
    let phases = built
        .stance_points()
        .and_then(|p| f.peak_phase(p).ok().map(|ph| (p, ph)));
    let _ = writeln!(out, "\nSynergies (dominant groups)");
    for (j, label) in labels.iter().enumerate() {
        let peak = match &phases {
            Some((p, ph)) => format!(
                ", mean-stance peak at {:.0} %",
                100.0 * ph[j] as f64 / (*p - 1) as f64
            ),
            None => String::new(),
        };
        let _ = writeln!(out, "  XP{}: {label}{peak}", j + 1);
    }
    table(
        &mut out,
        "Normalised weights W / max over synergies (per group)",
        f.groups(),
        &weights::normalised(&f.weights()),
    );
    table(
        &mut out,
        "Weights accounting for each synergy's peak (as the paper's Table A1)",
        f.groups(),
        &weights::peak_scaled_weights(f),
    );
    let _ = writeln!(out, "\nModules (normalised weight >= {})", modules.cut_off);
    for line in modules.table().lines() {
        let _ = writeln!(out, "  {line}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn run_with(argv: &[&str]) -> Result<()> {
        let cli = Cli::try_parse_from(std::iter::once("synergies").chain(argv.iter().copied()))?;
        run(cli.args)
    }

    fn write_sto(path: &Path, names: &[&str], rows: usize, f: impl Fn(usize, usize) -> f64) {
        let mut text = format!("envelopes\nendheader\ntime\t{}\n", names.join("\t"));
        for i in 0..rows {
            text.push_str(&format!("{}", i as f64 * 0.01));
            for c in 0..names.len() {
                text.push_str(&format!("\t{}", f(i, c)));
            }
            text.push('\n');
        }
        std::fs::write(path, text).unwrap();
    }

    fn fixture(trial: &str, file: &str) -> String {
        format!(
            "{}/../../fixtures/ceinmsrt-lowerlimb/{trial}/{file}",
            env!("CARGO_MANIFEST_DIR")
        )
    }

    #[test]
    fn whole_file_writes_the_contract_directory() {
        let dir = tempfile::tempdir().unwrap();
        let sto = dir.path().join("a.sto");
        let bump = |i: usize, c: usize| ((i as f64 / 20.0 + c as f64).sin() + 1.0) * 0.5;
        write_sto(&sto, &["x", "y", "z"], 300, bump);
        let out = dir.path().join("out");
        let (sto_arg, out_arg) = (sto.to_str().unwrap(), out.to_str().unwrap());
        run_with(&[sto_arg, "-k", "2", "-o", out_arg, "--starts", "2"]).unwrap();
        let weights = std::fs::read_to_string(out.join("weights.csv")).unwrap();
        assert!(
            weights.starts_with("group,factor1,factor2,factor1_normalised,factor2_normalised\nx,")
        );
        assert_eq!(weights.lines().count(), 4);
        let vaf = std::fs::read_to_string(out.join("vaf.csv")).unwrap();
        assert!(vaf.starts_with("k,vaf_uncentred,vaf_centred\n1,"));
        assert_eq!(vaf.lines().count(), 4);
        let segments = std::fs::read_to_string(out.join("segments.csv")).unwrap();
        let rows: Vec<&str> = segments.lines().collect();
        assert_eq!(
            rows[0],
            "segment,source,trial,start_s,end_s,first_sample,n_samples,normalised"
        );
        assert!(rows[1].ends_with(",a,0,2.99,0,300,false"), "{}", rows[1]);
        let h = impulso_io::read_storage(out.join("activations.sto")).unwrap();
        assert_eq!(h.series.names(), &["factor1", "factor2"]);
        assert_eq!(h.series.time()[299], 2.99, "one whole file: real time");
        let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
        assert!(summary.contains("k = 2 (given with -k)"), "{summary}");
        assert!(summary.contains("Module 1 using XP"), "{summary}");
    }

    #[test]
    fn stances_of_two_trials_are_segments_of_h() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let (e1, e2) = (
            fixture("walk36", "emgFilt.sto"),
            fixture("run81", "emgFilt.sto"),
        );
        let (g1, g2) = (fixture("walk36", "XLD.mot"), fixture("run81", "XLD.mot"));
        let argv = [
            &e1,
            &e2,
            "--grf",
            &g1,
            "--grf",
            &g2,
            "--vaf",
            "0.9",
            "-o",
            out.to_str().unwrap(),
            "--starts",
            "1",
            "--max-iter",
            "50",
            "--clip-negative",
        ];
        run_with(&argv).unwrap();
        let table = impulso_io::csv::read_table(out.join("segments.csv")).unwrap();
        assert_eq!(table.len(), 49 + 76);
        assert_eq!(table.text_column("trial").unwrap()[0], "walk36");
        assert_eq!(table.text_column("trial").unwrap()[60], "run81");
        assert!(
            table
                .text_column("normalised")
                .unwrap()
                .iter()
                .all(|s| *s == "true")
        );
        assert_eq!(table.column("first_sample").unwrap()[1], 101.0);
        let h = impulso_io::read_storage(out.join("activations.sto")).unwrap();
        assert_eq!(h.series.len(), 125 * 101);
        assert!(
            h.header
                .extra
                .iter()
                .any(|l| l.contains("running sample index"))
        );
        let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
        assert!(
            summary.contains("the smallest k with VAF >= 0.9"),
            "{summary}"
        );
        assert!(summary.contains("set to 0 (--clip-negative)"), "{summary}");
    }

    #[test]
    fn bad_inputs_are_explained() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b, c) = (
            dir.path().join("a.sto"),
            dir.path().join("b.sto"),
            dir.path().join("c.sto"),
        );
        write_sto(&a, &["x", "y"], 50, |i, _| i as f64 / 50.0);
        write_sto(&b, &["x", "w"], 50, |i, _| i as f64 / 50.0);
        write_sto(&c, &["x", "y"], 50, |i, col| {
            if i == 7 && col == 1 { -0.25 } else { 0.5 }
        });
        let out = dir.path().join("out");
        let (a, b, c, out) = (
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            c.to_str().unwrap(),
            out.to_str().unwrap(),
        );
        let err = format!("{:#}", run_with(&[a, b, "-k", "1", "-o", out]).unwrap_err());
        assert!(
            err.contains("b.sto has columns [x, w]") && err.contains("[x, y]"),
            "{err}"
        );
        let err = format!("{:#}", run_with(&[c, "-k", "1", "-o", out]).unwrap_err());
        assert!(
            err.contains("c.sto") && err.contains("'y'") && err.contains("data row 8"),
            "{err}"
        );
        assert!(err.contains("--clip-negative"), "{err}");
        let err = format!(
            "{:#}",
            run_with(&[a, c, "--grf", a, "-k", "1", "-o", out]).unwrap_err()
        );
        assert!(err.contains("once per envelope file"), "{err}");
        assert!(
            run_with(&[a, "-o", out]).is_err(),
            "-k or --vaf is required"
        );
        let err = format!("{:#}", run_with(&[a, "-k", "3", "-o", out]).unwrap_err());
        assert!(err.contains("1..=2"), "{err}");
        assert!(!Path::new(out).exists(), "nothing written on error");
    }
}
