//! Running a calibration: settings, parallel annealing chains, progress, stop, checkpoint and
//! resume.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use impulso_anneal::{AnnealError, AnnealParams, Annealer, Objective, Status, StepEvent};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{CalibrationError, Result};
use crate::layout::Layout;
use crate::objective::{Caching, CalibrationObjective, Parallelism, TrialModel};
use crate::score::{ObjectiveSettings, TrialScore};

/// Everything about a calibration run that is not the subject, the trials or the parameter
/// set, unchecked (checked by [`Calibration::new`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CalibrationSettings {
    /// The annealer's settings (Corana 1987 / Goffe 1994): `T0`, `r_T`, `N_S`, `N_T`, `ε`,
    /// `N_ε`, the evaluation budget (per chain) and the initial steps.
    pub anneal: AnnealParams,
    /// The seed: the same seed gives the same run.
    pub seed: u64,
    /// Independent annealing chains run side by side (each from the same start, each with
    /// its own random stream and the whole budget); the best result wins. 1 is the paper's
    /// single annealer.
    pub chains: usize,
    /// The objective function.
    pub objective: ObjectiveSettings,
    /// Whether evaluations re-simulate only the MTUs a move changes.
    pub caching: Caching,
    /// How one evaluation uses the cores.
    pub parallelism: Parallelism,
}

impl CalibrationSettings {
    /// The defaults of this crate: the paper's objective, one chain, caching, trials in
    /// parallel, and annealing at `T0 = 1`, `r_T = 0.5`, `N_S = 10`, `N_T = 2`, `ε = 1e-4`,
    /// `N_ε = 3` with a budget of 100 000 evaluations. On the fixture's full problem (34 MTUs,
    /// 6 DOFs, 6 stances, 181 coordinates) this converges after about 83 000 evaluations to
    /// the objective that schedules 17 times longer reach (`docs/calibration.md`).
    pub fn recommended() -> Self {
        CalibrationSettings {
            anneal: AnnealParams {
                initial_temperature: 1.0,
                temperature_reduction: 0.5,
                cycles_per_step_adjustment: 10,
                step_adjustments_per_temperature: 2,
                tolerance: 1e-4,
                tolerance_temperatures: 3,
                max_evaluations: 100_000,
                ..AnnealParams::default()
            },
            seed: 1,
            chains: 1,
            objective: ObjectiveSettings::default(),
            caching: Caching::PerMtu,
            parallelism: Parallelism::Trials,
        }
    }

    fn check(&self) -> Result<()> {
        self.anneal.clone().check()?;
        self.objective.check()?;
        if self.chains == 0 || self.chains > 1024 {
            return Err(CalibrationError::setting(
                "chains",
                self.chains,
                "must be in 1..=1024",
            ));
        }
        Ok(())
    }
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        Self::recommended()
    }
}

/// Everything needed to continue a run exactly where it was saved. Plain serde data: write it
/// with `serde_json` (feature `float_roundtrip`) to get it back bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version of this structure.
    pub version: u32,
    /// A digest of the problem (layout, trials, settings) the checkpoint belongs to.
    pub fingerprint: String,
    /// The run's settings.
    pub settings: CalibrationSettings,
    /// Every chain's whole state.
    pub chains: Vec<Annealer>,
    /// Wall time spent before this checkpoint, s (summed over resumed sessions).
    pub elapsed_seconds: f64,
}

const CHECKPOINT_VERSION: u32 = 1;

/// A progress report, made between slices of evaluations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunProgress {
    /// Evaluations so far, all chains together.
    pub evaluations: u64,
    /// The budget, all chains together.
    pub max_evaluations: u64,
    /// The best value so far, over all chains.
    pub best_value: f64,
    /// The temperature of the chain holding the best value.
    pub temperature: f64,
    /// Temperatures completed by that chain.
    pub temperatures_done: u64,
    /// Chains still running.
    pub running_chains: usize,
}

/// How a run is watched and stopped. Every part is optional.
#[derive(Default)]
pub struct RunControl<'a> {
    stop: Option<&'a AtomicBool>,
    progress: Option<&'a mut dyn FnMut(&RunProgress)>,
    checkpoint: Option<(CheckpointSink<'a>, Duration)>,
}

/// Where checkpoints go.
type CheckpointSink<'a> = &'a mut dyn FnMut(&Checkpoint);

impl<'a> RunControl<'a> {
    /// Nothing watched.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stops the run cleanly (status [`Status::Stopped`], state kept) when `flag` becomes
    /// true; checked before every evaluation.
    pub fn with_stop(mut self, flag: &'a AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Calls `callback` a few times per second.
    pub fn with_progress(mut self, callback: &'a mut dyn FnMut(&RunProgress)) -> Self {
        self.progress = Some(callback);
        self
    }

    /// Calls `callback` with a [`Checkpoint`] every `interval` of wall time, and once more
    /// when the run returns.
    pub fn with_checkpoint(
        mut self,
        callback: &'a mut dyn FnMut(&Checkpoint),
        interval: Duration,
    ) -> Self {
        self.checkpoint = Some((callback, interval));
        self
    }

    fn stopped(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

/// What a run returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationOutcome {
    /// [`Status::Stopped`] if the run was stopped; otherwise the status of the best chain.
    pub status: Status,
    /// The best point found (the optimiser's coordinates, see [`Layout`]).
    pub best: Vec<f64>,
    /// Its objective value.
    pub best_value: f64,
    /// The chain that found it.
    pub best_chain: usize,
    /// Evaluations, all chains together (across resumed sessions).
    pub evaluations: u64,
    /// Each chain's own outcome.
    pub chains: Vec<impulso_anneal::Outcome>,
}

struct Chain<T: TrialModel> {
    annealer: Annealer,
    objective: CalibrationObjective<T>,
    restart_pending: bool,
}

impl<T: TrialModel> Chain<T> {
    /// Up to `n` evaluations; stops early on the flag or when the chain is done.
    fn advance(&mut self, n: u64, stop: Option<&AtomicBool>) -> Result<()> {
        if self.annealer.finished().is_some() {
            return Ok(());
        }
        if self.restart_pending {
            if let Some((current, _)) = self.annealer.current() {
                let current = current.to_vec();
                self.objective.restarted(&current);
            }
            self.restart_pending = false;
        }
        for _ in 0..n {
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                break;
            }
            match self.annealer.step(&mut self.objective) {
                Ok(StepEvent::Finished(_)) => break,
                Ok(_) => {}
                Err(e) => {
                    return Err(match (e, self.objective.take_error()) {
                        (AnnealError::NonFiniteObjective { .. }, Some(model)) => model,
                        (e, _) => e.into(),
                    });
                }
            }
        }
        Ok(())
    }

    fn best_value(&self) -> f64 {
        self.annealer.best().map_or(f64::INFINITY, |(_, v)| v)
    }
}

/// A calibration in progress: one or more annealing chains, each with its own cached
/// objective over the same trials.
pub struct Calibration<T: TrialModel> {
    settings: CalibrationSettings,
    fingerprint: String,
    chains: Vec<Chain<T>>,
    layout: Layout,
    elapsed_before: f64,
}

/// Evaluations per chain between two looks at the clock, the flag and the callbacks.
const SLICE: u64 = 64;

impl<T: TrialModel + Clone> Calibration<T> {
    /// A new run of `layout` over `trials` (each trial with its scoring, same order).
    pub fn new(
        layout: Layout,
        trials: Vec<(T, TrialScore)>,
        settings: CalibrationSettings,
    ) -> Result<Self> {
        settings.check()?;
        let anneal = settings.anneal.clone().check()?;
        let start = layout.start();
        let chains = (0..settings.chains)
            .map(|c| {
                Ok(Chain {
                    annealer: Annealer::chain(
                        &anneal,
                        layout.bounds()?,
                        &start,
                        settings.seed,
                        c as u64,
                    )?,
                    objective: Self::objective(&layout, &trials, &settings)?,
                    restart_pending: false,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Calibration {
            fingerprint: fingerprint(&layout, &trials, &settings),
            settings,
            chains,
            layout,
            elapsed_before: 0.0,
        })
    }

    /// Continues the run saved in `checkpoint`, which must have been made for the same layout,
    /// trials and settings (its settings are used).
    pub fn resume(
        layout: Layout,
        trials: Vec<(T, TrialScore)>,
        checkpoint: Checkpoint,
    ) -> Result<Self> {
        if checkpoint.version != CHECKPOINT_VERSION {
            return Err(CalibrationError::CheckpointMismatch {
                reason: format!(
                    "it is in format version {}, this program reads version {CHECKPOINT_VERSION}",
                    checkpoint.version
                ),
            });
        }
        let settings = checkpoint.settings;
        settings.check()?;
        let expected = fingerprint(&layout, &trials, &settings);
        if checkpoint.fingerprint != expected {
            return Err(CalibrationError::CheckpointMismatch {
                reason: "it belongs to another calibration (the subject, the trials, the \
                         parameter set or the settings differ from the run that wrote it)"
                    .into(),
            });
        }
        if checkpoint.chains.len() != settings.chains {
            return Err(CalibrationError::CheckpointMismatch {
                reason: format!(
                    "it holds {} chains, but the settings saved with it say {}",
                    checkpoint.chains.len(),
                    settings.chains
                ),
            });
        }
        let chains = checkpoint
            .chains
            .into_iter()
            .map(|annealer| {
                if annealer.bounds().len() != layout.len() {
                    return Err(CalibrationError::CheckpointMismatch {
                        reason: "a saved chain searches another number of coordinates than this \
                                 calibration has"
                            .into(),
                    });
                }
                Ok(Chain {
                    annealer,
                    objective: Self::objective(&layout, &trials, &settings)?,
                    restart_pending: true,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Calibration {
            fingerprint: expected,
            settings,
            chains,
            layout,
            elapsed_before: checkpoint.elapsed_seconds,
        })
    }

    fn objective(
        layout: &Layout,
        trials: &[(T, TrialScore)],
        settings: &CalibrationSettings,
    ) -> Result<CalibrationObjective<T>> {
        CalibrationObjective::new(
            layout.clone(),
            trials.to_vec(),
            settings.caching,
            settings.parallelism,
        )
    }
}

impl<T: TrialModel> Calibration<T> {
    /// The settings in use.
    pub fn settings(&self) -> &CalibrationSettings {
        &self.settings
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The state to save now.
    pub fn checkpoint(&self, elapsed_this_session: Duration) -> Checkpoint {
        Checkpoint {
            version: CHECKPOINT_VERSION,
            fingerprint: self.fingerprint.clone(),
            settings: self.settings.clone(),
            chains: self.chains.iter().map(|c| c.annealer.clone()).collect(),
            elapsed_seconds: self.elapsed_before + elapsed_this_session.as_secs_f64(),
        }
    }

    /// Wall time of the sessions before this one (from the checkpoint), s.
    pub fn elapsed_before(&self) -> f64 {
        self.elapsed_before
    }

    /// Evaluations so far, all chains together.
    pub fn evaluations(&self) -> u64 {
        self.chains.iter().map(|c| c.annealer.evaluations()).sum()
    }

    /// The objective at `x` (computed from scratch on chain 0's objective, whose state it does
    /// not disturb).
    pub fn evaluate(&mut self, x: &[f64]) -> Result<f64> {
        let objective = &mut self.chains[0].objective;
        let v = objective.evaluate(x, None);
        match objective.take_error() {
            Some(e) => Err(e),
            None => Ok(v),
        }
    }

    /// The predicted moments at `x`, `[trial][dof][scored frame]`.
    pub fn moments(&mut self, x: &[f64]) -> Result<Vec<Vec<Vec<f64>>>> {
        self.chains[0].objective.moments(x)
    }

    /// Runs until every chain has converged or spent its budget, or until the stop flag.
    /// Can be called again after a stop.
    pub fn run(&mut self, control: &mut RunControl<'_>) -> Result<CalibrationOutcome> {
        let session = Instant::now();
        let mut last_checkpoint = Instant::now();
        let mut last_progress: Option<Instant> = None;
        loop {
            let stop = control.stop;
            let result: Result<()> = if self.chains.len() == 1 {
                self.chains[0].advance(SLICE, stop)
            } else {
                self.chains
                    .par_iter_mut()
                    .map(|c| c.advance(SLICE, stop))
                    .collect::<Vec<_>>()
                    .into_iter()
                    .collect()
            };
            result?;
            let done = self.chains.iter().all(|c| c.annealer.finished().is_some());
            let stopped = !done && control.stopped();
            let progress_due =
                done || stopped || last_progress.is_none_or(|t| t.elapsed() >= PROGRESS_EVERY);
            if let Some(cb) = control.progress.as_mut()
                && progress_due
            {
                cb(&self.progress());
                last_progress = Some(Instant::now());
            }
            let checkpoint_due = control
                .checkpoint
                .as_ref()
                .is_some_and(|(_, every)| last_checkpoint.elapsed() >= *every);
            if checkpoint_due || ((done || stopped) && control.checkpoint.is_some()) {
                let cp = self.checkpoint(session.elapsed());
                if let Some((cb, _)) = control.checkpoint.as_mut() {
                    cb(&cp);
                }
                last_checkpoint = Instant::now();
            }
            if done || stopped {
                return Ok(self.outcome(stopped));
            }
        }
    }

    fn progress(&self) -> RunProgress {
        let best = self.best_chain();
        let a = &self.chains[best].annealer;
        RunProgress {
            evaluations: self.evaluations(),
            max_evaluations: self.settings.anneal.max_evaluations * self.chains.len() as u64,
            best_value: self.chains[best].best_value(),
            temperature: a.temperature(),
            temperatures_done: a.temperatures_done(),
            running_chains: self
                .chains
                .iter()
                .filter(|c| c.annealer.finished().is_none())
                .count(),
        }
    }

    fn best_chain(&self) -> usize {
        let mut best = 0;
        for (i, c) in self.chains.iter().enumerate() {
            if c.best_value() < self.chains[best].best_value() {
                best = i;
            }
        }
        best
    }

    fn outcome(&self, stopped: bool) -> CalibrationOutcome {
        let best_chain = self.best_chain();
        let chains: Vec<impulso_anneal::Outcome> = self
            .chains
            .iter()
            .map(|c| {
                let a = &c.annealer;
                let (best, best_value) = a.best().map_or_else(
                    || (self.layout.start(), f64::INFINITY),
                    |(b, v)| (b.to_vec(), v),
                );
                impulso_anneal::Outcome {
                    status: a.finished().unwrap_or(Status::Stopped),
                    best,
                    best_value,
                    evaluations: a.evaluations(),
                    temperatures: a.temperatures_done(),
                    temperature: a.temperature(),
                }
            })
            .collect();
        let b = &chains[best_chain];
        CalibrationOutcome {
            status: if stopped { Status::Stopped } else { b.status },
            best: b.best.clone(),
            best_value: b.best_value,
            best_chain,
            evaluations: self.evaluations(),
            chains,
        }
    }
}

/// How often progress is reported.
const PROGRESS_EVERY: Duration = Duration::from_millis(200);

/// FNV-1a, 64 bits: a stable digest (the same on every platform and Rust version).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.bytes(s.as_bytes());
    }
}

fn fingerprint<T: TrialModel>(
    layout: &Layout,
    trials: &[(T, TrialScore)],
    settings: &CalibrationSettings,
) -> String {
    let mut h = Fnv::new();
    for c in layout.coordinates() {
        h.str(&c.label);
        h.u64(c.members.len() as u64);
        for &m in &c.members {
            h.u64(m as u64);
        }
        h.u64(u64::from(c.relative));
        for v in [c.lower, c.upper, c.start] {
            h.f64(v);
        }
    }
    for (name, values) in layout.mtu_names().iter().zip(layout.initial_values()) {
        h.str(name);
        values.iter().for_each(|&v| h.f64(v));
    }
    layout.dofs().iter().for_each(|d| h.str(d));
    for (model, score) in trials {
        h.str(model.name());
        h.u64(score.frames() as u64);
        for d in 0..score.dofs() {
            score.experimental(d).iter().for_each(|&v| h.f64(v));
        }
    }
    let a = &settings.anneal;
    for v in [
        a.initial_temperature,
        a.temperature_reduction,
        a.step_adjustment_factor,
        a.tolerance,
    ] {
        h.f64(v);
    }
    for v in [
        a.cycles_per_step_adjustment as u64,
        a.step_adjustments_per_temperature as u64,
        a.tolerance_temperatures as u64,
        a.max_evaluations,
        settings.seed,
        settings.chains as u64,
    ] {
        h.u64(v);
    }
    // Caching and parallelism change the speed, never the numbers: they are left out.
    h.str(&format!("{:?}{:?}", settings.objective, a.initial_steps));
    format!("{:016x}", h.0)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::AtomicU64;

    use super::*;
    use crate::toy;

    fn problem() -> (Layout, Vec<(toy::Toy, TrialScore)>) {
        let layout = toy::layout();
        let mut truth = layout.start();
        truth[0] = -0.7;
        truth[3] = -1.7;
        let n = truth.len();
        truth[n - 2] = 1.4;
        let trials = toy::trials(
            &layout,
            &truth,
            ObjectiveSettings::default(),
            &Arc::new(AtomicU64::new(0)),
        );
        (layout, trials)
    }

    fn settings(chains: usize, budget: u64) -> CalibrationSettings {
        let mut s = CalibrationSettings::recommended();
        s.chains = chains;
        s.anneal.max_evaluations = budget;
        s.anneal.initial_temperature = 0.5;
        s.seed = 7;
        s
    }

    #[test]
    fn resume_after_interrupt_equals_an_uninterrupted_run() {
        for chains in [1, 2] {
            let (layout, trials) = problem();
            let mut whole =
                Calibration::new(layout.clone(), trials.clone(), settings(chains, 1500)).unwrap();
            let uninterrupted = whole.run(&mut RunControl::new()).unwrap();
            assert_eq!(uninterrupted.status, Status::BudgetExhausted);
            assert_eq!(uninterrupted.evaluations, 1500 * chains as u64);

            // Stopped after the first slice, saved as JSON, resumed in a fresh calibration.
            let stop = AtomicBool::new(false);
            let mut saved = None;
            let mut first =
                Calibration::new(layout.clone(), trials.clone(), settings(chains, 1500)).unwrap();
            let mut on_progress = |_: &RunProgress| stop.store(true, Ordering::Relaxed);
            let mut on_checkpoint =
                |c: &Checkpoint| saved = Some(serde_json::to_string(c).unwrap());
            let part = first
                .run(
                    &mut RunControl::new()
                        .with_stop(&stop)
                        .with_progress(&mut on_progress)
                        .with_checkpoint(&mut on_checkpoint, Duration::from_secs(3600)),
                )
                .unwrap();
            assert_eq!(part.status, Status::Stopped);
            assert!(part.evaluations < 1500 * chains as u64);
            let checkpoint: Checkpoint = serde_json::from_str(&saved.unwrap()).unwrap();
            let mut resumed =
                Calibration::resume(layout.clone(), trials.clone(), checkpoint).unwrap();
            let rest = resumed.run(&mut RunControl::new()).unwrap();
            assert_eq!(rest, uninterrupted, "chains = {chains}");
        }
    }

    #[test]
    fn a_checkpoint_of_another_problem_is_refused() {
        let (layout, trials) = problem();
        let calibration =
            Calibration::new(layout.clone(), trials.clone(), settings(1, 100)).unwrap();
        let mut cp = calibration.checkpoint(Duration::ZERO);
        cp.settings.seed = 8;
        let err = Calibration::resume(layout.clone(), trials.clone(), cp)
            .err()
            .unwrap();
        assert!(
            matches!(err, CalibrationError::CheckpointMismatch { .. }),
            "{err}"
        );
        let mut other = trials.clone();
        other.pop();
        let cp = calibration.checkpoint(Duration::ZERO);
        assert!(Calibration::resume(layout, other, cp).is_err());
    }

    #[test]
    fn calibration_finds_the_truth_of_the_toy() {
        let (layout, trials) = problem();
        let mut s = settings(2, 40_000);
        s.anneal.initial_temperature = 1.0;
        let mut c = Calibration::new(layout.clone(), trials, s).unwrap();
        let before = c.evaluate(&layout.start()).unwrap();
        let out = c.run(&mut RunControl::new()).unwrap();
        assert!(layout.bounds().unwrap().contains(&out.best));
        assert!(
            out.best_value < 0.05 * before,
            "{} vs {before}",
            out.best_value
        );
        assert_eq!(
            out.evaluations,
            out.chains.iter().map(|c| c.evaluations).sum::<u64>()
        );
        assert_eq!(
            out.best_value,
            out.chains
                .iter()
                .map(|c| c.best_value)
                .fold(f64::INFINITY, f64::min)
        );
    }

    #[test]
    fn invalid_settings_name_the_field() {
        let (layout, trials) = problem();
        let mut s = settings(0, 100);
        let err = Calibration::new(layout.clone(), trials.clone(), s.clone())
            .err()
            .unwrap();
        assert!(err.to_string().contains("chains"), "{err}");
        s.chains = 1;
        s.anneal.temperature_reduction = 1.0;
        let err = Calibration::new(layout, trials, s).err().unwrap();
        assert!(err.to_string().contains("temperature_reduction"), "{err}");
    }
}
