//! `impulso run`: the model open loop over a trial, EMG-driven or XP-driven.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use impulso_core::{StanceDetector, TimeSeries, Trial};
use impulso_io::output::StagedFolder;
use impulso_io::storage::{Storage, WriteOptions, write_storage};

use crate::trials::TrialSource;
use impulso_model::{
    EmgDrive, EmgMapping, ExcitationDrive, Model, ModelOptions, OutsideStance, PreparedTrial,
    Quantity, Subject, TrialGeometry, TrialOutput, XpStanceDrive, moment_agreement,
};

/// Run a subject's model open loop over a trial: muscle activations, fibre lengths, MTU forces
/// and joint moments, EMG-driven (--emg) or driven by excitation primitives stretched to each
/// stance (--primitives).
///
/// The trial is a folder in the CEINMS-RT layout (ik.sto, and when present id.sto, emgFilt.sto
/// and XLD.mot for the stances) or a joint-angle file (.mot/.sto) with --grf and --id. The MTU
/// geometry comes from the subject's B-splines at the trial's angles, or from OpenSim
/// MuscleAnalysis / CEINMS files (--muscle-analysis). The model runs at the rate of the
/// angles; EMG at another rate is resampled by a cubic spline, and the electromechanical delay
/// must be a whole number of samples.
///
/// Writes into OUT, each with the trial's time column: Excitations.sto, Activations.sto,
/// MuscleTendonLengths.sto, FiberLengths.sto, NormFiberLengths.sto, FiberVelocities.sto,
/// NormFiberVelocities.sto, PennationAngles.sto, TendonStrains.sto, MuscleTendonForces.sto
/// (one column per MTU) and Torques.sto (one column per DOF, N·m). With inverse-dynamics
/// moments and stances, prints R² and NRMSD per DOF over the stances (SPEC §10).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The subject file (JSON from `impulso subject new`).
    #[arg(long)]
    subject: PathBuf,
    /// The trial: a CEINMS-RT folder (ik.sto, id.sto, emgFilt.sto, XLD.mot), a trial manifest
    /// (.json: ik, id, grf, external_loads, foot, vertical_force, …; docs/calibration.md), its
    /// fields on the command line (ik=FILE,id=FILE,grf=FILE,foot=r), or a joint-angle file
    /// (.mot/.sto). The envelopes come from --emg.
    #[arg(long)]
    trial: PathBuf,
    /// Ground reactions for the stances (default: XLD.mot of a trial folder).
    #[arg(long)]
    grf: Option<PathBuf>,
    /// Inverse-dynamics moments to compare with (default: id.sto of a trial folder).
    #[arg(long)]
    id: Option<PathBuf>,
    /// The vertical ground-reaction column (default: ground_force_vy; a manifest's own).
    #[arg(long)]
    vertical_force: Option<String>,
    /// EMG envelopes (.sto/.mot/.csv, one column per channel, normalised): EMG-driven. `--emg`
    /// without a file takes the trial's own: a manifest's `emg`, or emgFilt.sto of a CEINMS-RT
    /// folder.
    #[arg(
        long,
        num_args = 0..=1,
        value_name = "FILE",
        conflicts_with = "primitives",
        required_unless_present = "primitives"
    )]
    emg: Option<Option<PathBuf>>,
    /// Channels → MTUs with weights (JSON; default: each MTU from the channel of its name).
    #[arg(long, requires = "emg", conflicts_with = "primitives")]
    emg_mapping: Option<PathBuf>,
    /// Excitation primitives (primitives.json from `impulso primitives`): XP-driven.
    #[arg(long)]
    primitives: Option<PathBuf>,
    /// The XP→MTU mapping (JSON; default: <stem>_mapping.json beside the primitives if it
    /// exists, else the paper's Table 1).
    #[arg(long, requires = "primitives", conflicts_with = "emg")]
    mapping: Option<PathBuf>,
    /// XP-driven excitation outside the stances: hold (the coming stance's start value) or
    /// zero.
    #[arg(long, value_enum, default_value_t = Outside::Hold)]
    outside_stance: Outside,
    /// MTU lengths from a MuscleAnalysis file (<name>_MuscleAnalysis_Length.sto with its
    /// _MomentArm_<dof>.sto files, or CEINMS's lmt.sto with ma_<dof>.sto) instead of the
    /// subject's splines.
    #[arg(long)]
    muscle_analysis: Option<PathBuf>,
    /// Override the subject's tendon model.
    #[arg(long, value_enum)]
    tendon: Option<super::TendonChoice>,
    /// The folder to write to: new, empty or an earlier output, replaced whole once every
    /// file is written (docs/reliability.md).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The EMG-assisted (hybrid) mode: with it, Excitations.sto holds the excitations used
    /// after the delay (the synthesised and adjusted ones chosen frame by frame).
    #[command(flatten)]
    hybrid: super::hybrid::HybridArgs,
}

/// File name and header name of each per-MTU output.
const OUTPUTS: [(Quantity, &str); 10] = [
    (Quantity::Excitation, "Excitations"),
    (Quantity::Activation, "Activations"),
    (Quantity::MtuLength, "MuscleTendonLengths"),
    (Quantity::FiberLength, "FiberLengths"),
    (Quantity::NormFiberLength, "NormFiberLengths"),
    (Quantity::FiberVelocity, "FiberVelocities"),
    (Quantity::NormFiberVelocity, "NormFiberVelocities"),
    (Quantity::PennationAngle, "PennationAngles"),
    (Quantity::TendonStrain, "TendonStrains"),
    (Quantity::Force, "MuscleTendonForces"),
];

/// Reads and validates a subject file.
pub fn read_subject(path: &Path) -> Result<Subject> {
    let text = crate::files::read_text(path)?;
    Subject::from_json(&text).with_context(|| format!("{}", path.display()))
}

fn load(args: &Args) -> Result<Trial> {
    let angles_file = args.trial.is_file() && args.trial.extension().is_none_or(|e| e != "json");
    let mut source = if angles_file {
        TrialSource::angles(&args.trial)
    } else {
        TrialSource::resolve(&args.trial)?
    };
    let files = &mut source.files;
    match &args.emg {
        // `--emg` alone: the trial's own envelopes, which it must name.
        Some(None) if files.emg.is_none() => bail!(
            "{}: the trial names no EMG envelopes (a manifest's \"emg\", or emgFilt.sto in a \
             trial folder): give --emg FILE",
            args.trial.display()
        ),
        Some(None) => {}
        _ => files.emg = None, // the envelopes come from --emg FILE, or none are used
    }
    if let Some(column) = &args.vertical_force {
        files.vertical_force.clone_from(column);
    } else if angles_file {
        files.vertical_force = "ground_force_vy".into();
    }
    if let Some(grf) = &args.grf {
        files.ground_reaction = Some(grf.clone());
    }
    if let Some(id) = &args.id {
        files.moments = Some(id.clone());
    }
    source.load(&StanceDetector::default())
}

fn drive(args: &Args, subject: &Subject, trial: &Trial) -> Result<Box<dyn ExcitationDrive>> {
    if let Some(file) = &args.emg {
        let (envelopes, path) = match file {
            Some(path) => {
                let envelopes = impulso_io::read_series(path)?;
                let (start, end) = trial.angles.span().context("the trial has no frame")?;
                crate::trials::check_covers(
                    path,
                    &envelopes,
                    start,
                    end,
                    &args.trial.display().to_string(),
                )?;
                (envelopes, path)
            }
            // Read, and checked to cover the trial, by `TrialSource::load`.
            None => (
                trial
                    .emg
                    .clone()
                    .context("the trial's EMG envelopes were not read")?,
                &args.trial,
            ),
        };
        let mapping = match &args.emg_mapping {
            Some(m) => crate::files::read_json::<EmgMapping>(m)?,
            None => EmgMapping::by_name(subject, envelopes.names())?,
        };
        return Ok(Box::new(
            EmgDrive::new(subject, envelopes, &mapping)
                .with_context(|| path.display().to_string())?,
        ));
    }
    let path = args
        .primitives
        .as_ref()
        .context("give --emg or --primitives")?;
    let (set, mapping) = crate::files::read_primitives(path, args.mapping.as_deref())?;
    let outside = match args.outside_stance {
        Outside::Hold => OutsideStance::Hold,
        Outside::Zero => OutsideStance::Zero,
    };
    Ok(Box::new(XpStanceDrive::new(
        subject,
        set,
        &mapping,
        trial.stances.clone(),
        outside,
    )?))
}

/// The XP-driven excitation outside the stances, as `--outside-stance` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Outside {
    /// The coming stance's start value.
    Hold,
    /// Zero.
    Zero,
}

fn write(dir: &Path, name: &str, series: TimeSeries) -> Result<String> {
    let mut storage = Storage::new(name, series);
    storage.header.in_degrees = Some(false);
    storage
        .header
        .extra
        .push("Units are S.I. units (second, meters, Newtons, ...)".into());
    let file = format!("{name}.sto");
    write_storage(dir.join(&file), &storage, &WriteOptions::default())?;
    Ok(file)
}

/// Runs `impulso run`.
pub fn run(args: Args) -> Result<()> {
    let inputs: Vec<&Path> = [&args.subject, &args.trial]
        .into_iter()
        .chain(args.grf.iter())
        .chain(args.id.iter())
        .chain(args.emg.iter().flatten())
        .chain(args.emg_mapping.iter())
        .chain(args.primitives.iter())
        .chain(args.mapping.iter())
        .chain(args.muscle_analysis.iter())
        .map(PathBuf::as_path)
        .collect();
    let staged = crate::files::output_folder(&args.output, &inputs)?;
    let mut subject = read_subject(&args.subject)?;
    if let Some(t) = args.tendon {
        subject.tendon = t.into();
    }
    let hybrid = args.hybrid.setup(&subject)?;
    let trial = load(&args)?;
    let mut err = std::io::stderr().lock();
    let geometry = geometry(&args, &subject, &trial, &mut err)?;
    let mut drive = drive(&args, &subject, &trial)?;
    let prepared = PreparedTrial::new(&subject, geometry, drive.as_mut())?;
    for note in prepared.notes() {
        writeln!(err, "note: {note}")?;
    }
    let model = Model::for_trial(&subject, &prepared, ModelOptions::default())?;
    let started = std::time::Instant::now();
    let (out, hybrid_line) = match hybrid {
        None => (model.simulate(&prepared)?, None),
        Some(h) => {
            let (out, line) =
                super::hybrid::simulate(&model, &prepared, trial.moments.as_ref(), h)?;
            (out, Some(line))
        }
    };
    let elapsed = started.elapsed();
    warn_mtus(&out, &mut err)?;
    let written = write_outputs(&staged, &out)?;
    staged.commit()?;

    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "{}: {} MTUs, {} DOFs, {:?} tendon; {}",
        subject.name,
        subject.mtus.len(),
        subject.dofs.len(),
        subject.tendon,
        prepared.drive()
    )?;
    writeln!(
        stdout,
        "{} frames at {:.6} Hz ({:.2} s), delay {} samples; simulated in {:.1} ms ({:.2} µs per \
         frame); wrote {} files to {}",
        out.len(),
        prepared.rate(),
        out.time().last().unwrap_or(&0.0) - out.time()[0],
        prepared.delay().samples(),
        elapsed.as_secs_f64() * 1e3,
        elapsed.as_secs_f64() * 1e6 / out.len() as f64,
        written.len(),
        args.output.display()
    )?;
    if let Some(line) = hybrid_line {
        writeln!(stdout, "{line}")?;
    }
    if let Some(moments) = &trial.moments {
        print_agreement(&out, moments, &subject, &trial, &mut stdout, &mut err)?;
    }
    Ok(())
}

/// The trial's MTU lengths and moment arms (from `--muscle-analysis` or the subject's
/// splines), with a warning on `err` for each DOF outside the splines' range.
fn geometry(
    args: &Args,
    subject: &Subject,
    trial: &Trial,
    err: &mut impl std::io::Write,
) -> Result<TrialGeometry> {
    let geometry = match &args.muscle_analysis {
        Some(path) => {
            let (lengths, arms) = super::muscle_analysis::read(path)?;
            TrialGeometry::prescribed(subject, &lengths, &arms)
                .with_context(|| path.display().to_string())?
        }
        None => TrialGeometry::from_angles(subject, &trial.angles)
            .with_context(|| args.trial.display().to_string())?,
    };
    for (dof, count) in geometry.clamp_counts() {
        if count.total() > 0 {
            writeln!(
                err,
                "warning: {dof} outside the splines' range at {} of {} frames ({} below, {} \
                 above): lengths and moment arms there are those at the bound",
                count.total(),
                geometry.len(),
                count.below,
                count.above
            )?;
        }
    }
    Ok(geometry)
}

/// A warning for each MTU with frames without elastic equilibrium, a note for each with
/// clamped excitations.
fn warn_mtus(out: &TrialOutput, err: &mut impl std::io::Write) -> Result<()> {
    for m in 0..out.mtu_names().len() {
        if out.no_root_frames(m) > 0 {
            writeln!(
                err,
                "warning: {}: no elastic equilibrium at {} frames (computed as a rigid tendon \
                 there)",
                out.mtu_names()[m],
                out.no_root_frames(m)
            )?;
        }
        if out.clamped_excitations(m) > 0 {
            writeln!(
                err,
                "note: {}: {} excitations outside [0, 1] clamped",
                out.mtu_names()[m],
                out.clamped_excitations(m)
            )?;
        }
    }
    Ok(())
}

/// Every output file (CEINMS's names) written into the staged folder; their names.
fn write_outputs(staged: &StagedFolder, out: &TrialOutput) -> Result<Vec<String>> {
    let mut written = Vec::new();
    for (quantity, name) in OUTPUTS {
        let series = out
            .series(quantity)
            .with_context(|| format!("the simulation's output for {name}.sto"))?;
        written.push(
            write(staged.path(), name, series).with_context(|| crate::files::unkept(staged))?,
        );
    }
    let torques = out
        .moments_series()
        .context("the simulation's output for Torques.sto")?;
    written.push(
        write(staged.path(), "Torques", torques).with_context(|| crate::files::unkept(staged))?,
    );
    Ok(written)
}

/// The moments' agreement with inverse dynamics per DOF on `stdout` (a note on `err` when
/// there is none to compute).
fn print_agreement(
    out: &TrialOutput,
    moments: &TimeSeries,
    subject: &Subject,
    trial: &Trial,
    stdout: &mut impl std::io::Write,
    err: &mut impl std::io::Write,
) -> Result<()> {
    match moment_agreement(
        &out.moments_series()?,
        moments,
        &subject.dofs,
        &trial.stances,
    ) {
        Ok(agreement) => {
            writeln!(
                stdout,
                "against inverse dynamics over {} stances (time-normalised):",
                agreement[0].per_stance.len()
            )?;
            writeln!(stdout, "dof\tR2_mean\tNRMSD_mean\tR2_pooled\tNRMSD_pooled")?;
            for a in agreement {
                writeln!(
                    stdout,
                    "{}\t{:.3}\t{:.3}\t{:.3}\t{:.3}",
                    a.dof, a.mean.r2, a.mean.nrmsd, a.pooled.r2, a.pooled.nrmsd
                )?;
            }
        }
        Err(e) => writeln!(err, "note: no comparison with inverse dynamics: {e}")?,
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Args, clap::Error> {
        match crate::test_support::parse(args)? {
            crate::Command::Run(args) => Ok(args),
            other => panic!("not an `impulso run` command: {other:?}"),
        }
    }

    #[test]
    fn one_drive_is_required() {
        let base = ["run", "--subject", "s.json", "--trial", "t", "-o", "out"];
        assert!(parse(&base).is_err());
        let with = |extra: &[&'static str]| {
            let mut v = base.to_vec();
            v.extend_from_slice(extra);
            parse(&v)
        };
        assert!(with(&["--emg", "e.sto"]).is_ok());
        assert_eq!(with(&["--emg"]).unwrap().emg, Some(None)); // the trial's own
        assert!(with(&["--emg", "--primitives", "p.json"]).is_err());
        assert!(with(&["--primitives", "p.json", "--mapping", "m.json"]).is_ok());
        assert!(with(&["--emg", "e.sto", "--primitives", "p.json"]).is_err());
        assert!(with(&["--emg", "e.sto", "--mapping", "m.json"]).is_err());
    }
}
