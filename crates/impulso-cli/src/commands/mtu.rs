//! `impulso mtu`: musculotendon lengths and moment arms from an OpenSim model and a motion,
//! and `impulso mtu params`: the model's muscle parameters.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_osim::{Model, MotionType, motion::Motion};

/// Compute musculotendon lengths and moment arms from an OpenSim model (.osim) and a motion
/// (an inverse-kinematics .mot/.sto), without OpenSim.
///
/// Writes OpenSim MuscleAnalysis-style files: DIR/<name>_MuscleAnalysis_Length.sto and one
/// DIR/<name>_MuscleAnalysis_MomentArm_<coordinate>.sto per coordinate, one column per muscle,
/// metres; <name> is the motion file's stem. Moment arms are r = -dl/dq, computed exactly (no
/// finite differences), as OpenSim's computeMomentArm.
///
/// Angles of rotational coordinates are converted from degrees when the motion's header says
/// inDegrees=yes; coordinates missing from the motion keep the model's default value, and
/// locked ones are held at it (as OpenSim does); both are reported; coordinates a
/// CoordinateCouplerConstraint drives (Rajagopal's patellae) are computed from the one they
/// follow when missing. Paths over wrap cylinders, spheres, ellipsoids and tori are computed
/// as OpenSim does.
///
/// `impulso mtu params --model MODEL.osim [--json]` lists the muscle parameters instead.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<MtuCommand>,
    #[command(flatten)]
    lengths: LengthArgs,
}

#[derive(Debug, clap::Subcommand)]
enum MtuCommand {
    Params(ParamsArgs),
}

#[derive(Debug, clap::Args)]
struct LengthArgs {
    /// The OpenSim model (.osim, OpenSim 3 or 4 format).
    #[arg(long, required = true)]
    model: Option<PathBuf>,
    /// The motion: coordinates over time (.mot or .sto, e.g. an inverse-kinematics result).
    #[arg(long, required = true)]
    coordinates: Option<PathBuf>,
    /// The folder to write to: new, empty or an earlier output, replaced whole once every
    /// file is written (docs/reliability.md).
    #[arg(short = 'o', long = "output", required = true)]
    output: Option<PathBuf>,
    /// Muscles, comma separated (default: every muscle of the model).
    #[arg(long, value_delimiter = ',')]
    muscles: Vec<String>,
    /// Coordinates to write moment arms about, comma separated (default: every coordinate the
    /// muscles span).
    #[arg(long, value_delimiter = ',')]
    about: Vec<String>,
}

/// List the muscles of an OpenSim model with their parameters: maximum isometric force (N),
/// optimal fibre length (m), tendon slack length (m), pennation angle at optimal fibre length
/// (rad), maximum contraction velocity (optimal fibre lengths/s), path points and wrap objects.
#[derive(Debug, clap::Args)]
struct ParamsArgs {
    /// The OpenSim model (.osim).
    #[arg(long)]
    model: PathBuf,
    /// Muscles, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    muscles: Vec<String>,
    /// Print JSON (an array of objects) instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `impulso mtu` or `impulso mtu params`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Some(MtuCommand::Params(params)) => run_params(params),
        None => run_lengths(args.lengths),
    }
}

fn required<'a>(value: &'a Option<PathBuf>, flag: &str) -> Result<&'a Path> {
    value
        .as_deref()
        .with_context(|| format!("{flag} is required"))
}

fn chosen_muscles<'m>(model: &'m Model, asked: &'m [String]) -> Result<Vec<&'m str>> {
    if !asked.is_empty() {
        for name in asked {
            model.muscle(name)?;
        }
        return Ok(asked.iter().map(String::as_str).collect());
    }
    Ok(model.muscle_names())
}

fn run_lengths(args: LengthArgs) -> Result<()> {
    let model_path = required(&args.model, "--model")?;
    let motion_path = required(&args.coordinates, "--coordinates")?;
    let output = required(&args.output, "--output")?;
    let staged = crate::files::output_folder(output, &[model_path, motion_path])?;
    let mut err = std::io::stderr().lock();
    let model = crate::files::read_osim(model_path)?;
    for note in model.notes() {
        writeln!(err, "note: {}: {note}", model_path.display())?;
    }

    let muscles = chosen_muscles(&model, &args.muscles)?;
    if muscles.is_empty() {
        bail!("{}: no muscle to compute", model_path.display());
    }
    let about: Vec<String> = if args.about.is_empty() {
        let mut spanned = vec![false; model.coordinates().len()];
        for m in &muscles {
            for c in model.spanned_coordinates(m)? {
                spanned[c] = true;
            }
        }
        model
            .coordinates()
            .iter()
            .zip(&spanned)
            .filter(|(_, s)| **s)
            .map(|(c, _)| c.name.clone())
            .collect()
    } else {
        args.about.clone()
    };
    let mut evaluator = model.evaluator(&muscles, &about)?;

    let storage = impulso_io::read_storage(motion_path)?;
    if !storage.in_degrees() {
        // Rotational coordinates beyond 2π rad are degrees the header does not declare.
        impulso_io::trial::check_not_degrees(motion_path, &storage.series, |name| {
            model
                .coordinate_index(name)
                .is_some_and(|i| model.coordinates()[i].motion_type == MotionType::Rotational)
        })?;
    }
    let motion = Motion::from_series(&model, &storage.series, storage.in_degrees())
        .with_context(|| format!("{}", motion_path.display()))?;
    if motion.from_series.is_empty() {
        bail!(
            "{}: no column names a coordinate of {} (columns: {})",
            motion_path.display(),
            model_path.display(),
            storage.series.names().join(", ")
        );
    }
    report_motion(&mut err, &model, &motion, motion_path)?;

    let bar = crate::files::progress_bar(
        motion.len() as u64,
        "{msg} [{bar:30}] {pos}/{len} frames",
        "MTU kinematics",
    );
    let series = evaluator
        .evaluate_motion(&motion, |done| {
            if done % 256 == 0 {
                bar.set_position(done as u64);
            }
        })
        .with_context(|| format!("{}", motion_path.display()))?;
    bar.finish_and_clear();

    let stem = motion_path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("motion");
    let moment_arms = series
        .coordinates
        .iter()
        .enumerate()
        .map(|(c, coordinate)| Ok((coordinate.clone(), series.moment_arm_series(c)?)))
        .collect::<Result<Vec<_>>>()?;
    let written =
        super::muscle_analysis::write(staged.path(), stem, series.length_series()?, moment_arms)
            .with_context(|| crate::files::unkept(&staged))?;
    staged.commit()?;
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} muscles x {} frames; moment arms about {} coordinate(s); wrote {} files to {}",
        model_path.display(),
        series.muscles.len(),
        series.time.len(),
        series.coordinates.len(),
        written.len(),
        output.display()
    )?;
    for name in written {
        writeln!(out, "  {name}")?;
    }
    Ok(())
}

fn report_motion(
    err: &mut impl std::io::Write,
    model: &Model,
    motion: &Motion,
    path: &Path,
) -> Result<()> {
    let list = |what: &str, names: &[String]| {
        (!names.is_empty()).then(|| format!("{what}: {}", names.join(", ")))
    };
    let defaulted: Vec<String> = motion
        .defaulted
        .iter()
        .map(|name| {
            let value = model
                .coordinate_index(name)
                .map_or(0.0, |i| model.coordinates()[i].default_value);
            format!("{name} = {value}")
        })
        .collect();
    let converted = motion.converted.len();
    let notes = [
        (converted > 0).then(|| {
            format!("{converted} rotational coordinate(s) converted from degrees (inDegrees=yes)")
        }),
        list(
            &format!(
                "{} coordinate(s) are not in the file and keep the model's default value",
                defaulted.len()
            ),
            &defaulted,
        ),
        list(
            "coordinate(s) not in the file, computed from the coordinate their CoordinateCouplerConstraint follows",
            &motion.coupled,
        ),
        list(
            "locked coordinate(s) held at their default value, as OpenSim does",
            &motion.held_locked,
        ),
    ];
    let clamped = motion.clamped.iter().map(|(name, frames)| {
        format!(
            "clamped coordinate {name} was outside its range in {frames} frame(s) and was clamped"
        )
    });
    let unused = list(
        "column(s) that are not coordinates of the model are ignored",
        &motion.unused,
    );
    let file = path.display();
    for note in notes.into_iter().flatten().chain(clamped).chain(unused) {
        writeln!(err, "note: {file}: {note}")?;
    }
    Ok(())
}

/// One row of `impulso mtu params --json`.
#[derive(serde::Serialize)]
struct ParamsRow<'a> {
    name: &'a str,
    class: &'a str,
    #[serde(flatten)]
    parameters: &'a impulso_osim::MuscleParameters,
    path_points: usize,
    wrap_objects: &'a [String],
}

fn run_params(args: ParamsArgs) -> Result<()> {
    let model = crate::files::read_osim(&args.model)?;
    let names = chosen_muscles(&model, &args.muscles)?;
    let muscles = names
        .iter()
        .map(|n| model.muscle(n))
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = std::io::stdout().lock();
    if args.json {
        let rows: Vec<ParamsRow<'_>> = muscles
            .iter()
            .map(|m| ParamsRow {
                name: &m.name,
                class: &m.class,
                parameters: &m.parameters,
                path_points: m.path_points.len(),
                wrap_objects: &m.wrap_objects,
            })
            .collect();
        serde_json::to_writer_pretty(&mut out, &rows)?;
        writeln!(out)?;
        return Ok(());
    }
    writeln!(
        out,
        "# {} muscles of {} ({})",
        muscles.len(),
        model.name(),
        args.model.display()
    )?;
    writeln!(
        out,
        "muscle\tclass\tmax_isometric_force_N\toptimal_fiber_length_m\ttendon_slack_length_m\t\
         pennation_angle_at_optimal_rad\tmax_contraction_velocity_lopt_per_s\tpath_points\twrap_objects"
    )?;
    for m in muscles {
        let p = &m.parameters;
        writeln!(
            out,
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            m.name,
            m.class,
            p.max_isometric_force(),
            p.optimal_fiber_length(),
            p.tendon_slack_length(),
            p.pennation_angle_at_optimal(),
            p.max_contraction_velocity(),
            m.path_points.len(),
            if m.wrap_objects.is_empty() {
                "-".to_string()
            } else {
                m.wrap_objects.join(",")
            }
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::fixtures;

    fn parse(args: &[&str]) -> Result<Args, clap::Error> {
        match crate::test_support::parse(args)? {
            crate::Command::Mtu(args) => Ok(args),
            other => panic!("not an `impulso mtu` command: {other:?}"),
        }
    }

    #[test]
    fn the_clap_structure_reads_like_the_issue() {
        let args = parse(&[
            "mtu",
            "--model",
            "m.osim",
            "--coordinates",
            "ik.mot",
            "-o",
            "out",
            "--muscles",
            "a,b",
        ])
        .unwrap();
        assert!(args.command.is_none());
        assert_eq!(args.lengths.muscles, vec!["a", "b"]);
        let args = parse(&["mtu", "params", "--model", "m.osim", "--json"]).unwrap();
        assert!(matches!(
            args.command,
            Some(MtuCommand::Params(ParamsArgs { json: true, .. }))
        ));
        assert!(parse(&["mtu", "--model", "m.osim"]).is_err());
        assert!(parse(&["mtu", "params"]).is_err());
    }

    #[test]
    fn writes_muscle_analysis_files_that_match_the_library() {
        let dir = tempfile::tempdir().unwrap();
        let model = fixtures().join("models/gait2392_thelen2003muscle.osim");
        let ik = fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto");
        let out = dir.path().join("mtu");
        let args = parse(&[
            "mtu",
            "--model",
            model.to_str().unwrap(),
            "--coordinates",
            ik.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--muscles",
            "soleus_r,rect_fem_r",
        ])
        .unwrap();
        run(args).unwrap();
        let lengths = impulso_io::read_storage(out.join("ik_MuscleAnalysis_Length.sto")).unwrap();
        assert_eq!(lengths.series.names(), &["soleus_r", "rect_fem_r"]);
        assert_eq!(lengths.series.len(), 6097);
        // rect_fem_r spans the hip (3) and the knee; soleus_r the ankle and subtalar joints.
        for coordinate in [
            "hip_flexion_r",
            "hip_adduction_r",
            "hip_rotation_r",
            "knee_angle_r",
            "ankle_angle_r",
            "subtalar_angle_r",
        ] {
            let file = out.join(format!("ik_MuscleAnalysis_MomentArm_{coordinate}.sto"));
            let arms = impulso_io::read_storage(&file).unwrap();
            assert_eq!(arms.series.len(), 6097, "{coordinate}");
        }
        assert!(
            !out.join("ik_MuscleAnalysis_MomentArm_mtp_angle_r.sto")
                .exists()
        );
        // Against the library on the first frame (the file round-trips numbers exactly).
        let model = Model::from_file(&model).unwrap();
        let storage = impulso_io::read_storage(&ik).unwrap();
        let motion = Motion::from_series(&model, &storage.series, true).unwrap();
        let mut evaluator = model
            .evaluator(&["soleus_r", "rect_fem_r"], &["knee_angle_r"])
            .unwrap();
        let frame = evaluator.evaluate(motion.pose(0)).unwrap();
        assert_eq!(
            lengths.series.column("soleus_r").unwrap()[0],
            frame.length(0)
        );
        let knee =
            impulso_io::read_storage(out.join("ik_MuscleAnalysis_MomentArm_knee_angle_r.sto"))
                .unwrap();
        assert_eq!(
            knee.series.column("rect_fem_r").unwrap()[0],
            frame.moment_arm(1, 0)
        );
        assert_eq!(knee.series.column("soleus_r").unwrap()[0], 0.0);
    }

    #[test]
    fn wrapped_paths_are_computed_over_cylinders_and_tori() {
        let dir = tempfile::tempdir().unwrap();
        let cylinder = fixtures().join("osim/joints_and_functions.osim");
        // The same model with its wrap cylinder made a torus.
        let text = std::fs::read_to_string(&cylinder).unwrap();
        let start = text.find("<WrapCylinder name=\"calf\">").unwrap();
        let end = text.find("</WrapCylinder>").unwrap() + "</WrapCylinder>".len();
        let torus = dir.path().join("torus.osim");
        std::fs::write(
            &torus,
            format!(
                "{}<WrapTorus name=\"calf\"><inner_radius>0.01</inner_radius><outer_radius>0.05</outer_radius></WrapTorus>{}",
                &text[..start],
                &text[end..]
            ),
        )
        .unwrap();
        let motion = dir.path().join("trial.mot");
        std::fs::write(&motion, "trial\nversion=1\ninDegrees=yes\nendheader\ntime\tknee\tslide\n0\t-30\t0.01\n0.01\t-35\t0.02\n").unwrap();
        let out = dir.path().join("out");
        let run_with = |model: &Path, muscles: Option<&str>| {
            let mut argv = vec![
                "mtu".to_string(),
                "--model".into(),
                model.to_str().unwrap().into(),
                "--coordinates".into(),
                motion.to_str().unwrap().into(),
                "-o".into(),
                out.to_str().unwrap().into(),
            ];
            if let Some(m) = muscles {
                argv.extend(["--muscles".into(), m.into()]);
            }
            let argv: Vec<&str> = argv.iter().map(String::as_str).collect();
            run(parse(&argv).unwrap())
        };
        let names = || {
            impulso_io::read_storage(out.join("trial_MuscleAnalysis_Length.sto"))
                .unwrap()
                .series
                .names()
                .to_vec()
        };
        let every = [
            "hip_knee",
            "ankle_toe",
            "arm_chain",
            "planar",
            "to_block",
            "wrapped",
        ];
        run_with(&cylinder, None).unwrap();
        assert_eq!(names(), every);
        // 'slide' is translational: kept in metres although the file says inDegrees=yes.
        let slide =
            impulso_io::read_storage(out.join("trial_MuscleAnalysis_MomentArm_slide.sto")).unwrap();
        assert!(slide.series.column("ankle_toe").unwrap()[0] != 0.0);
        run_with(&torus, None).unwrap();
        assert_eq!(names(), every);
        run_with(&torus, Some("wrapped")).unwrap();
        assert_eq!(names(), ["wrapped"]);
    }

    #[test]
    fn unknown_muscles_and_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let model = fixtures().join("models/gait2392_thelen2003muscle.osim");
        let ik = fixtures().join("ceinmsrt-lowerlimb/walk36/ik.sto");
        let args = parse(&[
            "mtu",
            "--model",
            model.to_str().unwrap(),
            "--coordinates",
            ik.to_str().unwrap(),
            "-o",
            dir.path().to_str().unwrap(),
            "--muscles",
            "soleus",
        ])
        .unwrap();
        let err = format!("{:#}", run(args).unwrap_err());
        assert!(err.contains("no muscle named 'soleus'"), "{err}");
        let args = parse(&["mtu", "params", "--model", "/nonexistent.osim"]).unwrap();
        assert!(run(args).is_err());
    }
}
