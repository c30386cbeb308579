//! CEINMS 0.9's hybrid (EMG-assisted) run (`ModelEvaluationHybrid`, `ErrorMinimizerAnnealing`,
//! `MinTorqueTrackEMGs`), online, stiff or equilibrium-elastic tendon, with Impulso's frame solver
//! (`impulso_model::FrameSolver`) in place of CEINMS's per-frame simulated annealing.
//!
//! CEINMS, per frame (read from its sources):
//!
//! 1. the frame's EMG (the generator's excitations, clamped to `[0, 1]` by `setEmg`) is set on
//!    every MTU; the MTUs of `<adjustMTUs>` start from it, those of `<synthMTUs>` from their
//!    previous frame's excitation (`RecursiveEMGs::getStartingVectorParameters`), all within
//!    `[0, 1]` (`setUpperLowerBounds`);
//! 2. the objective is `α Σ_DOF (M_ID − M)² + β Σ_MTU e² + γ Σ_adjusted |e_EMG − e|`, the `β`
//!    sum over **every** MTU of the subject (`getCurrentEMGs`: the fixed MTUs' EMG too), the
//!    torques those of every DOF of the subject;
//! 3. each evaluation recomputes the activation from the candidate excitation and the filter's
//!    state of the previous frame, without advancing it (`updateActivation` without
//!    `pushState`), and the force at the frame's fibre length and velocity (with a stiff
//!    tendon both are independent of the activation: the online spline through the last 15
//!    fibre lengths, as in the online open-loop run; with an equilibrium-elastic tendon the
//!    equilibrium is solved from the previous frame's state and the candidate's fibre length
//!    replaces the window's newest point, `updateFibreLengthAndVelocity_HYBRID`, the window
//!    losing it again at the end of the minimisation, `…_END_OF_HYBRID_MINIMIZATION`);
//! 4. the best excitations are kept (`setVectorParameters(xOpt)`), the state is advanced with
//!    them (`updateState`, `pushState`) and every output is logged at the frame's MTU-length
//!    time; `AdjustedEmgs.sto` holds every MTU's excitation (`getEmgs`).
//!
//! Impulso runs it on `impulso_model::Model::simulate_hybrid_with` with CEINMS's options (the
//! scheduled trial's warm-up and frame times, online velocity): each frame starts from its
//! previous solution or from the EMG (the better of the two), the first frame's previous
//! excitation the last pre-roll sample (`HybridStart::PreviousInput`), and minimises the same
//! objective by damped Gauss–Newton with exact box/ℓ1 steps. With an elastic MTU among the free
//! ones, that descent evaluates the elastic MTUs with the equilibrium solved by Newton's method
//! (`HybridOptions::presolve`), and a second descent from its result, with CEINMS's equilibrium
//! (Brent), gives the excitations and the objective.

use impulso_core::TimeSeries;
use impulso_hill::{EquilibriumSettings, RootFinder};
use impulso_model::{HybridOptions, HybridRoles, HybridStart, HybridWeights};

use crate::error::{CeinmsError, Result};
use crate::execution::HybridSettings;
use crate::run::{CeinmsModel, CeinmsRun, ScheduledTrial};

/// What the hybrid run chose and reached, per frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HybridTrace {
    /// Per MTU (the subject's order), the excitation used at each frame: the adjusted or
    /// synthesised one, or the EMG for the other MTUs (CEINMS's `AdjustedEmgs`).
    pub excitations: Vec<Vec<f64>>,
    /// The objective reached at each frame.
    pub objective: Vec<f64>,
    /// The objective at the start of each frame's solve (with an elastic MTU among the free
    /// ones: of the second descent, from the first one's result or the EMG).
    pub start_objective: Vec<f64>,
    /// Force evaluations over the run.
    pub evaluations: usize,
}

/// Runs `trial` with the hybrid model of `settings` (the execution must be supported:
/// online, see `Execution::check_supported`). With `along` (per MTU, one
/// excitation per frame), each frame is solved from the state those excitations lead to, and
/// the state advances with them rather than with the solution (to compare optimisers from the
/// same state); the outputs are then those of `along`.
pub(crate) fn run_hybrid(
    model: &CeinmsModel,
    trial: &ScheduledTrial,
    settings: &HybridSettings,
    along: Option<&[Vec<f64>]>,
) -> Result<CeinmsRun> {
    let prepared = model.model_trial(trial)?;
    let engine = model.engine(&prepared, model.model_options())?;
    let weights = HybridWeights::new(settings.alpha, settings.beta, settings.gamma)?;
    let roles = HybridRoles::new(
        engine.mtu_names(),
        &settings.synthesised,
        &settings.adjusted,
    )?;
    let targets = trial
        .external_torques
        .clone()
        .unwrap_or_else(|| vec![vec![0.0; trial.frames()]; model.dofs().len()]);
    let targets = TimeSeries::new(trial.time.clone(), engine.dof_names().to_vec(), targets)
        .map_err(|e| CeinmsError::mismatch(format!("the ID torques to track: {e}")))?;
    let options = HybridOptions {
        // The first descent evaluates the elastic MTUs with the equilibrium solved by Newton's
        // method (to 1e-10 N, warm-started from the previous frame's linearisation): a smooth
        // force, at a fraction of the cost of CEINMS's Brent to 1e-6 m; a short descent with
        // CEINMS's own equilibrium then finishes from there.
        presolve: Some(EquilibriumSettings {
            root_finder: RootFinder::Newton,
            force_tolerance: EquilibriumSettings::CEINMS.force_tolerance,
            ..model.model_options().equilibrium
        }),
        // Before the first frame, a synthesised MTU's previous excitation is the last pre-roll
        // sample (0 without pre-roll, CEINMS's `getPastEmgs` at rest).
        start: HybridStart::PreviousInput,
        along,
    };
    let out = engine.simulate_hybrid_with(&prepared, &targets, roles, weights, options)?;
    let mut run = model.ceinms_run(trial, &out.output);
    run.hybrid = Some(HybridTrace {
        excitations: out.excitations,
        objective: out.objective,
        start_objective: out.start_objective,
        evaluations: out.evaluations,
    });
    Ok(run)
}
