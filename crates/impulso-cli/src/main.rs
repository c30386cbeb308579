//! `impulso`: neuromusculoskeletal modelling of the human leg from the command line.
//!
//! Each subcommand is one stage of the method of Sartori et al. (2013) and reads the files
//! biomechanists already have (OpenSim `.osim`, `.sto`, `.mot`; CSV; CEINMS XML). Run
//! `impulso help <command>` for the details of one.

use clap::{Parser, Subcommand};

mod commands;
mod files;
#[cfg(test)]
mod test_support;
mod trials;

/// Predict muscle forces and joint moments of the leg from joint angles and EMG or excitation
/// primitives (Sartori, Gizzi, Lloyd & Farina 2013), reading OpenSim and CEINMS files without
/// an OpenSim install.
///
/// Angles are radians inside Impulso; files that say `inDegrees=yes` are converted on reading.
/// Signs follow OpenSim's gait2392 (knee angle negative in flexion; moment arm = -dl/dq).
#[derive(Debug, Parser)]
#[command(
    name = "impulso",
    version,
    propagate_version = true,
    max_term_width = 100
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// The largest input file read, MiB (default 2048; also IMPULSO_MAX_INPUT_MB): larger
    /// files are refused before they are read.
    #[arg(long, global = true, value_name = "MB")]
    max_input_mb: Option<u64>,
}

#[derive(Debug, Subcommand)]
enum Command {
    Inspect(commands::inspect::Args),
    Stances(commands::stances::Args),
    Envelope(commands::envelope::Args),
    Synergies(commands::synergies::Args),
    Primitives(commands::primitives::Args),
    Mtu(commands::mtu::Args),
    Kinematics(commands::kinematics::Args),
    Subject(commands::subject::Args),
    Calibrate(commands::calibrate::Args),
    Run(commands::run::Args),
    Ceinms(commands::ceinms::Args),
}

fn main() -> std::process::ExitCode {
    // A panic inside the C3D parser is caught and reported as an error naming the file: its
    // message would only confuse.
    let report = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !impulso_io::c3d::in_guarded_parse() {
            report(info);
        }
    }));
    let cli = Cli::parse();
    let limit = match cli.max_input_mb {
        Some(mb) => Some(mb),
        None => match std::env::var("IMPULSO_MAX_INPUT_MB") {
            Ok(text) => match text.trim().parse::<u64>() {
                Ok(mb) => Some(mb),
                Err(_) => {
                    eprintln!("error: IMPULSO_MAX_INPUT_MB={text}: not a whole number of MiB");
                    return std::process::ExitCode::from(2);
                }
            },
            Err(_) => None,
        },
    };
    if let Some(mb) = limit {
        impulso_io::input::set_max_input_bytes(mb.saturating_mul(1 << 20));
    }
    let result = dispatch(cli.command);
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // A closed pipe (`impulso stances … | head`) is not a failure.
        Err(error) if is_broken_pipe(&error) => std::process::ExitCode::SUCCESS,
        // Stopped by Ctrl-C: the shell's convention for SIGINT, 128 + 2.
        Err(error) if error.downcast_ref::<Interrupted>().is_some() => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::from(130)
        }
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error of a run stopped by Ctrl-C (after writing what it had): exit status 130.
#[derive(Debug)]
pub struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted (Ctrl-C)")
    }
}

impl std::error::Error for Interrupted {}

/// Runs one subcommand.
fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Inspect(args) => commands::inspect::run(args),
        Command::Stances(args) => commands::stances::run(args),
        Command::Envelope(args) => commands::envelope::run(args),
        Command::Synergies(args) => commands::synergies::run(args),
        Command::Primitives(args) => commands::primitives::run(args),
        Command::Mtu(args) => commands::mtu::run(args),
        Command::Kinematics(args) => commands::kinematics::run(args),
        Command::Subject(args) => commands::subject::run(args),
        Command::Calibrate(args) => commands::calibrate::run(args),
        Command::Run(args) => commands::run::run(args),
        Command::Ceinms(args) => commands::ceinms::run(args),
    }
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
