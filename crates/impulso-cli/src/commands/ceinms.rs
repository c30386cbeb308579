//! `impulso ceinms`: run CEINMS 0.9 setups with Impulso, writing what CEINMS writes.

use std::io::Write as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use impulso_ceinms::{
    CeinmsModel, CeinmsTendon, CeinmsTrial, read_calibration_setup, read_excitation_generator,
    read_execution, read_input_data, read_run_setup, read_subject,
};

/// Run CEINMS 0.9 files with Impulso: the same inputs, the same outputs, much faster.
///
/// `impulso ceinms run` reads a CEINMS subject, trial (inputData), excitation generator and
/// execution file and writes CEINMS's output files (Activations.sto, FiberLenghts.sto [sic],
/// NormFiberLengths.sto, FiberVelocities.sto, NormFiberVelocities.sto, PennationAngles.sto,
/// MuscleForces.sto, Torques.sto) in CEINMS's format. docs/ceinms.md lists the conventions.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: CeinmsCommand,
}

#[derive(Debug, clap::Subcommand)]
enum CeinmsCommand {
    Run(RunArgs),
    Calibrate(CalibrateArgs),
}

/// Run a subject on one trial, as CEINMS's `CEINMS -S setup.xml` does.
///
/// Give either --setup (a ceinmsSetup.xml naming the four files) or the four files. Relative
/// paths inside the XML files are resolved from each file's folder, as CEINMS does. Supported:
/// open loop (offline or online) and hybrid (online, writing AdjustedEmgs.sto), exponential or
/// piecewise activation, stiff or equilibrium-elastic tendon.
#[derive(Debug, clap::Args)]
struct RunArgs {
    /// A CEINMS setup file (ceinmsSetup.xml: subjectFile, inputDataFile, executionFile,
    /// excitationGeneratorFile, outputDirectory).
    #[arg(long, conflicts_with_all = ["subject", "trial", "excitation_generator", "execution"])]
    setup: Option<PathBuf>,
    /// The subject (CEINMS 0.9 subject.xml, or a CEINMS-RT subject).
    #[arg(long, required_unless_present = "setup")]
    subject: Option<PathBuf>,
    /// The trial: a CEINMS inputData XML file naming the .sto files.
    #[arg(long, required_unless_present = "setup")]
    trial: Option<PathBuf>,
    /// The excitation generator (input signals → MTU excitations).
    #[arg(long, required_unless_present = "setup")]
    excitation_generator: Option<PathBuf>,
    /// The execution file (tendon and activation models, offline).
    #[arg(long, required_unless_present = "setup")]
    execution: Option<PathBuf>,
    /// The folder to write to (default: the setup's outputDirectory): new, empty or an
    /// earlier output, replaced whole once every file is written (docs/reliability.md).
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// Runs `impulso ceinms …`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        CeinmsCommand::Run(run) => run_open_loop(run),
        CeinmsCommand::Calibrate(c) => run_calibrate(c),
    }
}

fn run_open_loop(mut args: RunArgs) -> Result<()> {
    let start = Instant::now();
    let [
        subject_file,
        trial_file,
        generator_file,
        execution_file,
        output,
    ] = run_files(&mut args)?;
    let staged = crate::files::output_folder(
        &output,
        &[&subject_file, &trial_file, &generator_file, &execution_file],
    )?;
    let subject = read_subject(&subject_file)?;
    let generator = read_excitation_generator(&generator_file)?;
    let execution = read_execution(&execution_file)?;
    let input = read_input_data(&trial_file)?;
    let trial = CeinmsTrial::load(&input, &subject, &generator)?;
    let model = CeinmsModel::new(&subject, &execution)?;
    let prepared = model.prepare(&trial)?;
    let run = model.run(&prepared)?;
    run.write(staged.path())
        .with_context(|| crate::files::unkept(&staged))?;
    staged.commit()?;
    if !args.quiet {
        let clamped = prepared
            .excitations
            .iter()
            .zip(&run.mtu_names)
            .filter_map(|(e, name)| {
                let n = e.iter().filter(|v| !(0.0..=1.0).contains(*v)).count();
                (n > 0).then(|| format!("{name} ({n})"))
            })
            .collect::<Vec<_>>();
        if !clamped.is_empty() {
            eprintln!(
                "warning: excitations outside [0, 1] were clamped, as CEINMS clamps them: {}",
                clamped.join(", ")
            );
        }
        writeln!(
            std::io::stdout(),
            "{} frames ({:.3}–{:.3} s), {} MTUs, {} DOFs, {} tendon: wrote {} files to {} in {:.0} ms",
            prepared.frames(),
            prepared.time.first().copied().unwrap_or(0.0),
            prepared.time.last().copied().unwrap_or(0.0),
            run.mtu_names.len(),
            run.dof_names.len(),
            match execution.tendon {
                CeinmsTendon::Stiff => "stiff".to_string(),
                CeinmsTendon::EquilibriumElastic { tolerance }
                | CeinmsTendon::IntegrationElastic { tolerance } =>
                    format!("equilibrium-elastic (to {tolerance:e} m)"),
            },
            run.output_files().len(),
            output.display(),
            start.elapsed().as_secs_f64() * 1e3
        )?;
        if let Some(h) = &run.hybrid {
            let n = h.objective.len().max(1) as f64;
            writeln!(
                std::io::stdout(),
                "hybrid: mean objective {:.4} per frame ({:.0} force evaluations per frame)",
                h.objective.iter().sum::<f64>() / n,
                h.evaluations as f64 / n
            )?;
        }
    }
    Ok(())
}

fn required(value: Option<PathBuf>, flag: &str) -> Result<PathBuf> {
    value.with_context(|| format!("{flag} is required without --setup"))
}

/// Calibrate a subject as CEINMS's `CEINMScalibrate -S setup.xml` does, and write the
/// calibrated subject in CEINMS's format.
///
/// Give either --setup (a ceinmsCalibrationSetup.xml naming the subject, the excitation
/// generator, the calibration file and the output subject) or the three input files and -o.
/// Each step of the calibration file is run in turn: simulated annealing (Corana/Goffe) with
/// the file's NS, NT, T, rt, epsilon, noEpsilon and CEINMS's evaluation count (its budget is
/// checked after each temperature), CEINMS's minimizeTorqueError objective, the step's
/// parameter set, every trial simulated as `impulso ceinms run` simulates it. Ctrl-C stops the
/// annealing and writes the best subject found so far.
#[derive(Debug, clap::Args)]
struct CalibrateArgs {
    /// A CEINMS calibration setup file (ceinmsCalibrationSetup.xml).
    #[arg(long, conflicts_with_all = ["subject", "excitation_generator", "calibration"])]
    setup: Option<PathBuf>,
    /// The uncalibrated subject.
    #[arg(long, required_unless_present = "setup")]
    subject: Option<PathBuf>,
    /// The excitation generator.
    #[arg(long, required_unless_present = "setup")]
    excitation_generator: Option<PathBuf>,
    /// The calibration file (algorithm, model, steps, trials).
    #[arg(long, required_unless_present = "setup")]
    calibration: Option<PathBuf>,
    /// Where to write the calibrated subject (default: the setup's outputSubjectFile).
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// The annealer's random seed (the same seed gives the same calibration).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// How each frame's elastic-tendon equilibrium is solved: `ceinms`, Brent's method to the
    /// file's tolerance, as CEINMS and `impulso ceinms run` solve it; `newton`, Newton's
    /// method to 1e-10 N, about 3× faster, another annealing path (a stiff tendon is the same
    /// either way).
    #[arg(long, value_enum, default_value_t = Equilibrium::Ceinms)]
    equilibrium: Equilibrium,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

/// `--equilibrium`: [`impulso_ceinms::CalibrationSolver`] on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Equilibrium {
    /// Brent's method to the calibration file's tolerance, as CEINMS.
    Ceinms,
    /// Newton's method to 1e-10 N.
    Newton,
}

impl From<Equilibrium> for impulso_ceinms::CalibrationSolver {
    fn from(e: Equilibrium) -> Self {
        match e {
            Equilibrium::Ceinms => impulso_ceinms::CalibrationSolver::Ceinms,
            Equilibrium::Newton => impulso_ceinms::CalibrationSolver::Newton,
        }
    }
}

fn run_calibrate(mut args: CalibrateArgs) -> Result<()> {
    use impulso_ceinms::{
        calibrated_subject, prepare_calibration, read_calibration, write_subject,
    };

    let [subject_file, generator_file, calibration_file, output] = calibration_files(&mut args)?;
    crate::files::output_file(
        &output,
        impulso_io::output::OutputFormat::Xml,
        &[&subject_file, &generator_file, &calibration_file],
    )?;
    let _lock = impulso_io::output::OutputLock::acquire(&output)?;
    let mut subject = read_subject(&subject_file)?;
    let generator = read_excitation_generator(&generator_file)?;
    let calibration = read_calibration(&calibration_file)?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second handler cannot be installed (e.g. in tests): run without one.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    let name = calibration_file
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let mut sequence = Vec::new();
    for step in 0..calibration.steps.len() {
        let start = Instant::now();
        let prepared = prepare_calibration(
            &subject,
            &generator,
            &calibration,
            step,
            args.equilibrium.into(),
        )?;
        let layout = prepared.layout.clone();
        let mut annealing = prepared.annealing(&calibration.annealing, args.seed)?;
        let initial = annealing.evaluate(&layout.start())?;
        let outcome = anneal_with_progress(&mut annealing, &stop, args.quiet)?;
        sequence.push(format!("{name}#{}", step + 1));
        subject = calibrated_subject(
            &subject,
            &layout,
            &outcome.best,
            &subject_file.to_string_lossy(),
            &sequence,
        );
        if !args.quiet {
            writeln!(
                std::io::stdout(),
                "step {}: {} parameters, DOFs {}: objective {:.4} → {:.4} in {} evaluations, {:.1} s ({:?})",
                step + 1,
                layout.len(),
                calibration.steps[step].dofs.join(" "),
                initial,
                outcome.best_value,
                outcome.evaluations,
                start.elapsed().as_secs_f64(),
                outcome.status
            )?;
        }
        if stop.load(Ordering::Relaxed) {
            eprintln!("stopped: writing the best subject found so far");
            break;
        }
    }
    write_subject(&output, &subject)?;
    if !args.quiet {
        writeln!(
            std::io::stdout(),
            "wrote the calibrated subject to {}",
            output.display()
        )?;
    }
    if stop.load(Ordering::Relaxed) {
        return Err(crate::Interrupted.into());
    }
    Ok(())
}

/// Runs `annealing` until it ends or `stop` is set, with a progress bar (hidden when `quiet`).
fn anneal_with_progress(
    annealing: &mut impulso_calibration::Calibration<impulso_ceinms::CeinmsTrialModel>,
    stop: &AtomicBool,
    quiet: bool,
) -> Result<impulso_calibration::CalibrationOutcome> {
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::new(annealing.settings().anneal.max_evaluations);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} evaluations {msg}",
            )?
            .progress_chars("=> "),
        );
        bar
    };
    let mut progress = |p: &impulso_calibration::RunProgress| {
        bar.set_position(p.evaluations);
        bar.set_message(format!(
            "best {:.4}, T = {:.3e}",
            p.best_value, p.temperature
        ));
    };
    let mut control = impulso_calibration::RunControl::new()
        .with_stop(stop)
        .with_progress(&mut progress);
    let outcome = annealing.run(&mut control)?;
    bar.finish_and_clear();
    Ok(outcome)
}

/// The subject, excitation generator, calibration file and output of `impulso ceinms
/// calibrate`: from `--setup` or the flags (the flags' output first).
fn calibration_files(args: &mut CalibrateArgs) -> Result<[PathBuf; 4]> {
    let (subject, generator, calibration, setup_output) = match &args.setup {
        Some(setup) => {
            let s = read_calibration_setup(setup)?;
            (
                s.subject,
                s.excitation_generator,
                s.calibration,
                Some(s.output_subject),
            )
        }
        None => (
            required(args.subject.take(), "--subject")?,
            required(args.excitation_generator.take(), "--excitation-generator")?,
            required(args.calibration.take(), "--calibration")?,
            None,
        ),
    };
    let Some(output) = args.output.take().or(setup_output) else {
        bail!("give the calibrated subject's path with -o");
    };
    Ok([subject, generator, calibration, output])
}

/// The subject, trial, excitation generator, execution file and output folder of `impulso
/// ceinms run`: from `--setup` or the flags (the flags' output first).
fn run_files(args: &mut RunArgs) -> Result<[PathBuf; 5]> {
    let (subject, trial, generator, execution, setup_output) = match &args.setup {
        Some(setup) => {
            let s = read_run_setup(setup)?;
            (
                s.subject,
                s.input_data,
                s.excitation_generator,
                s.execution,
                s.output_directory,
            )
        }
        None => (
            required(args.subject.take(), "--subject")?,
            required(args.trial.take(), "--trial")?,
            required(args.excitation_generator.take(), "--excitation-generator")?,
            required(args.execution.take(), "--execution")?,
            None,
        ),
    };
    let Some(output) = args.output.take().or(setup_output) else {
        bail!("give the output folder with -o (the setup file has no <outputDirectory>)");
    };
    Ok([subject, trial, generator, execution, output])
}
