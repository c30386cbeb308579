//! `impulso subject`: build a subject file from an OpenSim model, or check one.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use impulso_io::output::OutputFormat;
use impulso_model::{
    ActivationParameters, CurveChoice, GridAxis, OsimSubjectOptions, Subject, SubjectCurves,
    gait_box, subject_from_osim,
};

use super::TendonChoice;

/// The force curves of a subject built from an `.osim`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Curves {
    /// The muscle class's own curves (the default: the curves the model's author chose):
    /// Thelen2003Muscle → thelen2003, Millard2012EquilibriumMuscle → millard2012, from each
    /// muscle's properties; another class is an error naming the MTU and class.
    Model,
    /// CEINMS's default point sets (the paper's curves) for every MTU.
    Ceinms,
    /// OpenSim's Thelen2003 curves (each Thelen2003Muscle's properties, OpenSim's defaults for
    /// other classes).
    Thelen2003,
    /// OpenSim's Millard2012 quintic Bézier curves (each Millard2012EquilibriumMuscle's
    /// properties, OpenSim's defaults for other classes).
    Millard2012,
}

impl From<Curves> for CurveChoice {
    fn from(c: Curves) -> Self {
        match c {
            Curves::Model => CurveChoice::Model,
            Curves::Ceinms => CurveChoice::Ceinms,
            Curves::Thelen2003 => CurveChoice::Thelen2003,
            Curves::Millard2012 => CurveChoice::Millard2012,
        }
    }
}

/// Subject files: the MTUs with their parameters, DOFs, strength groups, the model's settings
/// and the MTU kinematics, as JSON a person can read and edit.
///
/// * `new --model MODEL.osim -o SUBJECT.json`: from an OpenSim model, fitting the kinematics
///   from its exact paths (by default gait2392's 34 right-leg MTUs and 6 DOFs, SPEC §9's
///   strength groups, elastic tendons);
/// * `from-ceinms --subject SUBJECT.xml [--kinematics K.json|SplineCoeff/] -o SUBJECT.json`:
///   from a CEINMS 0.9 or CEINMS-RT subject file (parameters, DOFs, curves, strength groups),
///   with the EMG mapping of its channels;
/// * `check SUBJECT.json`: validate a file and summarise it.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: SubjectCommand,
}

#[derive(Debug, clap::Subcommand)]
enum SubjectCommand {
    New(NewArgs),
    FromCeinms(FromCeinmsArgs),
    Check(CheckArgs),
}

/// Build a subject from an OpenSim model.
///
/// Parameters come from the model's muscles; the DOFs each MTU exerts a moment about from its
/// path; the kinematics are B-splines fitted on a grid from the exact path lengths, split at
/// conditional path points and kinks (the gait box of docs/model.md for gait2392's DOFs, the
/// model's ranges otherwise). Activation starts at CEINMS's uncalibrated values
/// (C1 = C2 = A = -0.5), strength 1, damping 0.1, delay 10 ms. The force curves are the
/// muscle class's own by default (`--curves model`).
#[derive(Debug, clap::Args)]
struct NewArgs {
    /// The OpenSim model (.osim).
    #[arg(long)]
    model: PathBuf,
    /// The DOFs whose moments the model computes, comma separated (default: gait2392's six
    /// right-leg DOFs, or every coordinate the muscles span).
    #[arg(long, value_delimiter = ',')]
    dofs: Vec<String>,
    /// The muscles, comma separated (default: gait2392's 34 right-leg MTUs, or every muscle
    /// that spans one of the DOFs).
    #[arg(long, value_delimiter = ',')]
    muscles: Vec<String>,
    /// The tendon model.
    #[arg(long, value_enum, default_value = "elastic")]
    tendon: TendonChoice,
    /// The force curves. Default `model`: the .osim muscle class's own curves (Thelen2003 for
    /// Thelen2003Muscle, Millard2012 for Millard2012EquilibriumMuscle), from each muscle's
    /// properties, since they are what the model was built and tuned with; `ceinms` gives the
    /// paper's CEINMS curves.
    #[arg(long, value_enum, default_value_t = Curves::Model)]
    curves: Curves,
    /// Every MTU's damping (0 is the paper's Eq. 4; CEINMS uses 0.1).
    #[arg(long, default_value_t = 0.1)]
    damping: f64,
    /// The electromechanical delay, s.
    #[arg(long, default_value_t = 0.01)]
    delay: f64,
    /// A name for the subject (default: the model's).
    #[arg(long)]
    name: Option<String>,
    /// Do not scan the coordinates for kinks (conditional path points still split splines).
    #[arg(long)]
    no_kink_scan: bool,
    /// Grid intervals of every DOF (default: 12, the knee 18): fewer make a smaller file and
    /// a less accurate spline.
    #[arg(long)]
    intervals: Option<usize>,
    /// Interval factors for splines of 1, 2, 3 and 4 DOFs.
    #[arg(long, value_delimiter = ',', default_value = "4,2,2,1")]
    refine: Vec<usize>,
    /// The subject file to write (JSON).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
}

/// Build a subject from a CEINMS 0.9 or CEINMS-RT subject file (XML).
///
/// MTU parameters, DOFs, curves and calibrated activation/strength values come from the file;
/// SPEC §9's strength groups of the MTUs present are kept when their members agree; a shape
/// factor above 0 (CEINMS-RT's uncalibrated +0.1) becomes 0, with a note. CEINMS subjects carry
/// no MTU kinematics: give `--kinematics` (a file of `impulso kinematics fit` or
/// `import-ceinms-rt`, or a CEINMS-RT SplineCoeff folder), or run with `impulso run
/// --muscle-analysis`.
#[derive(Debug, clap::Args)]
struct FromCeinmsArgs {
    /// The CEINMS subject file (XML; CEINMS 0.9 `subject` or CEINMS-RT `subject`).
    #[arg(long)]
    subject: PathBuf,
    /// MTU kinematics: a kinematics JSON file or a CEINMS-RT SplineCoeff folder.
    #[arg(long)]
    kinematics: Option<PathBuf>,
    /// The tendon model.
    #[arg(long, value_enum, default_value = "rigid")]
    tendon: TendonChoice,
    /// The electromechanical delay, s (default: the file's `emDelay`; CEINMS-RT files have
    /// none, so 0 unless given).
    #[arg(long)]
    delay: Option<f64>,
    /// Also write the EMG mapping of the file's channels (CEINMS-RT) as JSON, for `impulso
    /// run --emg-mapping`.
    #[arg(long)]
    emg_mapping: Option<PathBuf>,
    /// The subject file to write (JSON).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
}

/// Validate a subject file and print a summary.
#[derive(Debug, clap::Args)]
struct CheckArgs {
    /// The subject file (JSON).
    subject: PathBuf,
}

/// Runs `impulso subject`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        SubjectCommand::New(a) => new(&a),
        SubjectCommand::FromCeinms(a) => from_ceinms(&a),
        SubjectCommand::Check(a) => {
            let subject = super::run::read_subject(&a.subject)?;
            summarise(&subject, &mut std::io::stdout().lock())
        }
    }
}

fn new(args: &NewArgs) -> Result<()> {
    crate::files::output_file(&args.output, OutputFormat::Json, &[&args.model])?;
    let model = crate::files::read_osim(&args.model)?;
    let mut err = std::io::stderr().lock();
    for note in model.notes() {
        writeln!(err, "note: {}: {note}", args.model.display())?;
    }
    let refine: [usize; 4] = args.refine.as_slice().try_into().map_err(|_| {
        anyhow::anyhow!(
            "--refine takes 4 factors (splines of 1, 2, 3, 4 DOFs), got {}",
            args.refine.len()
        )
    })?;
    let grid = match args.intervals {
        None => Vec::new(),
        Some(n) => model
            .coordinates()
            .iter()
            .map(|c| {
                let (lower, upper) =
                    gait_box(c).map_or((c.range[0], c.range[1]), |(lo, hi, _)| (lo, hi));
                GridAxis {
                    dof: c.name.clone(),
                    lower,
                    upper,
                    intervals: n,
                }
            })
            .collect(),
    };
    let options = OsimSubjectOptions {
        grid,
        refine,
        name: args.name.clone(),
        dofs: args.dofs.clone(),
        muscles: args.muscles.clone(),
        kink_scan: !args.no_kink_scan,
        damping: args.damping,
        activation: ActivationParameters::default(),
        tendon: args.tendon.into(),
        electromechanical_delay: args.delay,
        curves: args.curves.into(),
        ..OsimSubjectOptions::default()
    };
    let bar = crate::files::progress_bar(0, crate::files::POSES, "fitting the MTU kinematics");
    let (subject, notes) = subject_from_osim(&model, &options, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })
    .with_context(|| args.model.display().to_string())?;
    bar.finish_and_clear();
    for note in notes {
        writeln!(err, "note: {note}")?;
    }
    impulso_io::atomic_write(&args.output, subject.to_json()?.as_bytes())?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "wrote {}", args.output.display())?;
    summarise(&subject, &mut out)
}

fn from_ceinms(args: &FromCeinmsArgs) -> Result<()> {
    let mut inputs = vec![args.subject.as_path()];
    inputs.extend(args.kinematics.as_deref());
    crate::files::output_file(&args.output, OutputFormat::Json, &inputs)?;
    if let Some(path) = &args.emg_mapping {
        crate::files::output_file(path, OutputFormat::Json, &inputs)?;
    }
    let ceinms = impulso_ceinms::read_subject(&args.subject)?;
    let converted = impulso_ceinms::to_model_subject(&ceinms, args.tendon.into())
        .with_context(|| args.subject.display().to_string())?;
    let mut err = std::io::stderr().lock();
    for note in &converted.notes {
        writeln!(err, "note: {}: {note}", args.subject.display())?;
    }
    let mut subject = converted.subject;
    if let Some(delay) = args.delay {
        subject.electromechanical_delay = delay;
    }
    if let Some(path) = &args.kinematics {
        subject.kinematics = Some(super::kinematics::load(path)?);
    }
    subject.validate().with_context(|| {
        format!(
            "the subject of {} with the kinematics given",
            args.subject.display()
        )
    })?;
    impulso_io::atomic_write(&args.output, subject.to_json()?.as_bytes())?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "wrote {}", args.output.display())?;
    if let Some(path) = &args.emg_mapping {
        let mapping = impulso_ceinms::channel_mapping(&ceinms);
        impulso_io::atomic_write(path, mapping.to_json()?.as_bytes())?;
        writeln!(
            out,
            "wrote {} ({} MTUs driven by EMG)",
            path.display(),
            mapping.mtus.len()
        )?;
    }
    summarise(&subject, &mut out)
}

fn summarise(subject: &Subject, out: &mut impl std::io::Write) -> Result<()> {
    writeln!(
        out,
        "subject '{}': {} MTUs, {} DOFs ({}), {} moment arms; {:?} tendon, delay {} s, γ = {}",
        subject.name,
        subject.mtus.len(),
        subject.dofs.len(),
        subject.dofs.join(", "),
        subject.moment_arm_pairs().len(),
        subject.tendon,
        subject.electromechanical_delay,
        subject.optimal_fiber_length_change
    )?;
    let curves = match &subject.curves {
        SubjectCurves::Points(_) => "point sets (CEINMS's unless edited)".to_string(),
        SubjectCurves::Thelen2003(p) => format!(
            "OpenSim Thelen2003 ({} MTU(s) differ from the shared properties)",
            p.mtus.len()
        ),
        SubjectCurves::Millard2012(p) => format!(
            "OpenSim Millard2012 ({} MTU(s) differ from the shared properties)",
            p.mtus.len()
        ),
    };
    writeln!(out, "curves: {curves}")?;
    match &subject.kinematics {
        Some(k) => writeln!(
            out,
            "kinematics: {} splines over {} DOFs, {} coefficients; {}",
            k.mtus().len(),
            k.used_dofs().len(),
            k.n_coefficients(),
            k.source()
        )?,
        None => writeln!(
            out,
            "kinematics: none (give MTU lengths and moment arms: impulso run --muscle-analysis)"
        )?,
    }
    writeln!(
        out,
        "mtu\tF_max_N\tl_opt_m\tl_ts_m\tpennation_rad\tstrength\tc1\tc2\tA\tgroup\tdofs"
    )?;
    for (m, mtu) in subject.mtus.iter().enumerate() {
        writeln!(
            out,
            "{}\t{}\t{}\t{}\t{:.4}\t{}\t{}\t{}\t{}\t{}\t{}",
            mtu.name,
            mtu.max_isometric_force,
            mtu.optimal_fiber_length,
            mtu.tendon_slack_length,
            mtu.pennation_angle_at_optimal,
            mtu.strength,
            mtu.activation.c1,
            mtu.activation.c2,
            mtu.activation.shape_factor,
            subject
                .strength_group_of(m)
                .map_or("-", |g| g.name.as_str()),
            mtu.dofs.join(",")
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::test_support::{exec, fixtures, path};

    /// A CEINMS-RT subject with its SplineCoeff kinematics and its channel mapping, run on
    /// walk36: the 11 EMG-driven MTUs make an ankle moment that follows inverse dynamics.
    #[test]
    fn from_ceinms_rt_subject_runs_on_walk36() {
        let dir = tempfile::tempdir().unwrap();
        let rt = fixtures().join("ceinmsrt-lowerlimb");
        let subject = dir.path().join("rt.json");
        let mapping = dir.path().join("map.json");
        exec(&[
            "subject",
            "from-ceinms",
            "--subject",
            path(&rt.join("subjectCalibrated.xml")),
            "--kinematics",
            path(&rt.join("SplineCoeff")),
            "--delay",
            "0.1",
            "--emg-mapping",
            path(&mapping),
            "-o",
            path(&subject),
        ])
        .unwrap();
        let s = super::super::run::read_subject(&subject).unwrap();
        assert_eq!((s.mtus.len(), s.dofs.len()), (11, 3));
        assert!(s.kinematics.is_some());
        let map = impulso_model::EmgMapping::from_json(&std::fs::read_to_string(&mapping).unwrap())
            .unwrap();
        assert_eq!(map.mtus.len(), 11);

        let walk = rt.join("walk36");
        let out = dir.path().join("out");
        exec(&[
            "run",
            "--subject",
            path(&subject),
            "--trial",
            path(&walk),
            "--emg",
            path(&walk.join("emgFilt.sto")),
            "--emg-mapping",
            path(&mapping),
            "-o",
            path(&out),
        ])
        .unwrap();
        let torques = impulso_io::read_series(out.join("Torques.sto")).unwrap();
        let id = impulso_io::read_series(walk.join("id.sto")).unwrap();
        let predicted = torques.column("ankle_angle_r").unwrap();
        let measured = id.column("ankle_angle_r_moment").unwrap();
        assert_eq!(predicted.len(), measured.len());
        let r = impulso_core::metrics::pearson(predicted, measured).unwrap();
        assert!(r > 0.6, "ankle moment correlation {r}");

        // Without kinematics the subject is still written, and says what it lacks.
        let bare = dir.path().join("bare.json");
        exec(&[
            "subject",
            "from-ceinms",
            "--subject",
            path(&rt.join("subjectCalibrated.xml")),
            "-o",
            path(&bare),
        ])
        .unwrap();
        assert!(
            super::super::run::read_subject(&bare)
                .unwrap()
                .kinematics
                .is_none()
        );
    }

    /// `--curves`: the scaled Rajagopal subject gets its own Millard2012 curves by default,
    /// CEINMS's points on request; a muscle class without curves is an error naming the MTU
    /// and the class.
    #[test]
    fn curves_default_to_the_muscle_class_and_unknown_classes_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let model = fixtures().join("osim/wrap/subject_scaled_walk.osim");
        let out = dir.path().join("s.json");
        let new = |curves: Option<&str>| {
            let mut args = vec![
                "subject",
                "new",
                "--model",
                path(&model),
                "--dofs",
                "ankle_angle_r",
                "--muscles",
                "soleus_r,tibant_r",
                "-o",
                path(&out),
            ];
            if let Some(c) = curves {
                args.extend(["--curves", c]);
            }
            exec(&args)
        };
        new(None).unwrap();
        let s = super::super::run::read_subject(&out).unwrap();
        assert!(matches!(
            s.curves,
            impulso_model::SubjectCurves::Millard2012(_)
        ));
        new(Some("ceinms")).unwrap();
        let s = super::super::run::read_subject(&out).unwrap();
        assert!(matches!(s.curves, impulso_model::SubjectCurves::Points(_)));
        // tibant_r made a RigidTendonMuscle.
        let text = std::fs::read_to_string(&model).unwrap();
        let open = r#"<Millard2012EquilibriumMuscle name="tibant_r">"#;
        let start = text.find(open).unwrap();
        let close = "</Millard2012EquilibriumMuscle>";
        let end = start + text[start..].find(close).unwrap();
        let edited = format!(
            "{}<RigidTendonMuscle name=\"tibant_r\">{}</RigidTendonMuscle>{}",
            &text[..start],
            &text[start + open.len()..end],
            &text[end + close.len()..]
        );
        let rigid = dir.path().join("rigid.osim");
        std::fs::write(&rigid, edited).unwrap();
        let new_rigid = |curves: &[&str]| {
            let mut args = vec![
                "subject",
                "new",
                "--model",
                path(&rigid),
                "--dofs",
                "ankle_angle_r",
                "--muscles",
                "soleus_r,tibant_r",
                "-o",
            ];
            let x = dir.path().join("x.json");
            args.push(path(&x));
            args.extend(curves);
            exec(&args)
        };
        let e = format!("{:#}", new_rigid(&[]).unwrap_err());
        assert!(
            e.contains("tibant_r") && e.contains("RigidTendonMuscle"),
            "{e}"
        );
        // Given explicitly, the curves need no class of their own.
        new_rigid(&["--curves", "millard2012"]).unwrap();
    }

    /// The user's path: a subject from gait2392, checked, then run EMG-driven and XP-driven
    /// over walk36, the files read back.
    #[test]
    fn new_check_and_run_on_walk36() {
        let dir = tempfile::tempdir().unwrap();
        let subject = dir.path().join("subject.json");
        let model = fixtures().join("models/gait2392_thelen2003muscle.osim");
        exec(&[
            "subject",
            "new",
            "--model",
            path(&model),
            "--tendon",
            "rigid",
            "-o",
            path(&subject),
        ])
        .unwrap();
        exec(&["subject", "check", path(&subject)]).unwrap();
        let s = super::super::run::read_subject(&subject).unwrap();
        assert_eq!(
            (s.mtus.len(), s.dofs.len(), s.strength_groups.len()),
            (34, 6, 11)
        );

        let walk = fixtures().join("ceinmsrt-lowerlimb/walk36");
        let out = dir.path().join("emg");
        exec(&[
            "run",
            "--subject",
            path(&subject),
            "--trial",
            path(&walk),
            "--emg",
            path(&walk.join("emgFilt.sto")),
            "-o",
            path(&out),
        ])
        .unwrap();
        let ik = impulso_io::read_series(walk.join("ik.sto")).unwrap();
        let torques = impulso_io::read_series(out.join("Torques.sto")).unwrap();
        assert_eq!(torques.time(), ik.time());
        assert_eq!(torques.names(), s.dofs);
        for file in [
            "Activations",
            "FiberLengths",
            "MuscleTendonForces",
            "Excitations",
        ] {
            let series = impulso_io::read_series(out.join(format!("{file}.sto"))).unwrap();
            assert_eq!(series.n_columns(), 34, "{file}");
            assert_eq!(series.len(), ik.len(), "{file}");
        }
        // The 9 channels drive the MTUs of their names; the vastus intermedius has none.
        let a = impulso_io::read_series(out.join("Activations.sto")).unwrap();
        assert!(a.column("soleus_r").unwrap().iter().any(|&x| x > 0.05));
        assert!(a.column("vas_int_r").unwrap().iter().all(|&x| x == 0.0));

        // XP-driven with five Gaussians and the paper's Table 1.
        let set = impulso_primitives::PrimitiveSet::new(
            (1..=5)
                .map(|k| {
                    impulso_primitives::Primitive::gaussian(
                        format!("XP{k}"),
                        0.5,
                        10.0 + 20.0 * (k - 1) as f64,
                        8.0,
                        0.0,
                    )
                })
                .collect(),
        )
        .unwrap();
        let xp = dir.path().join("xp.json");
        std::fs::write(&xp, serde_json::to_string(&set).unwrap()).unwrap();
        let out = dir.path().join("xp");
        exec(&[
            "run",
            "--subject",
            path(&subject),
            "--trial",
            path(&walk),
            "--primitives",
            path(&xp),
            "--tendon",
            "elastic",
            "-o",
            path(&out),
        ])
        .unwrap();
        let e = impulso_io::read_series(out.join("Excitations.sto")).unwrap();
        assert!(e.column("tfl_r").unwrap().iter().any(|&x| x > 0.1));
        // An angles file instead of a folder: stances need --grf.
        let ik = walk.join("ik.sto");
        let err = exec(&[
            "run",
            "--subject",
            path(&subject),
            "--trial",
            path(&ik),
            "--primitives",
            path(&xp),
            "-o",
            path(&out),
        ])
        .unwrap_err();
        assert!(format!("{err:#}").contains("no stance"), "{err:#}");
        exec(&[
            "run",
            "--subject",
            path(&subject),
            "--trial",
            path(&ik),
            "--grf",
            path(&walk.join("XLD.mot")),
            "--id",
            path(&walk.join("id.sto")),
            "--primitives",
            path(&xp),
            "--outside-stance",
            "zero",
            "-o",
            path(&out),
        ])
        .unwrap();

        // A broken file is refused with the MTU and the field named.
        let text = std::fs::read_to_string(&subject).unwrap().replacen(
            "\"tendon_slack_length\": ",
            "\"tendon_slack_length\": -",
            1,
        );
        std::fs::write(&subject, text).unwrap();
        let err = exec(&["subject", "check", path(&subject)]).unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains("MTU 'add_brev_r'") && msg.contains("tendon_slack_length"),
            "{msg}"
        );
    }
}
