//! The annealer itself: Corana et al. (1987) as coded by Goffe, Ferrier & Rogers (1994), kept
//! as an explicit state that advances one evaluation at a time, so that it can be stopped,
//! saved and resumed anywhere.

use std::sync::atomic::{AtomicBool, Ordering};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::bounds::Bounds;
use crate::error::{AnnealError, Result};
use crate::objective::Objective;
use crate::settings::AnnealSettings;

/// How a run ended (or paused).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The last `N_ε` end-of-temperature values agree within `ε`, with each other and with
    /// the best value (Goffe's IER = 0).
    Converged,
    /// The evaluation budget is spent (Goffe's IER = 1).
    BudgetExhausted,
    /// The stop flag was raised; [`Annealer::run`] can be called again to go on.
    Stopped,
}

/// Where the search stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Phase {
    /// The starting point has not been evaluated yet.
    Start,
    /// Trying moves.
    Running,
    /// Done for good (converged or out of budget).
    Finished(Status),
}

/// Counts of the moves tried, as Goffe prints them after every temperature.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MoveCounts {
    /// Moves that did not increase the objective (always accepted).
    pub downhill: u64,
    /// Moves that increased it and passed the Metropolis test.
    pub uphill_accepted: u64,
    /// Moves that increased it and failed the Metropolis test.
    pub rejected: u64,
    /// Moves that fell outside the bounds and were redrawn uniformly inside them.
    pub out_of_bounds: u64,
    /// Moves that found a new best point.
    pub new_best: u64,
}

impl MoveCounts {
    /// Accepted moves over all moves (0 when none was tried).
    pub fn acceptance_ratio(&self) -> f64 {
        let accepted = self.downhill + self.uphill_accepted;
        let all = accepted + self.rejected;
        if all == 0 {
            0.0
        } else {
            accepted as f64 / all as f64
        }
    }

    fn add(&mut self, other: &MoveCounts) {
        self.downhill += other.downhill;
        self.uphill_accepted += other.uphill_accepted;
        self.rejected += other.rejected;
        self.out_of_bounds += other.out_of_bounds;
        self.new_best += other.new_best;
    }
}

/// The whole optimiser state: settings, bounds, random generator, points, step lengths,
/// counters and the position in the `N_T × N_S × n` loop. Serialised as is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct State {
    settings: AnnealSettings,
    bounds: Bounds,
    rng: ChaCha8Rng,
    phase: Phase,
    /// `X`, the current point.
    current: Vec<f64>,
    /// `F`, its value (meaningless before the first evaluation).
    current_value: f64,
    /// `XOPT`, the best point so far.
    best: Vec<f64>,
    /// `FOPT`, its value.
    best_value: f64,
    /// `VM`, the step lengths.
    steps: Vec<f64>,
    /// `NACP`, accepted moves of each coordinate since the last step adjustment.
    accepted_moves: Vec<u64>,
    /// `T`.
    temperature: f64,
    /// Temperatures completed.
    temperatures_done: u64,
    /// `M`: step adjustments done at this temperature (0..N_T).
    adjustment: usize,
    /// `J`: cycles done since the last step adjustment (0..N_S).
    cycle: usize,
    /// `H`: the coordinate moved next (0..n).
    coordinate: usize,
    /// `FSTAR`: the values `F` at the end of the last temperatures, most recent first.
    recent_final_values: Vec<f64>,
    /// Calls of the objective so far.
    evaluations: u64,
    /// Moves tried at the current temperature.
    this_temperature: MoveCounts,
    /// Moves tried at the last completed temperature.
    last_temperature: MoveCounts,
    /// Moves tried in all.
    total: MoveCounts,
}

/// What one call of [`Annealer::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepEvent {
    /// One evaluation, the search goes on.
    Evaluated,
    /// One evaluation that completed a temperature; the next one starts.
    TemperatureDone,
    /// The search is over (converged or out of budget); nothing was evaluated if it already
    /// was before the call.
    Finished(Status),
}

/// A snapshot for progress reports.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Calls of the objective so far.
    pub evaluations: u64,
    /// The evaluation budget.
    pub max_evaluations: u64,
    /// The current temperature.
    pub temperature: f64,
    /// Temperatures completed.
    pub temperatures_done: u64,
    /// The best value so far.
    pub best_value: f64,
    /// The best point so far.
    pub best: &'a [f64],
    /// The value at the current point.
    pub current_value: f64,
    /// Moves of the last completed temperature.
    pub last_temperature: MoveCounts,
}

/// What [`Annealer::run`] returns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Why the run returned.
    pub status: Status,
    /// The best point found.
    pub best: Vec<f64>,
    /// Its value.
    pub best_value: f64,
    /// Calls of the objective in all (across resumed runs).
    pub evaluations: u64,
    /// Temperatures completed.
    pub temperatures: u64,
    /// The temperature reached.
    pub temperature: f64,
}

/// How a run is watched and stopped: an optional stop flag, checked before every evaluation,
/// and an optional progress callback, called after every temperature and every
/// `report_every` evaluations.
///
/// ```
/// use std::sync::atomic::AtomicBool;
/// use impulso_anneal::Control;
/// let stop = AtomicBool::new(false);
/// let mut seen = 0u64;
/// let mut on_progress = |p: &impulso_anneal::Progress<'_>| seen = p.evaluations;
/// let control = Control::new().with_stop(&stop).with_progress(&mut on_progress, 1000);
/// # drop(control);
/// ```
#[derive(Default)]
pub struct Control<'a> {
    stop: Option<&'a AtomicBool>,
    progress: Option<&'a mut dyn FnMut(&Progress<'_>)>,
    report_every: u64,
}

impl<'a> Control<'a> {
    /// No stop flag, no reports.
    pub fn new() -> Self {
        Control::default()
    }

    /// Stops the run (status [`Status::Stopped`], state kept) when `flag` is true before an
    /// evaluation.
    pub fn with_stop(mut self, flag: &'a AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// Calls `callback` after every temperature and, when `report_every > 0`, after every
    /// `report_every` evaluations.
    pub fn with_progress(
        mut self,
        callback: &'a mut dyn FnMut(&Progress<'_>),
        report_every: u64,
    ) -> Self {
        self.progress = Some(callback);
        self.report_every = report_every;
        self
    }

    fn stop_requested(&self) -> bool {
        self.stop.is_some_and(|flag| flag.load(Ordering::Relaxed))
    }
}

/// A simulated-annealing search in progress (Corana et al. 1987; Goffe et al. 1994).
///
/// Serialise it (serde) at any point between evaluations and deserialise it later: the
/// resumed search makes exactly the same moves and returns exactly the same result as one
/// that was never stopped (JSON needs `serde_json`'s `float_roundtrip` feature for that).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "State")]
pub struct Annealer {
    state: State,
    /// The trial point `XP`, equal to `current` between evaluations.
    trial: Vec<f64>,
}

impl Serialize for Annealer {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.state.serialize(serializer)
    }
}

impl TryFrom<State> for Annealer {
    type Error = AnnealError;
    fn try_from(state: State) -> Result<Self> {
        state.validate()?;
        Ok(Annealer {
            trial: state.current.clone(),
            state,
        })
    }
}

impl State {
    fn validate(&self) -> Result<()> {
        let n = self.bounds.len();
        let bad = |what: String| Err(AnnealError::InvalidState(what));
        for (name, len) in [
            ("current", self.current.len()),
            ("best", self.best.len()),
            ("steps", self.steps.len()),
            ("accepted_moves", self.accepted_moves.len()),
        ] {
            if len != n {
                return bad(format!("{name} has {len} entries for {n} coordinates"));
            }
        }
        if !self.bounds.contains(&self.current) || !self.bounds.contains(&self.best) {
            return bad("a point lies outside the bounds".into());
        }
        if self.steps.iter().any(|s| !(s.is_finite() && *s >= 0.0)) {
            return bad("a step length is negative or not finite".into());
        }
        if !(self.temperature.is_finite() && self.temperature > 0.0) {
            return bad(format!("temperature {} is not positive", self.temperature));
        }
        let p = self.settings.params();
        if self.adjustment >= p.step_adjustments_per_temperature
            || self.cycle >= p.cycles_per_step_adjustment
            || self.coordinate >= n
        {
            return bad("the loop position is beyond N_T, N_S or n".into());
        }
        if self.recent_final_values.len() > p.tolerance_temperatures {
            return bad("more final values than N_ε".into());
        }
        if self.phase != Phase::Start
            && !(self.current_value.is_finite() && self.best_value.is_finite())
        {
            return bad("non-finite objective values".into());
        }
        Ok(())
    }
}

impl Annealer {
    /// A search from `start` (inside `bounds`), seeded: the same seed gives the same search.
    pub fn new(
        settings: &AnnealSettings,
        bounds: Bounds,
        start: &[f64],
        seed: u64,
    ) -> Result<Self> {
        Self::chain(settings, bounds, start, seed, 0)
    }

    /// Chain number `chain` of a set of independent searches sharing one seed: each draws
    /// from its own ChaCha stream, so chains run in parallel are independent and each is
    /// reproducible on its own.
    pub fn chain(
        settings: &AnnealSettings,
        bounds: Bounds,
        start: &[f64],
        seed: u64,
        chain: u64,
    ) -> Result<Self> {
        bounds.check_point(start)?;
        let n = bounds.len();
        let steps = settings.initial_steps(&bounds)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(chain);
        let p = settings.params();
        let mut recent_final_values = Vec::with_capacity(p.tolerance_temperatures + 1);
        recent_final_values.clear();
        let state = State {
            temperature: p.initial_temperature,
            settings: settings.clone(),
            bounds,
            rng,
            phase: Phase::Start,
            current: start.to_vec(),
            current_value: 0.0,
            best: start.to_vec(),
            best_value: 0.0,
            steps,
            accepted_moves: vec![0; n],
            temperatures_done: 0,
            adjustment: 0,
            cycle: 0,
            coordinate: 0,
            recent_final_values,
            evaluations: 0,
            this_temperature: MoveCounts::default(),
            last_temperature: MoveCounts::default(),
            total: MoveCounts::default(),
        };
        Ok(Annealer {
            trial: state.current.clone(),
            state,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &AnnealSettings {
        &self.state.settings
    }

    /// The bounds.
    pub fn bounds(&self) -> &Bounds {
        &self.state.bounds
    }

    /// Calls of the objective so far.
    pub fn evaluations(&self) -> u64 {
        self.state.evaluations
    }

    /// The current temperature.
    pub fn temperature(&self) -> f64 {
        self.state.temperature
    }

    /// Temperatures completed.
    pub fn temperatures_done(&self) -> u64 {
        self.state.temperatures_done
    }

    /// The current step lengths `v_i`.
    pub fn steps(&self) -> &[f64] {
        &self.state.steps
    }

    /// The current point and its value (`None` before the first evaluation).
    pub fn current(&self) -> Option<(&[f64], f64)> {
        (self.state.phase != Phase::Start)
            .then_some((&self.state.current, self.state.current_value))
    }

    /// The best point so far and its value (`None` before the first evaluation).
    pub fn best(&self) -> Option<(&[f64], f64)> {
        (self.state.phase != Phase::Start).then_some((&self.state.best, self.state.best_value))
    }

    /// Moves tried in all.
    pub fn move_counts(&self) -> MoveCounts {
        let mut all = self.state.total;
        all.add(&self.state.this_temperature);
        all
    }

    /// `Some(status)` once the search is over for good.
    pub fn finished(&self) -> Option<Status> {
        match self.state.phase {
            Phase::Finished(status) => Some(status),
            _ => None,
        }
    }

    /// Runs until convergence, the budget, or the stop flag, whichever comes first. May be
    /// called again after [`Status::Stopped`] (or on a deserialised annealer) to go on.
    pub fn run<O: Objective + ?Sized>(
        &mut self,
        objective: &mut O,
        control: &mut Control<'_>,
    ) -> Result<Outcome> {
        if let Phase::Finished(status) = self.state.phase {
            return Ok(self.outcome(status));
        }
        if self.state.phase == Phase::Running {
            objective.restarted(&self.state.current);
        }
        loop {
            if control.stop_requested() {
                self.report(control);
                return Ok(self.outcome(Status::Stopped));
            }
            let event = self.step(objective)?;
            match event {
                StepEvent::Finished(status) => {
                    self.report(control);
                    return Ok(self.outcome(status));
                }
                StepEvent::TemperatureDone => self.report(control),
                StepEvent::Evaluated => {
                    if control.report_every > 0
                        && self.state.evaluations.is_multiple_of(control.report_every)
                    {
                        self.report(control);
                    }
                }
            }
        }
    }

    fn report(&self, control: &mut Control<'_>) {
        if let Some(callback) = control.progress.as_mut() {
            let s = &self.state;
            callback(&Progress {
                evaluations: s.evaluations,
                max_evaluations: s.settings.params().max_evaluations,
                temperature: s.temperature,
                temperatures_done: s.temperatures_done,
                best_value: s.best_value,
                best: &s.best,
                current_value: s.current_value,
                last_temperature: s.last_temperature,
            });
        }
    }

    fn outcome(&self, status: Status) -> Outcome {
        let s = &self.state;
        Outcome {
            status,
            best: s.best.clone(),
            best_value: s.best_value,
            evaluations: s.evaluations,
            temperatures: s.temperatures_done,
            temperature: s.temperature,
        }
    }

    /// Makes exactly one evaluation of the objective (none if the search is over) and moves the
    /// search on. Allocates nothing.
    pub fn step<O: Objective + ?Sized>(&mut self, objective: &mut O) -> Result<StepEvent> {
        match self.state.phase {
            Phase::Finished(status) => Ok(StepEvent::Finished(status)),
            Phase::Start => {
                let s = &mut self.state;
                let value = objective.evaluate(&s.current, None);
                s.evaluations += 1;
                if !value.is_finite() {
                    return Err(AnnealError::NonFiniteObjective {
                        value,
                        evaluation: s.evaluations,
                        changed: None,
                    });
                }
                s.current_value = value;
                s.best_value = value;
                s.phase = Phase::Running;
                objective.accepted(&s.current, None);
                Ok(self.check_budget(StepEvent::Evaluated))
            }
            Phase::Running => self.try_move(objective),
        }
    }

    fn check_budget(&mut self, event: StepEvent) -> StepEvent {
        let s = &mut self.state;
        if matches!(event, StepEvent::Finished(_)) {
            return event;
        }
        if s.evaluations >= s.settings.params().max_evaluations {
            s.phase = Phase::Finished(Status::BudgetExhausted);
            return StepEvent::Finished(Status::BudgetExhausted);
        }
        event
    }

    fn try_move<O: Objective + ?Sized>(&mut self, objective: &mut O) -> Result<StepEvent> {
        let s = &mut self.state;
        let h = s.coordinate;
        let (lower, upper) = (s.bounds.lower()[h], s.bounds.upper()[h]);
        let r = 2.0 * s.rng.random::<f64>() - 1.0;
        let mut value_h = s.current[h] + r * s.steps[h];
        if !(lower..=upper).contains(&value_h) {
            // Goffe: a move out of bounds is replaced by a uniform draw over the whole range.
            value_h = (lower + (upper - lower) * s.rng.random::<f64>()).clamp(lower, upper);
            s.this_temperature.out_of_bounds += 1;
        }
        self.trial[h] = value_h;
        let trial_value = objective.evaluate(&self.trial, Some(h));
        s.evaluations += 1;
        if !trial_value.is_finite() {
            self.trial[h] = s.current[h];
            return Err(AnnealError::NonFiniteObjective {
                value: trial_value,
                evaluation: s.evaluations,
                changed: Some(h),
            });
        }
        let accept = if trial_value <= s.current_value {
            s.this_temperature.downhill += 1;
            true
        } else {
            // Metropolis: accept an increase with probability exp(−Δf / T).
            let p = (-(trial_value - s.current_value) / s.temperature).exp();
            if s.rng.random::<f64>() < p {
                s.this_temperature.uphill_accepted += 1;
                true
            } else {
                s.this_temperature.rejected += 1;
                false
            }
        };
        if accept {
            s.current[h] = value_h;
            s.current_value = trial_value;
            s.accepted_moves[h] += 1;
            objective.accepted(&self.trial, Some(h));
            if trial_value < s.best_value {
                s.best.copy_from_slice(&self.trial);
                s.best_value = trial_value;
                s.this_temperature.new_best += 1;
            }
        } else {
            self.trial[h] = s.current[h];
        }
        let event = self.advance(objective);
        Ok(self.check_budget(event))
    }

    /// Moves the loop position on; adjusts the steps after `N_S` cycles and ends the
    /// temperature after `N_T` adjustments.
    fn advance<O: Objective + ?Sized>(&mut self, objective: &mut O) -> StepEvent {
        let s = &mut self.state;
        let n = s.bounds.len();
        s.coordinate += 1;
        if s.coordinate < n {
            return StepEvent::Evaluated;
        }
        s.coordinate = 0;
        s.cycle += 1;
        let p = s.settings.params();
        if s.cycle < p.cycles_per_step_adjustment {
            return StepEvent::Evaluated;
        }
        s.cycle = 0;
        adjust_steps(
            &mut s.steps,
            &mut s.accepted_moves,
            &s.bounds,
            p.cycles_per_step_adjustment,
            p.step_adjustment_factor,
        );
        s.adjustment += 1;
        if s.adjustment < p.step_adjustments_per_temperature {
            return StepEvent::Evaluated;
        }
        s.adjustment = 0;
        self.end_temperature(objective)
    }

    fn end_temperature<O: Objective + ?Sized>(&mut self, objective: &mut O) -> StepEvent {
        let s = &mut self.state;
        let p = s.settings.params();
        let (tolerance, n_eps, reduction) = (
            p.tolerance,
            p.tolerance_temperatures,
            p.temperature_reduction,
        );
        s.temperatures_done += 1;
        s.total.add(&s.this_temperature);
        s.last_temperature = std::mem::take(&mut s.this_temperature);
        s.recent_final_values.insert(0, s.current_value);
        s.recent_final_values.truncate(n_eps);
        let f = s.current_value;
        let converged = f - s.best_value <= tolerance
            && s.recent_final_values.len() == n_eps
            && s.recent_final_values
                .iter()
                .all(|v| (f - v).abs() <= tolerance);
        s.current.copy_from_slice(&s.best);
        s.current_value = s.best_value;
        self.trial.copy_from_slice(&s.current);
        if converged {
            s.phase = Phase::Finished(Status::Converged);
            return StepEvent::Finished(Status::Converged);
        }
        s.temperature *= reduction;
        objective.restarted(&s.current);
        StepEvent::TemperatureDone
    }
}

/// Corana's rule: a coordinate whose acceptance ratio over the last `N_S` cycles exceeds 0.6
/// gets a longer step, one below 0.4 a shorter one; `c` sets how much. Steps are capped at the
/// coordinate's range; the counts are reset.
fn adjust_steps(steps: &mut [f64], accepted: &mut [u64], bounds: &Bounds, cycles: usize, c: f64) {
    for (i, (step, count)) in steps.iter_mut().zip(accepted.iter_mut()).enumerate() {
        let ratio = *count as f64 / cycles as f64;
        if ratio > 0.6 {
            *step *= 1.0 + c * (ratio - 0.6) / 0.4;
        } else if ratio < 0.4 {
            *step /= 1.0 + c * (0.4 - ratio) / 0.4;
        }
        *step = step.min(bounds.range(i));
        *count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{AnnealParams, InitialSteps};

    #[test]
    fn corana_step_rule() {
        let bounds = Bounds::new(vec![0.0; 3], vec![10.0; 3]).unwrap();
        let mut steps = vec![1.0, 1.0, 8.0];
        // Ratios 1.0, 0.0 and 0.5 over 10 cycles.
        let mut accepted = vec![10, 0, 5];
        adjust_steps(&mut steps, &mut accepted, &bounds, 10, 2.0);
        assert_eq!(steps, vec![3.0, 1.0 / 3.0, 8.0]);
        assert_eq!(accepted, vec![0, 0, 0]);
        // Capped at the range.
        let mut steps = vec![9.0, 1.0, 1.0];
        let mut accepted = vec![10, 5, 5];
        adjust_steps(&mut steps, &mut accepted, &bounds, 10, 2.0);
        assert_eq!(steps[0], 10.0);
    }

    #[test]
    fn loop_structure_counts_evaluations() {
        // With the objective constant, every move is accepted; one temperature costs
        // N_T · N_S · n evaluations, and convergence needs N_ε temperatures.
        let settings = AnnealParams {
            cycles_per_step_adjustment: 3,
            step_adjustments_per_temperature: 2,
            tolerance_temperatures: 4,
            initial_steps: InitialSteps::FractionOfRange(0.1),
            ..Default::default()
        }
        .check()
        .unwrap();
        let bounds = Bounds::new(vec![-1.0; 2], vec![1.0; 2]).unwrap();
        let mut annealer = Annealer::new(&settings, bounds, &[0.0, 0.0], 1).unwrap();
        let mut flat = crate::FnObjective(|_: &[f64]| 1.0);
        let out = annealer.run(&mut flat, &mut Control::new()).unwrap();
        assert_eq!(out.status, Status::Converged);
        assert_eq!(out.temperatures, 4);
        assert_eq!(out.evaluations, 1 + 4 * 2 * 3 * 2);
        assert_eq!(annealer.move_counts().rejected, 0);
        // Every move accepted: ratio 1 > 0.6, so steps grew by 1 + 2·(1 − 0.6)/0.4 = 3 per
        // adjustment, capped at the range 2.
        assert_eq!(annealer.steps(), &[2.0, 2.0]);
    }

    #[test]
    fn non_finite_objective_is_an_error() {
        let settings = AnnealParams::default().check().unwrap();
        let bounds = Bounds::new(vec![-1.0], vec![1.0]).unwrap();
        let mut annealer = Annealer::new(&settings, bounds, &[0.5], 1).unwrap();
        let mut calls = 0;
        let mut objective = crate::FnObjective(|x: &[f64]| {
            calls += 1;
            if calls > 3 { f64::NAN } else { x[0] }
        });
        let err = annealer
            .run(&mut objective, &mut Control::new())
            .unwrap_err();
        assert!(matches!(
            err,
            AnnealError::NonFiniteObjective {
                evaluation: 4,
                changed: Some(0),
                ..
            }
        ));
    }
}
