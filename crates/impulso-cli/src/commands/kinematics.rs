//! `impulso kinematics`: multidimensional B-spline musculotendon kinematics (fit, eval,
//! import-ceinms-rt).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_io::output::OutputFormat;
use impulso_kinematics::{
    Axis, EndCondition, GridOptions, MtuKinematics, NamedSpline, ScatteredOptions, TrialSamples,
    evaluate_trial, fit_scattered, parse_ceinms_rt,
};
use impulso_model::{FitMuscles, OsimGrid, SplineSplits, fit_muscles, split_notes};
use impulso_osim::MotionType;

/// Musculotendon lengths and moment arms as multidimensional cubic B-splines of the joint
/// angles (Sartori et al. 2012): fit them once per subject, then evaluate any trial in
/// microseconds per frame.
///
/// * `fit --model MODEL.osim -o kinematics.json`: from the exact path computation of the model,
///   on a grid over the DOFs each muscle spans;
/// * `fit --muscle-analysis X_MuscleAnalysis_Length.sto --coordinates IK.mot -o kinematics.json`:
///   from OpenSim MuscleAnalysis results of a trial (for models whose paths Impulso cannot
///   compute: joints or path types it does not read);
/// * `eval kinematics.json --coordinates IK.mot -o DIR`: MuscleAnalysis-style files, as
///   `impulso mtu` writes them;
/// * `import-ceinms-rt SplineCoeff/ -o kinematics.json`: CEINMS-RT coefficient files.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: KinematicsCommand,
}

#[derive(Debug, clap::Subcommand)]
enum KinematicsCommand {
    Fit(FitArgs),
    Eval(EvalArgs),
    ImportCeinmsRt(ImportArgs),
}

/// Fit one spline per muscle over the DOFs it spans.
///
/// From a model (--model): each muscle's length is computed exactly (impulso-osim) at every
/// node of a grid over its spanned coordinates, the others at their default values, and the
/// spline interpolates them (not-a-knot end conditions unless --end ceinms-rt). The grid spans
/// each coordinate's range in the model unless --range gives another (degrees for rotations;
/// a tighter box spends the nodes where the motion is: docs/kinematics.md gives one for gait),
/// with --intervals per coordinate (--dof-intervals for one), multiplied by --refine for
/// splines of 1, 2, 3, 4 coordinates. Splines are split where a path switches: at the ranges of
/// conditional path points and at the kinks a scan of each coordinate finds (--no-kink-scan to
/// skip the scan).
///
/// From MuscleAnalysis results (--muscle-analysis with --coordinates): penalised least squares
/// on the lengths and moment arms of the trial, over the box the trial covers; sound for poses
/// like those of the trial only (docs/kinematics.md).
/// Spline end conditions named on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum EndChoice {
    /// Not-a-knot: the third derivative continuous at the second and next-to-last knots.
    NotAKnot,
    /// As CEINMS-RT fits its splines.
    CeinmsRt,
}

impl From<EndChoice> for EndCondition {
    fn from(choice: EndChoice) -> Self {
        match choice {
            EndChoice::NotAKnot => EndCondition::NotAKnot,
            EndChoice::CeinmsRt => EndCondition::CeinmsRt,
        }
    }
}

#[derive(Debug, clap::Args)]
struct FitArgs {
    /// The OpenSim model (.osim) to sample.
    #[arg(
        long,
        conflicts_with = "muscle_analysis",
        required_unless_present = "muscle_analysis"
    )]
    model: Option<PathBuf>,
    /// An OpenSim MuscleAnalysis lengths file (<name>_MuscleAnalysis_Length.sto, with its
    /// _MomentArm_<coordinate>.sto files beside it; or CEINMS's lmt.sto with ma_<coordinate>.sto).
    #[arg(long, requires = "coordinates")]
    muscle_analysis: Option<PathBuf>,
    /// The joint angles of the MuscleAnalysis trial (.mot/.sto).
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// The kinematics file to write (JSON).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Muscles, comma separated (default: every muscle of the model that spans 1 to 4
    /// independent coordinates).
    #[arg(long, value_delimiter = ',')]
    muscles: Vec<String>,
    /// Intervals per coordinate (model fits).
    #[arg(long, default_value_t = 12)]
    intervals: usize,
    /// Intervals of one coordinate, NAME=N (repeatable).
    #[arg(long = "dof-intervals", value_name = "NAME=N")]
    dof_intervals: Vec<String>,
    /// Grid range of one coordinate, NAME=LOW:HIGH in degrees (metres for translations);
    /// repeatable.
    #[arg(long = "range", value_name = "NAME=LOW:HIGH")]
    ranges: Vec<String>,
    /// Factors on the intervals for splines of 1, 2, 3 and 4 coordinates.
    #[arg(long, value_delimiter = ',', default_value = "4,2,2,1")]
    refine: Vec<usize>,
    /// End conditions of the splines.
    #[arg(long, value_enum, default_value = "not-a-knot")]
    end: EndChoice,
    /// Do not scan the coordinates for kinks (conditional point ranges still split splines).
    #[arg(long)]
    no_kink_scan: bool,
    /// Never split splines: one smooth spline per muscle, as CEINMS-RT fits them (a length
    /// jump at a conditional path point is then smoothed over about one interval).
    #[arg(long, conflicts_with = "no_kink_scan")]
    unsplit: bool,
    /// Curvature penalty of MuscleAnalysis fits (rad⁴).
    #[arg(long, default_value_t = ScatteredOptions::default().smoothing)]
    smoothing: f64,
}

/// Evaluate a kinematics file (or a CEINMS-RT SplineCoeff folder) along a motion.
///
/// Writes DIR/<stem>_MuscleAnalysis_Length.sto and DIR/<stem>_MuscleAnalysis_MomentArm_<coordinate>.sto
/// (the layout of `impulso mtu` and OpenSim's MuscleAnalysis), <stem> being the motion file's.
/// Angles beyond a spline's range are clamped to it, and every clamped coordinate is reported.
/// A coordinate the motion lacks is held at the model's default (kept by `fit --model`; 0 for
/// files that keep none), with a note.
#[derive(Debug, clap::Args)]
struct EvalArgs {
    /// The kinematics file (JSON from `fit` or `import-ceinms-rt`), or a SplineCoeff folder.
    kinematics: PathBuf,
    /// The motion (.mot/.sto), e.g. an inverse-kinematics result.
    #[arg(long)]
    coordinates: PathBuf,
    /// The folder to write to: new, empty or an earlier output, replaced whole once every
    /// file is written (docs/reliability.md).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
}

/// Convert CEINMS-RT B-spline coefficient files (every *.bin of a SplineCoeff folder, or the
/// files given) into a kinematics file.
#[derive(Debug, clap::Args)]
struct ImportArgs {
    /// A SplineCoeff folder, or coefficient files.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// The kinematics file to write (JSON).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
}

/// Runs `impulso kinematics`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        KinematicsCommand::Fit(a) => {
            let inputs: Vec<&Path> = [&a.model, &a.muscle_analysis, &a.coordinates]
                .into_iter()
                .filter_map(|p| p.as_deref())
                .collect();
            crate::files::output_file(&a.output, OutputFormat::Json, &inputs)?;
            match (&a.model, &a.muscle_analysis) {
                (Some(model), _) => fit_model(model, &a),
                (None, Some(lengths)) => fit_muscle_analysis(lengths, &a),
                (None, None) => bail!("give --model or --muscle-analysis"),
            }
        }
        KinematicsCommand::Eval(a) => eval(&a),
        KinematicsCommand::ImportCeinmsRt(a) => {
            let inputs: Vec<&Path> = a.inputs.iter().map(PathBuf::as_path).collect();
            crate::files::output_file(&a.output, OutputFormat::Json, &inputs)?;
            let kinematics = import_ceinms_rt(&a.inputs)?;
            save(&kinematics, &a.output)
        }
    }
}

fn save(kinematics: &MtuKinematics, path: &Path) -> Result<()> {
    impulso_io::atomic_write(path, kinematics.to_json()?.as_bytes())?;
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} MTUs over {} DOFs, {} moment arms, {} coefficients ({:.1} MB); {}",
        path.display(),
        kinematics.mtus().len(),
        kinematics.used_dofs().len(),
        kinematics.moment_arm_pairs().len(),
        kinematics.n_coefficients(),
        kinematics.n_coefficients() as f64 * 8e-6,
        kinematics.source()
    )?;
    Ok(())
}

/// A kinematics file (JSON, from `fit` or `import-ceinms-rt`) or a CEINMS-RT SplineCoeff folder.
pub(crate) fn load(path: &Path) -> Result<MtuKinematics> {
    if path.is_dir() {
        return import_ceinms_rt(&[path.to_path_buf()]);
    }
    let text = crate::files::read_text(path)?;
    MtuKinematics::from_json(&text).with_context(|| format!("{}", path.display()))
}

fn import_ceinms_rt(inputs: &[PathBuf]) -> Result<MtuKinematics> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(input)
                .with_context(|| format!("listing {}", input.display()))?
                .map(|e| e.map(|e| e.path()))
                .collect::<std::io::Result<_>>()?;
            found.retain(|p| p.extension().is_some_and(|e| e == "bin"));
            found.sort();
            if found.is_empty() {
                bail!("{}: no *.bin coefficient file", input.display());
            }
            files.extend(found);
        } else {
            files.push(input.clone());
        }
    }
    let mut splines: Vec<NamedSpline> = Vec::new();
    for file in &files {
        let text = crate::files::read_text(file)?;
        splines.extend(parse_ceinms_rt(&text, &file.display().to_string())?.splines);
    }
    let source = format!("CEINMS-RT coefficients ({} files)", files.len());
    Ok(MtuKinematics::from_named(splines, source)?)
}

fn eval(args: &EvalArgs) -> Result<()> {
    let staged = crate::files::output_folder(&args.output, &[&args.kinematics, &args.coordinates])?;
    let kinematics = load(&args.kinematics)?;
    let storage = impulso_io::read_storage(&args.coordinates)?;
    let angles = impulso_io::trial::angles_in_radians(&args.coordinates, storage.series)?;
    let trial = evaluate_trial(&kinematics, &angles)
        .with_context(|| format!("{}", args.coordinates.display()))?;
    let mut err = std::io::stderr().lock();
    if trial.held_without_defaults {
        let names: Vec<&str> = trial.held.iter().map(|(n, _)| n.as_str()).collect();
        writeln!(
            err,
            "note: {}: {} DOF(s) of the splines are not in the file and are held at 0: {} ({} keeps no model defaults: it was written before they were stored, or not fitted from a model; refit it with --model to hold them at the defaults, as impulso mtu does)",
            args.coordinates.display(),
            names.len(),
            names.join(", "),
            args.kinematics.display()
        )?;
    } else if !trial.held.is_empty() {
        let listing: Vec<String> = trial
            .held
            .iter()
            .map(|(name, value)| format!("{name} = {value}"))
            .collect();
        writeln!(
            err,
            "note: {}: {} DOF(s) of the splines are not in the file and are held at the model's default (radians or metres): {}",
            args.coordinates.display(),
            listing.len(),
            listing.join(", ")
        )?;
    }
    for (dof, count) in &trial.clamp_counts {
        if count.total() > 0 {
            writeln!(
                err,
                "warning: {}: {dof} outside the splines' range at {} of {} frames ({} below, {} above): lengths and moment arms there are those at the bound",
                args.coordinates.display(),
                count.total(),
                angles.len(),
                count.below,
                count.above
            )?;
        }
    }
    let stem = args
        .coordinates
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion");
    let n_frames = trial.lengths.len();
    let written =
        super::muscle_analysis::write(staged.path(), stem, trial.lengths, trial.moment_arms)
            .with_context(|| crate::files::unkept(&staged))?;
    staged.commit()?;
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} MTUs x {n_frames} frames; wrote {} files to {}",
        args.kinematics.display(),
        kinematics.mtus().len(),
        written.len(),
        args.output.display()
    )?;
    for name in written {
        writeln!(out, "  {name}")?;
    }
    Ok(())
}

/// `NAME=VALUE` pairs of a repeatable option.
fn pairs<'a>(values: &'a [String], flag: &str) -> Result<Vec<(&'a str, &'a str)>> {
    values
        .iter()
        .map(|v| {
            v.split_once('=')
                .with_context(|| format!("{flag} {v}: expected NAME=VALUE"))
        })
        .collect()
}

fn fit_model(model_path: &Path, args: &FitArgs) -> Result<()> {
    let mut err = std::io::stderr().lock();
    let model = crate::files::read_osim(model_path)?;
    for note in model.notes() {
        writeln!(err, "note: {}: {note}", model_path.display())?;
    }
    let explicit = !args.muscles.is_empty();
    let candidates: Vec<String> = if explicit {
        args.muscles.clone()
    } else {
        model.muscles().iter().map(|m| m.name.clone()).collect()
    };
    let FitMuscles {
        kept: muscles,
        left_out,
    } = fit_muscles(&model, &candidates, &[])?;
    for (name, why) in left_out {
        if explicit {
            bail!("{name} {why}");
        }
        writeln!(err, "warning: {name} {why}, skipped")?;
    }
    if muscles.is_empty() {
        bail!("{}: no muscle to fit", model_path.display());
    }
    let grid = OsimGrid::new(&model, muscles)?;
    let dofs = grid.dofs();
    let ranges = pairs(&args.ranges, "--range")?;
    let intervals = pairs(&args.dof_intervals, "--dof-intervals")?;
    for (name, _) in ranges.iter().chain(&intervals) {
        dofs.require(name)
            .with_context(|| format!("{name} is not a coordinate the muscles span"))?;
    }
    let mut axes = Vec::with_capacity(grid.columns().len());
    for (d, &c) in grid.columns().iter().enumerate() {
        let coordinate = &model.coordinates()[c];
        let matches = |name: &str| dofs.index_of(name) == Some(d);
        let [mut lo, mut hi] = coordinate.range;
        if let Some((_, range)) = ranges.iter().find(|(n, _)| matches(n)) {
            let (a, b) = range
                .split_once(':')
                .with_context(|| format!("--range {range}: expected LOW:HIGH"))?;
            let scale = if coordinate.motion_type == MotionType::Rotational {
                1f64.to_radians()
            } else {
                1.0
            };
            let bound = |v: &str| -> Result<f64> {
                Ok(v.trim()
                    .parse::<f64>()
                    .with_context(|| format!("--range {range}"))?
                    * scale)
            };
            [lo, hi] = [bound(a)?, bound(b)?];
        }
        let n = match intervals.iter().find(|(n, _)| matches(n)) {
            Some((_, v)) => v.parse().with_context(|| format!("--dof-intervals {v}"))?,
            None => args.intervals,
        };
        axes.push(Axis::new(lo, hi, n).with_context(|| format!("grid of {}", coordinate.name))?);
    }
    let splits = if args.unsplit {
        SplineSplits::Unsplit
    } else if args.no_kink_scan {
        SplineSplits::ConditionalPoints
    } else {
        SplineSplits::ConditionalPointsAndKinks
    };
    let refine = args.refine.as_slice().try_into().map_err(|_| {
        let n = args.refine.len();
        anyhow::anyhow!("--refine takes 4 factors (splines of 1, 2, 3, 4 coordinates), got {n}")
    })?;
    let options = GridOptions {
        end: args.end.into(),
        refine,
    };
    let bar = crate::files::progress_bar(0, crate::files::POSES, "sampling the model");
    let kinematics = grid.fit(
        axes,
        splits,
        &options,
        |fit| format!("{fit} (from {})", model_path.display()),
        &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )?;
    bar.finish_and_clear();
    // The defaults of the DOFs: eval holds a DOF missing from a motion there.
    let kinematics = kinematics.with_defaults(grid.reference())?;
    for note in split_notes(&kinematics) {
        writeln!(err, "note: {note}")?;
    }
    save(&kinematics, &args.output)
}

fn fit_muscle_analysis(lengths_path: &Path, args: &FitArgs) -> Result<()> {
    let coordinates = args
        .coordinates
        .as_deref()
        .context("--coordinates is required with --muscle-analysis")?;
    let (mut lengths, arms) = super::muscle_analysis::read(lengths_path)?;
    if !args.muscles.is_empty() {
        lengths = lengths.select(&args.muscles)?;
    }
    let storage = impulso_io::read_storage(coordinates)?;
    let angles = impulso_io::trial::angles_in_radians(coordinates, storage.series)?;
    let samples = TrialSamples::from_series(&lengths, &arms, &angles)
        .with_context(|| format!("{} with {}", lengths_path.display(), coordinates.display()))?;
    let options = ScatteredOptions {
        smoothing: args.smoothing,
        ..ScatteredOptions::default()
    };
    let fit = fit_scattered(&samples, &options)?;
    let mut err = std::io::stderr().lock();
    let worst_of = |rms: fn(&_) -> f64| fit.residuals.iter().map(rms).fold(0.0, f64::max);
    let (worst, worst_arm) = (worst_of(|r| r.length_rms), worst_of(|r| r.moment_arm_rms));
    writeln!(
        err,
        "note: fitted {} frames; worst residual RMS {worst:.2e} m (lengths), {worst_arm:.2e} m (moment arms)",
        samples.n_frames()
    )?;
    save(&fit.kinematics, &args.output)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{exec, fixtures, path};

    fn parse(args: &[&str]) -> Result<Args, clap::Error> {
        match crate::test_support::parse(args)? {
            crate::Command::Kinematics(args) => Ok(args),
            other => panic!("not an `impulso kinematics` command: {other:?}"),
        }
    }

    #[test]
    fn the_clap_structure_reads_like_the_issue() {
        let a = parse(&[
            "kinematics",
            "fit",
            "--model",
            "m.osim",
            "-o",
            "k.json",
            "--intervals",
            "8",
        ])
        .unwrap();
        assert!(matches!(
            a.command,
            KinematicsCommand::Fit(FitArgs { intervals: 8, .. })
        ));
        assert!(parse(&["kinematics", "fit", "-o", "k.json"]).is_err());
        assert!(
            parse(&[
                "kinematics",
                "fit",
                "--muscle-analysis",
                "l.sto",
                "-o",
                "k.json"
            ])
            .is_err()
        );
        assert!(
            parse(&[
                "kinematics",
                "fit",
                "--model",
                "m.osim",
                "--muscle-analysis",
                "l.sto",
                "--coordinates",
                "ik.mot",
                "-o",
                "k.json"
            ])
            .is_err()
        );
        let a = parse(&[
            "kinematics",
            "eval",
            "k.json",
            "--coordinates",
            "ik.mot",
            "-o",
            "out",
        ])
        .unwrap();
        assert!(matches!(a.command, KinematicsCommand::Eval(_)));
        let a = parse(&[
            "kinematics",
            "import-ceinms-rt",
            "SplineCoeff/",
            "-o",
            "k.json",
        ])
        .unwrap();
        assert!(matches!(a.command, KinematicsCommand::ImportCeinmsRt(_)));
    }

    /// The user's path: fit from the model, evaluate along walk36, read the files back and
    /// compare with OpenSim 4.6 on the same angles.
    #[test]
    fn fit_then_eval_matches_opensim_on_walk36() {
        let dir = tempfile::tempdir().unwrap();
        let model = fixtures().join("models/gait2392_thelen2003muscle.osim");
        let ik = fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto");
        let json = dir.path().join("k.json");
        let out = dir.path().join("out");
        let muscles = "soleus_r,med_gas_r,rect_fem_r,vas_lat_r";
        exec(&[
            "kinematics",
            "fit",
            "--model",
            path(&model),
            "-o",
            path(&json),
            "--muscles",
            muscles,
            "--range",
            "hip_flexion_r=-40:130",
            "--range",
            "hip_adduction_r=-50:40",
            "--range",
            "hip_rotation_r=-50:50",
            "--range",
            "ankle_angle_r=-60:50",
            "--range",
            "subtalar_angle_r=-35:35",
            "--dof-intervals",
            "knee_angle_r=18",
        ])
        .unwrap();
        // The file keeps the model's defaults of its DOFs (eval holds missing ones there).
        let fitted = load(&json).unwrap();
        let osim = impulso_osim::Model::from_file(&model).unwrap();
        let defaults: Vec<f64> = fitted
            .dofs()
            .iter()
            .map(|d| osim.coordinates()[osim.require_coordinate(&d.name).unwrap()].default_value)
            .collect();
        assert_eq!(fitted.defaults(), Some(&defaults[..]));
        exec(&[
            "kinematics",
            "eval",
            path(&json),
            "--coordinates",
            path(&ik),
            "-o",
            path(&out),
        ])
        .unwrap();
        let reference = impulso_io::csv::read_table(
            fixtures().join("opensim-reference/mtu_walk36_first10s_gait2392generic.csv"),
        )
        .unwrap();
        let lengths = impulso_io::read_series(out.join("ik_MuscleAnalysis_Length.sto")).unwrap();
        // The order of --muscles.
        assert_eq!(
            lengths.names(),
            &["soleus_r", "med_gas_r", "rect_fem_r", "vas_lat_r"]
        );
        let rms = |a: &[f64], b: &[f64]| {
            (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / b.len() as f64).sqrt()
        };
        for (osim, team) in [
            ("soleus_r", "sol"),
            ("med_gas_r", "gasmed"),
            ("rect_fem_r", "recfem"),
            ("vas_lat_r", "vaslat"),
        ] {
            let expected = reference.column(&format!("L_{team}")).unwrap();
            let got = &lengths.column(osim).unwrap()[..expected.len()];
            assert!(
                rms(got, &expected) < 1e-4,
                "{osim}: {}",
                rms(got, &expected)
            );
        }
        let knee =
            impulso_io::read_series(out.join("ik_MuscleAnalysis_MomentArm_knee_angle_r.sto"))
                .unwrap();
        let expected = reference.column("MA_recfem__knee").unwrap();
        let got = &knee.column("rect_fem_r").unwrap()[..expected.len()];
        assert!(rms(got, &expected) < 5e-4, "{}", rms(got, &expected));
        // Soleus does not cross the knee: exactly zero there, as OpenSim writes it.
        assert!(knee.column("soleus_r").unwrap().iter().all(|&r| r == 0.0));
    }

    #[test]
    fn ceinms_rt_folders_import_and_evaluate() {
        let dir = tempfile::tempdir().unwrap();
        let coefficients = fixtures().join("ceinmsrt-lowerlimb/SplineCoeff");
        let ik = fixtures().join("ceinmsrt-lowerlimb/run81/ik.sto");
        let json = dir.path().join("k.json");
        exec(&[
            "kinematics",
            "import-ceinms-rt",
            path(&coefficients),
            "-o",
            path(&json),
        ])
        .unwrap();
        let from_json = load(&json).unwrap();
        let from_folder = load(&coefficients).unwrap();
        assert_eq!(from_json.mtus().len(), 11);
        assert_eq!(from_json.spline(0), from_folder.spline(0));
        let out = dir.path().join("out");
        exec(&[
            "kinematics",
            "eval",
            path(&coefficients),
            "--coordinates",
            path(&ik),
            "-o",
            path(&out),
        ])
        .unwrap();
        for f in [
            "Length",
            "MomentArm_hip_flexion_r",
            "MomentArm_knee_angle_r",
            "MomentArm_ankle_angle_r",
        ] {
            assert!(
                out.join(format!("ik_MuscleAnalysis_{f}.sto")).exists(),
                "{f}"
            );
        }
        let err = exec(&[
            "kinematics",
            "import-ceinms-rt",
            path(dir.path()),
            "-o",
            path(&json),
        ])
        .unwrap_err();
        assert!(err.to_string().contains("no *.bin"), "{err}");
    }

    #[test]
    fn muscle_analysis_results_fit() {
        let dir = tempfile::tempdir().unwrap();
        let lengths = fixtures().join("kinematics/walk36_MuscleAnalysis_Length.sto");
        let ik = fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto");
        let json = dir.path().join("k.json");
        exec(&[
            "kinematics",
            "fit",
            "--muscle-analysis",
            path(&lengths),
            "--coordinates",
            path(&ik),
            "-o",
            path(&json),
            "--muscles",
            "soleus_r,tib_ant_r",
        ])
        .unwrap();
        let k = load(&json).unwrap();
        assert_eq!(k.mtus().names(), vec!["soleus_r", "tib_ant_r"]);
        assert_eq!(k.moment_arm_pairs().len(), 4);
    }
}
