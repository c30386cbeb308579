//! The calibration objective over a set of trials, with each MTU's force cached per trial so
//! that a move re-simulates only the MTUs it changes.
//!
//! The model is reached through [`TrialModel`] (one calibration trial: moment arms, and the
//! simulation of one MTU), so the caching logic does not depend on how the model computes.
//! [`crate::ModelTrial`] implements it on `impulso-model`.
//!
//! ## What is cached
//! For every trial and calibrated MTU: its force at unit strength over the scored frames and
//! its penalty sum. The strength coefficient scales every force of an MTU — fibre and tendon —
//! so it cancels from the elastic equilibrium: the force at strength `s` is `s` times the force
//! at strength 1 and the fibre lengths (hence the penalty) do not depend on `s`. A strength
//! move therefore re-simulates nothing; any other move re-simulates the MTUs it sets, on every
//! trial. The moments are then summed afresh, `M_X = Σ_m s_m r_mX F_m`, in a fixed order: the
//! value is a function of the point alone (never a running sum), which is what makes a resumed
//! run continue bit for bit.

use rayon::prelude::*;

use crate::error::{CalibrationError, Result};
use crate::layout::{Layout, QuantityValues};
use crate::parameters::Quantity;
use crate::score::TrialScore;

/// One calibration trial as the objective needs it.
pub trait TrialModel: Send + Sync {
    /// Per-call working memory of [`TrialModel::simulate`], made once per trial.
    type Scratch: Send;

    /// A fresh scratch.
    fn new_scratch(&self) -> Self::Scratch;

    /// The trial's name, for errors and reports.
    fn name(&self) -> &str;

    /// Number of scored frames.
    fn scored_frames(&self) -> usize;

    /// The moment arm of MTU `mtu` (index into the subject) about calibrated DOF `dof` (index
    /// into [`Layout::dofs`]) over the scored frames **at path scale 1** (the model's own
    /// geometry), or `None` when it does not span it. The objective multiplies it by the
    /// point's path scale ([`Quantity::PathScale`]).
    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]>;

    /// True when the trial's geometry can be personalised ([`Quantity::PathScale`]): the
    /// subject's B-splines, not lengths and moment arms given by the caller. Default: true.
    fn personalisable_geometry(&self) -> bool {
        true
    }

    /// Simulates MTU `mtu` over the whole trial with the parameters `values` **at unit
    /// strength** (the strength in `values` is ignored) and its path scaled by the path scale
    /// in `values`, writes its force over the scored frames into `force` and returns its
    /// penalty summed over the scored frames. Must be a function of `mtu` and `values` alone,
    /// and allocate nothing.
    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut Self::Scratch,
    ) -> Result<f64>;
}

impl<T: TrialModel> TrialModel for &T {
    type Scratch = T::Scratch;
    fn new_scratch(&self) -> Self::Scratch {
        (**self).new_scratch()
    }
    fn name(&self) -> &str {
        (**self).name()
    }
    fn scored_frames(&self) -> usize {
        (**self).scored_frames()
    }
    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]> {
        (**self).moment_arm(mtu, dof)
    }
    fn personalisable_geometry(&self) -> bool {
        (**self).personalisable_geometry()
    }
    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut Self::Scratch,
    ) -> Result<f64> {
        (**self).simulate(mtu, values, force, scratch)
    }
}

/// Whether the objective follows the optimiser's moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Caching {
    /// Re-simulate only the MTUs a move changes (the default).
    #[default]
    PerMtu,
    /// Re-simulate every calibrated MTU at every evaluation, as an annealer that knows nothing
    /// of the model's structure does (the baseline the caching is measured against). The
    /// values are identical to [`Caching::PerMtu`]'s, bit for bit.
    Off,
}

/// How an evaluation uses the cores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parallelism {
    /// Everything on the calling thread.
    #[default]
    Serial,
    /// The trials of one evaluation in parallel (rayon), when it simulates something.
    Trials,
}

struct TrialState<T: TrialModel> {
    model: T,
    score: TrialScore,
    /// Per calibrated DOF: the MTUs spanning it.
    spanning: Vec<Vec<usize>>,
    /// Unit-strength forces of the current point, per MTU (empty for uncalibrated MTUs).
    cache: Vec<Vec<f64>>,
    cache_penalty: Vec<f64>,
    /// Forces of the point being evaluated, for the MTUs in `pending`.
    pending: Vec<Vec<f64>>,
    pending_penalty: Vec<f64>,
    predicted: Vec<f64>,
    /// Per calibrated DOF: its term at the current point, and at the point being evaluated.
    terms: Vec<f64>,
    candidate_terms: Vec<f64>,
    scratch: T::Scratch,
    value: f64,
    error: Option<CalibrationError>,
}

impl<T: TrialModel> TrialState<T> {
    fn simulate_into_pending(&mut self, mtus: &[usize], values: &[QuantityValues]) {
        for &m in mtus {
            match self
                .model
                .simulate(m, &values[m], &mut self.pending[m], &mut self.scratch)
            {
                Ok(p) => self.pending_penalty[m] = p,
                Err(e) => {
                    self.error.get_or_insert(e);
                    self.pending_penalty[m] = f64::NAN;
                }
            }
        }
    }

    /// The predicted moment of DOF `d` into `self.predicted`.
    fn predict(&mut self, d: usize, values: &[QuantityValues], is_pending: &[bool]) {
        let (s, k) = (Quantity::Strength.index(), Quantity::PathScale.index());
        self.predicted.fill(0.0);
        for &m in &self.spanning[d] {
            let force = if is_pending[m] {
                &self.pending[m]
            } else {
                &self.cache[m]
            };
            let arm = self
                .model
                .moment_arm(m, d)
                .expect("spanning lists only MTUs with a moment arm");
            // The path scale multiplies the moment arm: at 1 the product is the strength
            // itself, bit for bit.
            let strength = values[m][s] * values[m][k];
            for ((p, r), f) in self.predicted.iter_mut().zip(arm).zip(force) {
                *p += strength * r * f;
            }
        }
    }

    /// The trial's value at the candidate point: the terms of the `dirty` DOFs are computed
    /// afresh, the others are the current point's (their MTUs did not change).
    fn evaluate(
        &mut self,
        values: &[QuantityValues],
        is_pending: &[bool],
        calibrated: &[usize],
        dirty: &[bool],
    ) {
        let mut total = 0.0;
        for (d, &dirty) in dirty.iter().enumerate() {
            if dirty {
                self.predict(d, values, is_pending);
                self.candidate_terms[d] =
                    self.score.dof_term(d, self.score.sse(d, &self.predicted));
            } else {
                self.candidate_terms[d] = self.terms[d];
            }
            total += self.candidate_terms[d];
        }
        let penalty: f64 = calibrated
            .iter()
            .map(|&m| {
                if is_pending[m] {
                    self.pending_penalty[m]
                } else {
                    self.cache_penalty[m]
                }
            })
            .sum();
        self.value = total + self.score.penalty_term(penalty);
    }

    fn commit(&mut self, mtus: &[usize]) {
        for &m in mtus {
            std::mem::swap(&mut self.cache[m], &mut self.pending[m]);
            self.cache_penalty[m] = self.pending_penalty[m];
        }
        self.terms.copy_from_slice(&self.candidate_terms);
    }
}

/// The calibration objective (an [`impulso_anneal::Objective`]) over a set of trials.
///
/// Build one per annealing chain; it holds its caches and allocates nothing per evaluation.
pub struct CalibrationObjective<T: TrialModel> {
    layout: Layout,
    trials: Vec<TrialState<T>>,
    caching: Caching,
    parallelism: Parallelism,
    /// Values of the current point (the cache's), and of the point being evaluated.
    current: Vec<QuantityValues>,
    candidate: Vec<QuantityValues>,
    /// The MTUs whose forces of the candidate are in the trials' `pending` buffers.
    pending: PendingSet,
    /// The MTUs whose values differ between the candidate and the current point.
    changed: PendingSet,
    /// Per MTU, the calibrated DOFs it spans; per DOF, whether the candidate changes it.
    mtu_dofs: Vec<Vec<usize>>,
    dirty: Vec<bool>,
    /// Whether the cache holds any forces yet.
    primed: bool,
    /// Values the cached forces were simulated with (strength aside).
    simulated: Vec<QuantityValues>,
    first_error: Option<CalibrationError>,
    evaluations: u64,
    simulations: u64,
    /// Whether the layout has path scales (then their penalty is added).
    personalised: bool,
}

impl<T: TrialModel> CalibrationObjective<T> {
    /// The objective of `layout` over `trials`, each with its scoring (same order). Every
    /// trial must give a moment arm for each MTU on each calibrated DOF it spans, over as many
    /// frames as it scores.
    pub fn new(
        layout: Layout,
        trials: Vec<(T, TrialScore)>,
        caching: Caching,
        parallelism: Parallelism,
    ) -> Result<Self> {
        if trials.is_empty() {
            return Err(CalibrationError::setting(
                "trials",
                0,
                "at least one calibration trial is needed",
            ));
        }
        let n_mtus = layout.mtu_names().len();
        let calibrated = layout.calibrated_mtus().to_vec();
        let mut states = Vec::with_capacity(trials.len());
        let personalised = layout
            .coordinates()
            .iter()
            .find(|c| c.quantity == Quantity::PathScale);
        for (model, score) in trials {
            if let Some(c) = personalised
                && !model.personalisable_geometry()
            {
                return Err(CalibrationError::InvalidParameter {
                    entry: c.entry,
                    quantity: Quantity::PathScale.name(),
                    reason: format!(
                        "MTU '{}': the geometry of trial '{}' is prescribed (lengths and \
                         moment arms given, e.g. CEINMS's lmt.sto and ma files), so a path \
                         scale cannot act on it: use the subject's B-splines",
                        layout.mtu_names()[c.members[0]],
                        model.name()
                    ),
                });
            }
            let frames = model.scored_frames();
            if score.frames() != frames || score.dofs() != layout.dofs().len() {
                return Err(CalibrationError::InvalidTrial {
                    trial: model.name().to_string(),
                    reason: format!(
                        "scores {} frames on {} DOFs, the model gives {frames} frames for {} DOFs",
                        score.frames(),
                        score.dofs(),
                        layout.dofs().len()
                    ),
                });
            }
            let mut spanning = vec![Vec::new(); layout.dofs().len()];
            for &m in &calibrated {
                for (d, list) in spanning.iter_mut().enumerate() {
                    if let Some(arm) = model.moment_arm(m, d) {
                        if arm.len() != frames {
                            return Err(CalibrationError::InvalidTrial {
                                trial: model.name().to_string(),
                                reason: format!(
                                    "moment arm of {} about {} has {} frames, {frames} are scored",
                                    layout.mtu_names()[m],
                                    layout.dofs()[d],
                                    arm.len()
                                ),
                            });
                        }
                        list.push(m);
                    }
                }
            }
            let buffers = |on: bool| if on { vec![0.0; frames] } else { Vec::new() };
            let is_calibrated: Vec<bool> = (0..n_mtus).map(|m| calibrated.contains(&m)).collect();
            states.push(TrialState {
                scratch: model.new_scratch(),
                model,
                score,
                spanning,
                cache: is_calibrated.iter().map(|&c| buffers(c)).collect(),
                cache_penalty: vec![0.0; n_mtus],
                pending: is_calibrated.iter().map(|&c| buffers(c)).collect(),
                pending_penalty: vec![0.0; n_mtus],
                predicted: vec![0.0; frames],
                terms: vec![0.0; layout.dofs().len()],
                candidate_terms: vec![0.0; layout.dofs().len()],
                value: 0.0,
                error: None,
            });
        }
        let n_dofs = layout.dofs().len();
        let mut mtu_dofs = vec![Vec::new(); n_mtus];
        for (d, spanning) in states[0].spanning.iter().enumerate() {
            for &m in spanning {
                mtu_dofs[m].push(d);
            }
        }
        if let Some(t) = states.iter().find(|t| t.spanning != states[0].spanning) {
            return Err(CalibrationError::InvalidTrial {
                trial: t.model.name().to_string(),
                reason: format!(
                    "its MTUs span other DOFs than those of trial '{}'",
                    states[0].model.name()
                ),
            });
        }
        let initial = layout.initial_values().to_vec();
        Ok(CalibrationObjective {
            trials: states,
            caching,
            parallelism,
            current: initial.clone(),
            candidate: initial.clone(),
            simulated: initial,
            pending: PendingSet::new(n_mtus),
            changed: PendingSet::new(n_mtus),
            dirty: vec![true; n_dofs],
            mtu_dofs,
            primed: false,
            first_error: None,
            evaluations: 0,
            simulations: 0,
            personalised: layout.personalises_geometry(),
            layout,
        })
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The first simulation error met, if any (the evaluation that met it returned NaN, which
    /// the annealer reports as a non-finite objective).
    pub fn take_error(&mut self) -> Option<CalibrationError> {
        self.first_error.take()
    }

    /// Evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Single-MTU simulations over one trial so far.
    pub fn simulations(&self) -> u64 {
        self.simulations
    }

    /// Number of trials.
    pub fn n_trials(&self) -> usize {
        self.trials.len()
    }

    fn needs_simulation(a: &QuantityValues, b: &QuantityValues) -> bool {
        Quantity::ALL
            .iter()
            .any(|q| q.needs_simulation() && a[q.index()].to_bits() != b[q.index()].to_bits())
    }

    /// Simulates the pending MTUs at the candidate values and evaluates every trial, the DOFs
    /// spanned by a changed MTU afresh.
    fn run(&mut self, simulate: bool) -> f64 {
        let all_dirty = !self.primed;
        for (d, dirty) in self.dirty.iter_mut().enumerate() {
            *dirty = all_dirty
                || self
                    .changed
                    .list
                    .iter()
                    .any(|&m| self.mtu_dofs[m].contains(&d));
        }
        let candidate = &self.candidate;
        let pending = &self.pending.list;
        let is_pending = &self.pending.flags;
        let dirty = &self.dirty;
        let calibrated = self.layout.calibrated_mtus();
        let work = |t: &mut TrialState<T>| {
            if simulate {
                t.simulate_into_pending(pending, candidate);
            }
            t.evaluate(candidate, is_pending, calibrated, dirty);
        };
        // Without simulation an evaluation is a few microseconds of sums: not worth a thread.
        match (self.parallelism, simulate) {
            (Parallelism::Trials, true) => self.trials.par_iter_mut().for_each(work),
            _ => self.trials.iter_mut().for_each(work),
        }
        if simulate {
            self.simulations += (pending.len() * self.trials.len()) as u64;
        }
        self.evaluations += 1;
        let mut value = 0.0;
        for t in &mut self.trials {
            if let Some(e) = t.error.take() {
                self.first_error.get_or_insert(e);
                value = f64::NAN;
            }
            value += t.value;
        }
        if self.personalised {
            value += self.layout.geometry_penalty(&self.candidate);
        }
        value
    }

    /// Evaluates at `x` from scratch (every calibrated MTU simulated), whatever the cache holds.
    fn evaluate_all(&mut self, x: &[f64]) -> f64 {
        self.layout.values_into(x, &mut self.candidate);
        let all = self.layout.calibrated_mtus().iter().copied();
        self.pending.set(all.clone());
        self.changed.set(all);
        self.run(true)
    }

    /// The predicted moments at `x`, `[trial][dof][scored frame]`, computed from scratch (the
    /// caches are left as they were).
    pub fn moments(&mut self, x: &[f64]) -> Result<Vec<Vec<Vec<f64>>>> {
        self.evaluate_all(x);
        if let Some(e) = self.first_error.take() {
            return Err(e);
        }
        let (candidate, flags) = (&self.candidate, &self.pending.flags);
        Ok(self
            .trials
            .iter_mut()
            .map(|t| {
                (0..t.spanning.len())
                    .map(|d| {
                        t.predict(d, candidate, flags);
                        t.predicted.clone()
                    })
                    .collect()
            })
            .collect())
    }

    fn commit(&mut self) {
        for t in &mut self.trials {
            t.commit(&self.pending.list);
        }
        for &m in &self.pending.list {
            self.simulated[m] = self.candidate[m];
        }
        self.pending.set(std::iter::empty());
        self.changed.set(std::iter::empty());
        self.current.copy_from_slice(&self.candidate);
        self.primed = true;
    }
}

/// A set of MTU indices with membership flags, cleared in time proportional to its size.
struct PendingSet {
    list: Vec<usize>,
    flags: Vec<bool>,
}

impl PendingSet {
    fn new(n: usize) -> Self {
        PendingSet {
            list: Vec::with_capacity(n),
            flags: vec![false; n],
        }
    }

    fn set(&mut self, mtus: impl IntoIterator<Item = usize>) {
        for &m in &self.list {
            self.flags[m] = false;
        }
        self.list.clear();
        for m in mtus {
            if !self.flags[m] {
                self.flags[m] = true;
                self.list.push(m);
            }
        }
    }
}

impl<T: TrialModel> impulso_anneal::Objective for CalibrationObjective<T> {
    fn evaluate(&mut self, x: &[f64], changed: Option<usize>) -> f64 {
        let hint = match (self.caching, changed, self.primed) {
            (Caching::PerMtu, Some(i), true) => Some(i),
            _ => None,
        };
        let Some(i) = hint else {
            return self.evaluate_all(x);
        };
        self.candidate.copy_from_slice(&self.current);
        self.layout.apply_coordinate(i, x[i], &mut self.candidate);
        let c = &self.layout.coordinates()[i];
        self.changed.set(c.members.iter().copied());
        if c.quantity.needs_simulation() {
            self.pending.set(c.members.iter().copied());
            self.run(true)
        } else {
            self.pending.set(std::iter::empty());
            self.run(false)
        }
    }

    fn accepted(&mut self, _x: &[f64], _changed: Option<usize>) {
        self.commit();
    }

    fn restarted(&mut self, x: &[f64]) {
        if self.caching == Caching::Off {
            // Every evaluation simulates everything: nothing to follow.
            return;
        }
        self.layout.values_into(x, &mut self.candidate);
        let primed = self.primed;
        let (simulated, candidate, current) = (&self.simulated, &self.candidate, &self.current);
        let calibrated = self.layout.calibrated_mtus();
        self.pending.set(
            calibrated
                .iter()
                .copied()
                .filter(|&m| !primed || Self::needs_simulation(&simulated[m], &candidate[m])),
        );
        self.changed.set(calibrated.iter().copied().filter(|&m| {
            !primed
                || candidate[m]
                    .iter()
                    .zip(&current[m])
                    .any(|(a, b)| a.to_bits() != b.to_bits())
        }));
        self.run(true);
        self.commit();
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicU64, Ordering};

    use impulso_anneal::Objective;
    use proptest::prelude::*;

    use super::*;
    use crate::score::{ObjectiveKind, ObjectiveSettings};
    use crate::toy;

    fn objective(
        caching: Caching,
        kind: ObjectiveKind,
    ) -> (CalibrationObjective<toy::Toy>, Arc<AtomicU64>) {
        let layout = toy::layout();
        let counter = Arc::new(AtomicU64::new(0));
        let mut truth = layout.start();
        truth[0] = -0.7;
        let settings = ObjectiveSettings {
            kind,
            penalty_weight: 1.0,
        };
        let trials = toy::trials(&layout, &truth, settings, &counter);
        (
            CalibrationObjective::new(layout, trials, caching, Parallelism::Trials).unwrap(),
            counter,
        )
    }

    #[test]
    fn strength_moves_simulate_nothing_other_moves_their_members() {
        let (mut o, counter) = objective(Caching::PerMtu, ObjectiveKind::Sartori2013);
        let mut x = o.layout().start();
        let f0 = o.evaluate(&x, None);
        o.accepted(&x, None);
        assert_eq!(counter.load(Ordering::Relaxed), 4 * 2);
        let strength = o
            .layout()
            .coordinates()
            .iter()
            .position(|c| c.label == "strength[calf]")
            .unwrap();
        x[strength] = 1.3;
        let f1 = o.evaluate(&x, Some(strength));
        assert_eq!(
            counter.load(Ordering::Relaxed),
            8,
            "a strength move re-simulated"
        );
        assert!(f1 != f0);
        // c1 of one MTU: that MTU on both trials.
        x[strength] = 1.0;
        x[1] = -0.3;
        o.evaluate(&x, Some(1));
        assert_eq!(counter.load(Ordering::Relaxed), 10);
        assert_eq!(o.simulations(), 10);
    }

    #[test]
    fn the_truth_scores_zero() {
        let (mut o, _) = objective(Caching::PerMtu, ObjectiveKind::Ceinms);
        let mut x = o.layout().start();
        assert!(o.evaluate(&x, None) > 0.0);
        x[0] = -0.7;
        assert!(o.evaluate(&x, None).abs() < 1e-20);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// Along any sequence of single-coordinate moves, accepted or not, with restarts, the
        /// cached objective gives exactly (bit for bit) what a fresh evaluation gives.
        #[test]
        fn cached_equals_fresh(moves in prop::collection::vec((0usize..100, 0.0f64..1.0, 0u8..4), 1..60)) {
            let (mut cached, _) = objective(Caching::PerMtu, ObjectiveKind::Sartori2013);
            let (mut fresh, _) = objective(Caching::Off, ObjectiveKind::Sartori2013);
            let layout = cached.layout().clone();
            let n = layout.len();
            let mut current = layout.start();
            let v0 = cached.evaluate(&current, None);
            cached.accepted(&current, None);
            prop_assert_eq!(v0.to_bits(), fresh.evaluate(&current, None).to_bits());
            let mut best = current.clone();
            for (i, u, action) in moves {
                let i = i % n;
                let c = &layout.coordinates()[i];
                let mut trial = current.clone();
                trial[i] = c.lower + u * (c.upper - c.lower);
                let a = cached.evaluate(&trial, Some(i));
                let b = fresh.evaluate(&trial, Some(i));
                prop_assert_eq!(a.to_bits(), b.to_bits());
                match action {
                    0 | 1 => {
                        cached.accepted(&trial, Some(i));
                        current = trial;
                        if action == 0 { best = current.clone(); }
                    }
                    2 => {
                        cached.restarted(&best);
                        current = best.clone();
                    }
                    _ => {}
                }
            }
        }
    }
}
