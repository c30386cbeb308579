//! `impulso ceinms`: run CEINMS 0.9 setups with Impulso, writing what CEINMS writes.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use impulso_ceinms::{
    CeinmsModel, CeinmsTrial, OUTPUT_FILES, Tendon, read_excitation_generator, read_execution,
    read_input_data, read_run_setup, read_subject,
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
}

/// Run a subject open loop, offline, on one trial, as CEINMS's `CEINMS -S setup.xml` does.
///
/// Give either --setup (a ceinmsSetup.xml naming the four files) or the four files. Relative
/// paths inside the XML files are resolved from each file's folder, as CEINMS does. Supported:
/// open loop, offline, exponential activation, stiff or equilibrium-elastic tendon.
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
    /// The folder to write to (created if needed; default: the setup's outputDirectory).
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
    }
}

fn run_open_loop(args: RunArgs) -> Result<()> {
    let start = Instant::now();
    let (subject_file, trial_file, generator_file, execution_file, setup_output) = match &args.setup
    {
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
            required(args.subject, "--subject")?,
            required(args.trial, "--trial")?,
            required(args.excitation_generator, "--excitation-generator")?,
            required(args.execution, "--execution")?,
            None,
        ),
    };
    let Some(output) = args.output.or(setup_output) else {
        bail!("give the output folder with -o (the setup file has no <outputDirectory>)");
    };
    let subject = read_subject(&subject_file)?;
    let generator = read_excitation_generator(&generator_file)?;
    let execution = read_execution(&execution_file)?;
    let input = read_input_data(&trial_file)?;
    let trial = CeinmsTrial::load(&input, &subject, &generator)?;
    let model = CeinmsModel::new(&subject, &execution)?;
    let prepared = model.prepare(&trial)?;
    let run = model.run(&prepared)?;
    std::fs::create_dir_all(&output)
        .with_context(|| format!("creating the output folder {}", output.display()))?;
    run.write(&output)?;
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
        println!(
            "{} frames ({:.3}–{:.3} s), {} MTUs, {} DOFs, {} tendon: wrote {} files to {} in {:.0} ms",
            prepared.frames(),
            prepared.time.first().copied().unwrap_or(0.0),
            prepared.time.last().copied().unwrap_or(0.0),
            run.mtu_names.len(),
            run.dof_names.len(),
            match execution.tendon {
                Tendon::Stiff => "stiff".to_string(),
                Tendon::EquilibriumElastic { tolerance }
                | Tendon::IntegrationElastic { tolerance } =>
                    format!("equilibrium-elastic (to {tolerance:e} m)"),
            },
            OUTPUT_FILES.len(),
            output.display(),
            start.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(())
}

fn required(value: Option<PathBuf>, flag: &str) -> Result<PathBuf> {
    value.with_context(|| format!("{flag} is required without --setup"))
}
