//! `impulso calibrate`: the subject's parameters adjusted by simulated annealing until the
//! model's joint moments match inverse dynamics on a set of calibration trials (SPEC §9).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, ensure};
use impulso_calibration::{
    Caching, Calibration, CalibrationOutcome, CalibrationProblem, CalibrationSettings, Checkpoint,
    Layout, ModelTrial, ObjectiveKind, Parallelism, ParameterSet, RunControl, RunProgress,
    TrialScore, Window,
};
use impulso_core::metrics::{nrmsd, r_squared, rmse};
use impulso_core::{StanceDetector, Trial};
use impulso_io::atomic_write;
use impulso_io::output::{OutputFormat, OutputLock};

use crate::trials::TrialSource;
use impulso_model::{EmgDrive, EmgMapping, ExcitationDrive, OutsideStance, Subject, XpStanceDrive};
use impulso_primitives::{MtuMapping, PrimitiveSet};
use serde::Serialize;

use super::run::read_subject;

/// Calibrate a subject: adjust its activation, muscle and strength parameters by simulated
/// annealing (Corana 1987 / Goffe 1994) until the model's joint moments match the
/// inverse-dynamics moments of the calibration trials (SPEC §9; Sartori et al. 2013).
///
/// Each TRIAL is a folder in the CEINMS-RT layout (ik.sto, id.sto, emgFilt.sto, XLD.mot), a
/// trial manifest (JSON naming OpenSim's own files: {"ik": …, "id": …, "emg": …, "grf": …,
/// "external_loads": "grf_walk.xml", "model": "subject.osim", "foot": "r", "window": [a, b]};
/// docs/calibration.md), or the same fields on the command line
/// (ik=FILE,id=FILE,emg=FILE,grf=FILE,foot=r), optionally followed by what of it calibrates:
///
///   walk36            every frame of the trial
///
///   walk36#10,30      stances 10 and 30 (as `impulso stances walk36/XLD.mot` lists them,
///                     from 0), each its own calibration trial; ranges too: walk36#3-5,9
///
///   walk36@12.0:12.8  the frames from 12.0 s to 12.8 s
///
/// Stances and windows are simulated from LEAD_IN seconds before their first frame, so that
/// the activation filter and the fibre-length history are settled when scoring starts. Only
/// the subject's DOFs every trial's inverse dynamics has a moment for are calibrated (a
/// coupled coordinate such as knee_angle_r_beta is never a DOF).
///
/// By default the parameters are SPEC §9's (per MTU C1, C2, A, tendon slack length ±5 %,
/// optimal fibre length ±2.5 %; strength in [0.5, 2] per strength group of the subject) for
/// every MTU spanning a calibrated DOF; --preset personalised adds a path scale per MTU
/// (geometry personalisation, regularised toward the model's geometry), --preset
/// personalised-wide is the best configuration of the ablation in docs/validation.md (a wider
/// set, and the subject's electromechanical delay set to 40 ms; run once per task group:
/// walking trials, then running trials, each to its own output), and --parameters gives
/// any other set (JSON, see docs/calibration.md). Prints the objective and per-DOF RMSE, R² and NRMSD on the
/// calibration trials before and after; writes the calibrated subject atomically. Ctrl-C stops
/// cleanly: the best subject so far and a checkpoint are written, and --resume CHECKPOINT
/// continues exactly where the run stopped.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The uncalibrated subject (JSON from `impulso subject new`).
    #[arg(long)]
    subject: PathBuf,
    /// The calibration trials: DIR, MANIFEST.json or ik=…,id=…, each optionally #STANCES or
    /// @START:END (see above).
    #[arg(long, num_args = 1.., required = true)]
    trials: Vec<TrialSpec>,
    /// EMG-driven: each trial's emgFilt.sto (normalised envelopes), mapped onto MTUs by name
    /// or by --emg-mapping.
    #[arg(
        long,
        conflicts_with = "primitives",
        required_unless_present = "primitives"
    )]
    emg: bool,
    /// Channels → MTUs with weights (JSON; default: each MTU from the channel of its name).
    #[arg(long, requires = "emg")]
    emg_mapping: Option<PathBuf>,
    /// XP-driven: excitation primitives (primitives.json from `impulso primitives`), stretched
    /// to each stance.
    #[arg(long)]
    primitives: Option<PathBuf>,
    /// The XP→MTU mapping (JSON; default: <stem>_mapping.json beside the primitives if it
    /// exists, else the paper's Table 1).
    #[arg(long, requires = "primitives")]
    mapping: Option<PathBuf>,
    /// Where to write the calibrated subject (JSON).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The DOFs to calibrate, comma separated (default: every DOF of the subject the trials
    /// have moments for).
    #[arg(long, value_delimiter = ',')]
    dofs: Option<Vec<String>>,
    /// The parameter set (JSON; default: the --preset's).
    #[arg(long, conflicts_with = "preset")]
    parameters: Option<PathBuf>,
    /// A built-in parameter set: the paper's (SPEC §9), the personalised one (the paper's
    /// plus a path scale per MTU) or the ablation's best (personalised-wide: light geometry
    /// penalty, wider length and strength bounds, the subject's delay set to 40 ms;
    /// docs/calibration.md).
    #[arg(long, value_enum, default_value_t = Preset::Paper)]
    preset: Preset,
    /// Evaluations of the objective per annealing chain.
    #[arg(long)]
    budget: Option<u64>,
    /// Seed of the annealer.
    #[arg(long)]
    seed: Option<u64>,
    /// Independent annealing chains run side by side (the best wins).
    #[arg(long)]
    chains: Option<usize>,
    /// The objective: SPEC §9's Σ RMSE/SD (sartori2013) or CEINMS's Σ SSE/variance per frame
    /// (ceinms); both with the fibre-length penalty.
    #[arg(long, value_enum)]
    objective: Option<Objective>,
    /// All run settings as JSON (annealing, seed, chains, objective; see docs/calibration.md);
    /// the options above override it.
    #[arg(long)]
    settings: Option<PathBuf>,
    /// Seconds simulated before each stance or window.
    #[arg(long, default_value_t = 0.3)]
    lead_in: f64,
    /// Re-simulate every MTU at every evaluation (the uncached baseline; same result, slower).
    #[arg(long)]
    no_cache: bool,
    /// Evaluate the trials of an evaluation one after the other on one thread.
    #[arg(long)]
    serial: bool,
    /// Continue the run saved in this checkpoint (its settings are used).
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Where to save checkpoints (default: OUTPUT with `.checkpoint.json`).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Seconds between two checkpoints.
    #[arg(long, default_value_t = 5.0)]
    checkpoint_every: f64,
    /// Also write a report (JSON): settings, timings, objective and per-DOF metrics before
    /// and after, every coordinate.
    #[arg(long)]
    report: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// The built-in parameter sets, as `--preset` names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Preset {
    /// SPEC §9 (Sartori et al. 2013): `ParameterSet::sartori2013`.
    Paper,
    /// The paper's set plus geometry personalisation: `ParameterSet::personalised`.
    Personalised,
    /// The ablation's best configuration out of sample (docs/validation.md): path scales with
    /// a light penalty (w = 1), l_ts ±15 %, l_opt ±10 %, strength in [0.25, 4]
    /// (`ParameterSet::personalised_wide`), and the subject's electromechanical delay set to
    /// 40 ms; best run once per task group (docs/calibration.md).
    PersonalisedWide,
}

impl Preset {
    /// The parameter set.
    pub fn set(self) -> ParameterSet {
        match self {
            Preset::Paper => ParameterSet::sartori2013(),
            Preset::Personalised => ParameterSet::personalised(),
            Preset::PersonalisedWide => ParameterSet::personalised_wide(),
        }
    }

    /// The electromechanical delay the preset gives the subject, s (`None`: the subject's).
    pub fn electromechanical_delay(self) -> Option<f64> {
        match self {
            Preset::Paper | Preset::Personalised => None,
            Preset::PersonalisedWide => Some(impulso_calibration::PERSONALISED_WIDE_DELAY),
        }
    }
}

/// The objective, as `--objective` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Objective {
    /// SPEC §9's Σ RMSE/SD.
    #[value(name = "sartori2013")]
    Sartori2013,
    /// CEINMS's Σ SSE/variance per frame.
    Ceinms,
}

/// Which part of a trial folder calibrates.
#[derive(Debug, Clone, PartialEq)]
enum Selection {
    /// Every frame.
    All,
    /// These stances (indices as `impulso stances` lists them), each its own trial.
    Stances(Vec<usize>),
    /// One window, s.
    Window(f64, f64),
}

/// `DIR`, `DIR#10,30`, `DIR#3-5,9` or `DIR@12.0:12.8`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    dir: PathBuf,
    selection: Selection,
}

fn parse_stances(list: &str) -> Option<Vec<usize>> {
    let mut out = Vec::new();
    for part in list.split(',') {
        let part = part.trim();
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
                if b < a {
                    return None;
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().ok()?),
        }
    }
    (!out.is_empty()).then_some(out)
}

impl std::str::FromStr for TrialSpec {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if let Some((dir, list)) = s.rsplit_once('#') {
            let stances = parse_stances(list).ok_or_else(|| {
                format!("'{s}': after '#' give stance indices, e.g. '#10,30' or '#3-5'")
            })?;
            return Ok(TrialSpec {
                dir: dir.into(),
                selection: Selection::Stances(stances),
            });
        }
        if let Some((dir, window)) = s.rsplit_once('@') {
            let parsed = window.split_once(':').and_then(|(a, b)| {
                Some((a.trim().parse::<f64>().ok()?, b.trim().parse::<f64>().ok()?))
            });
            return match parsed {
                Some((a, b)) if a.is_finite() && b.is_finite() && a < b => Ok(TrialSpec {
                    dir: dir.into(),
                    selection: Selection::Window(a, b),
                }),
                _ => Err(format!(
                    "'{s}': after '@' give a time window in seconds, e.g. '@12.0:12.8'"
                )),
            };
        }
        Ok(TrialSpec {
            dir: s.into(),
            selection: Selection::All,
        })
    }
}

static STOP: AtomicBool = AtomicBool::new(false);

/// How each calibration trial gets its excitations.
enum Drives {
    Emg(Option<EmgMapping>),
    Xp(PrimitiveSet, MtuMapping),
}

impl Drives {
    fn from_args(args: &Args) -> Result<Self> {
        if args.emg {
            return Ok(Drives::Emg(
                args.emg_mapping
                    .as_deref()
                    .map(crate::files::read_json)
                    .transpose()?,
            ));
        }
        let path = args
            .primitives
            .as_ref()
            .context("give --emg or --primitives")?;
        let (set, mapping) = crate::files::read_primitives(path, args.mapping.as_deref())?;
        Ok(Drives::Xp(set, mapping))
    }

    fn for_trial(&self, subject: &Subject, trial: &Trial) -> Result<Box<dyn ExcitationDrive>> {
        Ok(match self {
            Drives::Emg(mapping) => {
                let emg = trial
                    .emg
                    .clone()
                    .with_context(|| format!("trial {} has no emgFilt.sto", trial.name))?;
                let mapping = match mapping {
                    Some(m) => m.clone(),
                    None => EmgMapping::by_name(subject, emg.names())?,
                };
                Box::new(EmgDrive::new(subject, emg, &mapping)?)
            }
            Drives::Xp(set, mapping) => Box::new(XpStanceDrive::new(
                subject,
                set.clone(),
                mapping,
                trial.stances.clone(),
                OutsideStance::Hold,
            )?),
        })
    }
}

/// The windows a spec selects, with their names.
fn windows(
    spec: &TrialSpec,
    stem: &str,
    trial: &Trial,
    lead_in: f64,
) -> Result<Vec<(String, Window)>> {
    let window = |start, end, lead_in| Window {
        start,
        end,
        lead_in,
    };
    Ok(match &spec.selection {
        Selection::All => {
            let (start, end) = trial.angles.span().context("empty trial")?;
            vec![(stem.to_string(), window(start, end, 0.0))]
        }
        &Selection::Window(start, end) => {
            vec![(format!("{stem}@{start}:{end}"), window(start, end, lead_in))]
        }
        Selection::Stances(list) => list
            .iter()
            .map(|&i| {
                let s = trial.stances.get(i).with_context(|| {
                    format!(
                        "{}: stance {i} asked for, {} stances found (0 to {})",
                        spec.dir.display(),
                        trial.stances.len(),
                        trial.stances.len().saturating_sub(1)
                    )
                })?;
                Ok((format!("{stem}#{i}"), window(s.start, s.end, lead_in)))
            })
            .collect::<Result<_>>()?,
    })
}

/// Per-DOF agreement over the calibration trials: the mean over trials of RMSE, R², NRMSD.
#[derive(Debug, Clone, Serialize)]
struct DofMetrics {
    dof: String,
    rmse: f64,
    r2: f64,
    nrmsd: f64,
}

fn metrics(
    dofs: &[String],
    scores: &[TrialScore],
    predicted: &[Vec<Vec<f64>>],
) -> Result<Vec<DofMetrics>> {
    dofs.iter()
        .enumerate()
        .map(|(d, dof)| {
            let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
            for (score, p) in scores.iter().zip(predicted) {
                let e = score.experimental(d);
                a += rmse(&p[d], e)?;
                // A DOF no calibrated MTU spans predicts a constant 0: R² is undefined, 0.
                b += r_squared(&p[d], e).unwrap_or(0.0);
                c += nrmsd(&p[d], e)?;
            }
            let n = scores.len() as f64;
            Ok(DofMetrics {
                dof: dof.clone(),
                rmse: a / n,
                r2: b / n,
                nrmsd: c / n,
            })
        })
        .collect()
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    subject: String,
    trials: Vec<String>,
    dofs: &'a [String],
    settings: &'a CalibrationSettings,
    coordinates: usize,
    status: String,
    evaluations: u64,
    wall_time_s: f64,
    objective_before: f64,
    objective_after: f64,
    /// The geometry penalty `Σ w (k − 1)²` inside `objective_after` (absent without path
    /// scales).
    #[serde(skip_serializing_if = "Option::is_none")]
    geometry_penalty: Option<f64>,
    before: Vec<DofMetrics>,
    after: Vec<DofMetrics>,
    parameters: Vec<impulso_calibration::CoordinateReport>,
}

fn print_metrics(before: &[DofMetrics], after: &[DofMetrics]) -> Result<()> {
    let mut out = std::io::stdout().lock();
    for [dof, r, rr, q, qq, n, nn] in [
        ["DOF", "RMSE N·m", "", "R²", "", "NRMSD", ""],
        ["", "before", "after", "before", "after", "before", "after"],
    ] {
        writeln!(
            out,
            "  {dof:<20} {r:>10} {rr:>10}   {q:>6} {qq:>6}   {n:>6} {nn:>6}"
        )?;
    }
    for (b, a) in before.iter().zip(after) {
        let (dof, r, rr, q, qq, n, nn) = (&b.dof, b.rmse, a.rmse, b.r2, a.r2, b.nrmsd, a.nrmsd);
        writeln!(
            out,
            "  {dof:<20} {r:>10.2} {rr:>10.2}   {q:>6.3} {qq:>6.3}   {n:>6.3} {nn:>6.3}"
        )?;
    }
    Ok(())
}

fn settings(args: &Args) -> Result<CalibrationSettings> {
    let mut s = match &args.settings {
        Some(p) => crate::files::read_json(p)?,
        None => CalibrationSettings::recommended(),
    };
    s.anneal.max_evaluations = args.budget.unwrap_or(s.anneal.max_evaluations);
    s.seed = args.seed.unwrap_or(s.seed);
    s.chains = args.chains.unwrap_or(s.chains);
    if let Some(o) = args.objective {
        s.objective.kind = match o {
            Objective::Sartori2013 => ObjectiveKind::Sartori2013,
            Objective::Ceinms => ObjectiveKind::Ceinms,
        };
    }
    if args.no_cache {
        s.caching = Caching::Off;
    }
    if args.serial {
        s.parallelism = Parallelism::Serial;
    }
    Ok(s)
}

/// The trials of the command line, loaded, with the selection each calibrates on.
fn load_trials(specs: &[TrialSpec]) -> Result<Vec<(TrialSpec, String, Trial)>> {
    let detector = StanceDetector::default();
    specs
        .iter()
        .map(|spec| {
            let source = TrialSource::resolve(&spec.dir)?;
            let trial = source.load(&detector)?;
            ensure!(
                trial.moments.is_some(),
                "{}: no inverse-dynamics moments (id.sto in a trial folder, 'id' in a manifest)",
                source.given_as
            );
            // A manifest's window applies unless the argument chose frames itself.
            let mut spec = spec.clone();
            if let (Selection::All, Some((a, b))) = (&spec.selection, source.window) {
                spec.selection = Selection::Window(a, b);
            }
            Ok((spec, source.name, trial))
        })
        .collect()
}

/// The DOFs to calibrate: `asked`, or every DOF of the subject every trial has a moment for
/// (with a note naming the others).
fn calibrated_dofs(
    subject: &Subject,
    trials: &[(TrialSpec, String, Trial)],
    asked: Option<&Vec<String>>,
) -> Result<Vec<String>> {
    let has_moment = |d: &String| {
        trials.iter().all(|(_, _, t)| {
            t.moments
                .as_ref()
                .is_some_and(|m| m.column_index(d).is_some())
        })
    };
    let (dofs, skipped): (Vec<String>, Vec<String>) =
        subject.dofs.iter().cloned().partition(has_moment);
    let dofs = match asked {
        Some(d) => d.clone(),
        None => {
            if !skipped.is_empty() {
                writeln!(
                    std::io::stderr(),
                    "note: not calibrated (a trial's inverse dynamics has no moment for them): {}",
                    skipped.join(", ")
                )?;
            }
            dofs
        }
    };
    ensure!(
        !dofs.is_empty(),
        "no DOF of the subject has moments in every trial"
    );
    Ok(dofs)
}

/// Runs `impulso calibrate`.
pub fn run(args: Args) -> Result<()> {
    ensure!(
        args.lead_in.is_finite() && args.lead_in >= 0.0,
        "--lead-in must be >= 0 s"
    );
    ensure!(
        args.checkpoint_every.is_finite() && args.checkpoint_every > 0.0,
        "--checkpoint-every must be > 0 s"
    );
    let checkpoint_path = args.checkpoint.clone().unwrap_or_else(|| {
        let mut p = args.output.clone().into_os_string();
        p.push(".checkpoint.json");
        PathBuf::from(p)
    });
    // Outputs checked and claimed before any work: a second run on the same output (or
    // checkpoint) stops here instead of overwriting the first one's checkpoint.
    let _locks = claim_outputs(&args, &checkpoint_path)?;
    let mut subject = read_subject(&args.subject)?;
    if let Some(delay) = args.preset.electromechanical_delay() {
        subject.electromechanical_delay = delay;
    }
    let Setup {
        dofs,
        layout,
        names,
        scores,
        settings,
        mut calibration,
    } = setup(&args, &subject)?;
    let frames: usize = scores.iter().map(TrialScore::frames).sum();
    let resumed_at = args.resume.as_ref().map(|_| calibration.evaluations());
    print_header(
        &subject,
        &layout,
        names.len(),
        frames,
        &settings,
        resumed_at,
    )?;
    let start = layout.start();
    let before_value = calibration.evaluate(&start)?;
    let before = metrics(&dofs, &scores, &calibration.moments(&start)?)?;
    // Evaluations of earlier sessions (a resumed run): the rate printed is this session's.
    let evaluations_before = calibration.evaluations();
    let (outcome, wall) = anneal(&mut calibration, &settings, &args, &checkpoint_path)?;

    let after = metrics(&dofs, &scores, &calibration.moments(&outcome.best)?)?;
    let calibrated = layout.calibrated_subject(&outcome.best, &subject)?;
    write_subject(&args, &checkpoint_path, &calibrated)?;
    let report = Report {
        subject: subject.name.clone(),
        trials: names,
        dofs: &dofs,
        settings: &settings,
        coordinates: layout.len(),
        status: format!("{:?}", outcome.status),
        evaluations: outcome.evaluations,
        wall_time_s: wall + calibration.elapsed_before(),
        objective_before: before_value,
        objective_after: outcome.best_value,
        geometry_penalty: layout
            .personalises_geometry()
            .then(|| layout.geometry_penalty(&layout.values(&outcome.best))),
        before,
        after,
        parameters: layout.describe(&outcome.best),
    };
    let this_session = report.evaluations.saturating_sub(evaluations_before);
    finish(
        &args,
        &checkpoint_path,
        &report,
        wall,
        this_session,
        calibration.elapsed_before(),
    )
}

/// The calibration the command line asks for, built (or resumed), with what `run` reports.
struct Setup {
    dofs: Vec<String>,
    layout: Layout,
    names: Vec<String>,
    scores: Vec<TrialScore>,
    settings: CalibrationSettings,
    calibration: Calibration<ModelTrial>,
}

/// The trials read, the DOFs chosen, the parameter set resolved and checked, the windows
/// added to a [`CalibrationProblem`] and its calibration built or resumed from `--resume`.
fn setup(args: &Args, subject: &Subject) -> Result<Setup> {
    let drives = Drives::from_args(args)?;
    let loaded = load_trials(&args.trials)?;
    let dofs = calibrated_dofs(subject, &loaded, args.dofs.as_ref())?;
    let set = match &args.parameters {
        Some(p) => crate::files::read_json::<ParameterSet>(p)?,
        None => args.preset.set(),
    };
    let mut settings = settings(args)?;
    let mut problem = CalibrationProblem::new(subject, &dofs).with_objective(settings.objective);
    let layout = problem.layout(&set)?;
    layout.check_plausible(subject)?;
    for (spec, stem, trial) in &loaded {
        for (name, window) in windows(spec, stem, trial, args.lead_in)? {
            let mut drive = drives.for_trial(subject, trial)?;
            problem.add_window(name, trial, window, drive.as_mut())?;
        }
    }
    let names = problem.names();
    let scores = problem.scores();
    let calibration = match &args.resume {
        Some(path) => {
            let checkpoint: Checkpoint = crate::files::read_json(path)?;
            let c = problem
                .resume(layout.clone(), checkpoint)
                .with_context(|| format!("resuming from {}", path.display()))?;
            settings = c.settings().clone();
            c
        }
        None => problem.calibration(layout.clone(), settings.clone())?,
    };
    Ok(Setup {
        dofs,
        layout,
        names,
        scores,
        settings,
        calibration,
    })
}

/// Writes the calibrated subject to `--output` (pointing at the checkpoint when that fails).
fn write_subject(args: &Args, checkpoint_path: &Path, calibrated: &Subject) -> Result<()> {
    atomic_write(&args.output, calibrated.to_json()?.as_bytes()).with_context(|| {
        if checkpoint_path.exists() {
            format!(
                "writing {} (the run is saved in the checkpoint {}: fix the output and \
                 continue with --resume {0})",
                args.output.display(),
                checkpoint_path.display()
            )
        } else {
            format!("writing {}", args.output.display())
        }
    })
}

/// Writes the report, prints the summary, removes the checkpoint of a finished run (or says
/// how to continue a stopped one).
fn finish(
    args: &Args,
    checkpoint_path: &Path,
    report: &Report<'_>,
    wall: f64,
    this_session: u64,
    elapsed_before: f64,
) -> Result<()> {
    let stopped = STOP.load(Ordering::Relaxed);
    // Every file is written before anything is printed: a closed stdout (`| head`) loses
    // nothing.
    if let Some(path) = &args.report {
        atomic_write(path, serde_json::to_string_pretty(report)?.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    print_summary(report, wall, this_session, elapsed_before)?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "wrote {}", args.output.display())?;
    if stopped {
        let checkpoint = checkpoint_path.display();
        writeln!(
            out,
            "stopped: the best subject so far is written; continue with --resume {checkpoint}"
        )?;
    } else if checkpoint_path.exists() {
        // Finished: the checkpoint has served.
        let _ = std::fs::remove_file(checkpoint_path);
    }
    if let Some(path) = &args.report {
        writeln!(out, "wrote {}", path.display())?;
    }
    if stopped {
        return Err(crate::Interrupted.into());
    }
    Ok(())
}

/// What is calibrated, on what, and how (and where a resumed run resumes).
fn print_header(
    subject: &Subject,
    layout: &Layout,
    trials: usize,
    frames: usize,
    settings: &CalibrationSettings,
    resumed_at: Option<u64>,
) -> Result<()> {
    let mut out = std::io::stdout().lock();
    let (mtus, dofs) = (layout.calibrated_mtus().len(), layout.dofs().join(", "));
    writeln!(
        out,
        "Calibrating {} ({mtus} MTUs) on {trials} trials ({frames} scored frames), DOFs {dofs}",
        subject.name
    )?;
    let resumed = resumed_at.map_or(String::new(), |e| format!("; resumed at {e} evaluations"));
    writeln!(
        out,
        "  {} coordinates; {:?} objective; {} chain(s) x {} evaluations; seed {}{resumed}",
        layout.len(),
        settings.objective.kind,
        settings.chains,
        settings.anneal.max_evaluations,
        settings.seed,
    )?;
    for &i in layout.clamped() {
        let label = &layout.coordinates()[i].label;
        writeln!(
            out,
            "  note: {label} started outside its bounds and was clamped"
        )?;
    }
    Ok(())
}

/// Runs `calibration` to its end, showing progress (unless `--quiet`), stopped cleanly by
/// Ctrl-C, saving a checkpoint every `--checkpoint-every` seconds; the outcome and the wall
/// time of this session, s.
fn anneal(
    calibration: &mut Calibration<ModelTrial>,
    settings: &CalibrationSettings,
    args: &Args,
    checkpoint_path: &Path,
) -> Result<(CalibrationOutcome, f64)> {
    static HANDLER: std::sync::Once = std::sync::Once::new();
    let mut installed = Ok(());
    HANDLER.call_once(|| installed = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed)));
    installed.context("installing the Ctrl-C handler")?;
    let bar = crate::files::progress_bar(
        settings.anneal.max_evaluations * settings.chains as u64,
        "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations, {msg}",
        "",
    );
    if args.quiet {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut on_progress = |p: &RunProgress| {
        bar.set_position(p.evaluations);
        bar.set_message(format!("best {:.5}, T {:.3e}", p.best_value, p.temperature));
    };
    let mut checkpoint_error: Option<anyhow::Error> = None;
    let mut on_checkpoint = |c: &Checkpoint| {
        let written = serde_json::to_string(c)
            .map_err(anyhow::Error::from)
            .and_then(|text| Ok(atomic_write(checkpoint_path, text.as_bytes())?));
        if let Err(e) = written {
            checkpoint_error.get_or_insert(e);
            STOP.store(true, Ordering::Relaxed);
        }
    };
    let started = Instant::now();
    let outcome = calibration.run(
        &mut RunControl::new()
            .with_stop(&STOP)
            .with_progress(&mut on_progress)
            .with_checkpoint(
                &mut on_checkpoint,
                Duration::from_secs_f64(args.checkpoint_every),
            ),
    )?;
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(e) = checkpoint_error {
        return Err(e.context(format!("writing {}", checkpoint_path.display())));
    }
    Ok((outcome, wall))
}

/// How the run ended, the objective and the per-DOF metrics before and after: `wall` s and
/// `evaluations` in this session, `earlier` s in earlier ones.
fn print_summary(report: &Report<'_>, wall: f64, evaluations: u64, earlier: f64) -> Result<()> {
    let mut out = std::io::stdout().lock();
    let rate = evaluations as f64 / wall.max(1e-9);
    let earlier = if earlier > 0.0 {
        format!("; {earlier:.2} s in earlier sessions")
    } else {
        String::new()
    };
    writeln!(
        out,
        "{} after {} evaluations in {wall:.2} s ({rate:.0} evaluations/s{earlier})",
        report.status, report.evaluations
    )?;
    let (before, after) = (report.objective_before, report.objective_after);
    writeln!(out, "objective {before:.5} -> {after:.5}")?;
    if let Some(penalty) = report.geometry_penalty {
        writeln!(
            out,
            "  of which geometry penalty {penalty:.5} (path scales kept near the model's geometry)"
        )?;
    }
    drop(out);
    print_metrics(&report.before, &report.after)?;
    let at_bound = report.parameters.iter().filter(|r| r.at_bound).count();
    let n = report.parameters.len();
    writeln!(
        std::io::stdout(),
        "{at_bound} of {n} coordinates ended on a bound"
    )?;
    Ok(())
}

/// Checks the outputs (the subject, the checkpoint, the report) before any work and locks
/// the subject and the checkpoint for this run.
fn claim_outputs(args: &Args, checkpoint: &Path) -> Result<Vec<OutputLock>> {
    let trial_dirs: Vec<&Path> = args.trials.iter().map(|t| t.dir.as_path()).collect();
    let mut inputs: Vec<&Path> = vec![args.subject.as_path()];
    inputs.extend(trial_dirs);
    inputs.extend(
        [
            &args.emg_mapping,
            &args.primitives,
            &args.mapping,
            &args.parameters,
            &args.settings,
        ]
        .into_iter()
        .filter_map(|p| p.as_deref()),
    );
    if let Some(report) = &args.report {
        crate::files::output_file(report, OutputFormat::Json, &inputs)?;
    }
    // The checkpoint may be the one resumed from: that is not an input it must differ from.
    crate::files::output_file(checkpoint, OutputFormat::Json, &inputs)?;
    if let Some(resume) = &args.resume {
        inputs.push(resume);
    }
    crate::files::output_file(&args.output, OutputFormat::Json, &inputs)?;
    Ok(vec![
        OutputLock::acquire(&args.output)?,
        OutputLock::acquire(checkpoint)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trial_specs() {
        let s: TrialSpec = "fixtures/walk36#10,30".parse().unwrap();
        assert_eq!(s.dir, PathBuf::from("fixtures/walk36"));
        assert_eq!(s.selection, Selection::Stances(vec![10, 30]));
        let s: TrialSpec = "walk36#3-5,9".parse().unwrap();
        assert_eq!(s.selection, Selection::Stances(vec![3, 4, 5, 9]));
        let s: TrialSpec = "a/b@12.0:12.8".parse().unwrap();
        assert_eq!(s.selection, Selection::Window(12.0, 12.8));
        let s: TrialSpec = "a/walk36".parse().unwrap();
        assert_eq!(s.selection, Selection::All);
        for bad in ["w#", "w#x", "w#5-3", "w@1", "w@2:1", "w@a:b"] {
            assert!(bad.parse::<TrialSpec>().is_err(), "{bad}");
        }
    }

    fn args(dir: &Path, subject: &Path, name: &str) -> Args {
        let trials = ["walk36#10", "run81#30"]
            .iter()
            .map(|t| {
                format!(
                    "{}/fixtures/ceinmsrt-lowerlimb/{t}",
                    env!("CARGO_MANIFEST_DIR").to_owned() + "/../.."
                )
                .parse()
                .unwrap()
            })
            .collect();
        Args {
            subject: subject.to_path_buf(),
            trials,
            emg: true,
            emg_mapping: None,
            primitives: None,
            mapping: None,
            output: dir.join(format!("{name}.json")),
            dofs: None,
            parameters: None,
            preset: Preset::Paper,
            budget: Some(3000),
            seed: Some(3),
            chains: None,
            objective: None,
            settings: None,
            lead_in: 0.3,
            no_cache: false,
            serial: false,
            resume: None,
            checkpoint: Some(dir.join("checkpoint.json")),
            checkpoint_every: 3600.0,
            report: Some(dir.join(format!("{name}.report.json"))),
            quiet: true,
        }
    }

    /// The whole command on the fixture (a 3-MTU ankle subject, two stances): a run
    /// interrupted as by Ctrl-C writes the best subject and a checkpoint, and `--resume`
    /// finishes it with exactly the result of an uninterrupted run.
    #[test]
    fn interrupted_and_resumed_equals_uninterrupted() {
        let dir = tempfile::tempdir().unwrap();
        let osim = impulso_osim::Model::from_file(
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../fixtures/models/gait2392_thelen2003muscle.osim"),
        )
        .unwrap();
        let options = impulso_model::OsimSubjectOptions {
            dofs: vec!["ankle_angle_r".into()],
            muscles: ["soleus_r", "tib_ant_r", "med_gas_r"]
                .map(String::from)
                .to_vec(),
            ..Default::default()
        };
        let (subject, _) = impulso_model::subject_from_osim(&osim, &options, &|_, _| {}).unwrap();
        let subject_path = dir.path().join("subject.json");
        std::fs::write(&subject_path, subject.to_json().unwrap()).unwrap();

        run(args(dir.path(), &subject_path, "whole")).unwrap();
        let report = |name: &str| -> serde_json::Value {
            serde_json::from_str(
                &std::fs::read_to_string(dir.path().join(format!("{name}.report.json"))).unwrap(),
            )
            .unwrap()
        };
        let whole = report("whole");
        assert_eq!(whole["evaluations"], 3000);
        assert!(
            whole["objective_after"].as_f64().unwrap()
                < whole["objective_before"].as_f64().unwrap()
        );
        assert!(!dir.path().join("checkpoint.json").exists());

        // Interrupted at once (the flag Ctrl-C raises): stops after the first slice.
        STOP.store(true, Ordering::Relaxed);
        let err = run(args(dir.path(), &subject_path, "part")).unwrap_err();
        STOP.store(false, Ordering::Relaxed);
        assert!(err.to_string().contains("interrupted"), "{err}");
        assert!(report("part")["evaluations"].as_u64().unwrap() < 3000);
        Subject::from_json(&std::fs::read_to_string(dir.path().join("part.json")).unwrap())
            .unwrap();
        let mut resume = args(dir.path(), &subject_path, "resumed");
        resume.resume = Some(dir.path().join("checkpoint.json"));
        run(resume).unwrap();
        let resumed = report("resumed");
        assert_eq!(resumed["evaluations"], 3000);
        assert_eq!(resumed["objective_after"], whole["objective_after"]);
        assert_eq!(resumed["parameters"], whole["parameters"]);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("resumed.json")).unwrap(),
            std::fs::read_to_string(dir.path().join("whole.json")).unwrap()
        );

        // --preset personalised: a path scale per MTU, in the report and in the subject file,
        // which reads back (validated) and gives the trial geometry on its scaled splines.
        let mut personalised = args(dir.path(), &subject_path, "personalised");
        personalised.preset = Preset::Personalised;
        run(personalised).unwrap();
        let scales: Vec<f64> = report("personalised")["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["label"].as_str().unwrap().starts_with("path_scale["))
            .map(|p| p["value"].as_f64().unwrap())
            .collect();
        assert_eq!(scales.len(), 3);
        // The geometry penalty is reported: w Σ (k − 1)² with the default w = 10; absent
        // from a run without path scales.
        let penalty: f64 = scales.iter().map(|k| 10.0 * (k - 1.0).powi(2)).sum();
        let reported = report("personalised")["geometry_penalty"].as_f64().unwrap();
        assert!(
            (reported - penalty).abs() <= 1e-12 * penalty.max(1.0),
            "{reported} {penalty}"
        );
        assert!(report("whole").get("geometry_penalty").is_none());
        let written = Subject::from_json(
            &std::fs::read_to_string(dir.path().join("personalised.json")).unwrap(),
        )
        .unwrap();
        for (m, k) in scales.iter().enumerate() {
            assert_eq!(written.path_scale(m), *k);
        }
        assert!(!written.path_scales.is_empty());
        let trial = impulso_io::load_trial(
            "walk36",
            &impulso_io::TrialFiles::ceinms_rt(
                PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                    .join("../../fixtures/ceinmsrt-lowerlimb/walk36"),
            ),
            &impulso_core::StanceDetector::default(),
        )
        .unwrap();
        let angles = trial.angles.slice(0, 20);
        let own = impulso_model::TrialGeometry::from_angles(&subject, &angles).unwrap();
        let scaled = impulso_model::TrialGeometry::from_angles(&written, &angles).unwrap();
        for (m, k) in scales.iter().enumerate() {
            let (a, b) = (own.mtu_length(m)[5], scaled.mtu_length(m)[5]);
            assert!((b - k * a).abs() < 1e-12, "{a} {b}");
        }
    }

    /// `--preset` is a closed set, and cannot be combined with `--parameters`.
    #[test]
    fn presets_are_named_and_exclusive_with_a_parameter_file() {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            args: Args,
        }
        use clap::Parser;
        let base = [
            "impulso",
            "--subject",
            "s.json",
            "--trials",
            "t",
            "--emg",
            "-o",
            "o.json",
        ];
        let parse =
            |extra: &[&str]| Cli::try_parse_from(base.iter().chain(extra)).map(|c| c.args.preset);
        assert_eq!(parse(&[]).unwrap(), Preset::Paper);
        assert_eq!(
            parse(&["--preset", "personalised"]).unwrap(),
            Preset::Personalised
        );
        assert!(parse(&["--preset", "scaled"]).is_err());
        assert!(parse(&["--preset", "paper", "--parameters", "p.json"]).is_err());
        assert_eq!(
            Preset::Personalised
                .set()
                .parameters
                .last()
                .map(|p| p.quantity),
            Some(impulso_calibration::Quantity::PathScale)
        );
    }
}
