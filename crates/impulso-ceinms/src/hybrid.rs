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
//! Impulso starts each frame from its previous solution or from the EMG (the better of the
//! two) and minimises the same objective by damped Gauss–Newton with exact box/ℓ1 steps. With
//! an elastic MTU among the free ones, that descent evaluates the elastic MTUs with the
//! equilibrium solved by Newton's method, and a second descent from its result, with CEINMS's
//! equilibrium (Brent), gives the excitations and the objective; an evaluation takes the online
//! velocity from the window's slope as an affine function of the candidate's fibre length.

use impulso_activation::{ActivationFilter, Startup};
use impulso_hill::{
    EquilibriumSettings, Mtu, MtuOutput, MtuState, ONLINE_WINDOW, RootFinder, TendonModel,
    fiber_length_penalty, last_knot_slope, online_spline_velocity,
};
use impulso_model::{FrameProblem, FrameSolver, HybridRole, HybridRoles, HybridWeights};

use crate::error::Result;
use crate::execution::HybridSettings;
use crate::run::{CeinmsModel, CeinmsMtuTrace, CeinmsRun, ScheduledTrial};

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
    let mtus: Vec<Mtu> = (0..engine.mtu_names().len())
        .map(|m| engine.mtu(m).clone())
        .collect();
    let mtus = mtus.as_slice();
    // The minimisation evaluates the elastic MTUs with the equilibrium solved by Newton's
    // method (to 1e-10 N, warm-started from the previous frame's linearisation): a smooth
    // force, at a fraction of the cost of CEINMS's Brent to 1e-6 m; a short descent with
    // CEINMS's own equilibrium then finishes from there.
    let newton: Vec<Mtu> = mtus
        .iter()
        .map(newton_equilibrium)
        .collect::<impulso_hill::Result<_>>()?;
    let names: Vec<&str> = mtus.iter().map(|m| m.name()).collect();
    let weights = HybridWeights::new(settings.alpha, settings.beta, settings.gamma)?;
    let roles = HybridRoles::new(&names, &settings.synthesised, &settings.adjusted)?;
    let free: Vec<usize> = roles.free().collect();
    let n_frames = trial.frames();
    let n_dofs = model.dofs().len();
    let mut filters = mtus
        .iter()
        .zip(model.activation_parameters())
        .map(|(m, a)| {
            ActivationFilter::with_shape(m.name(), a, Startup::Ceinms, model.dynamics().activation)
        })
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let pre = trial.pre_roll();
    for (f, e) in filters.iter_mut().zip(&trial.excitations) {
        for &x in &e[..pre] {
            f.step(x)?;
        }
    }
    // Stiff tendon: fibre lengths and online velocities do not depend on the activation.
    // Elastic: each MTU's equilibrium state and window of the last 15 fibre lengths.
    let rigid_fibre: Vec<Option<(Vec<f64>, Vec<f64>)>> = mtus
        .iter()
        .zip(&trial.mtu_lengths)
        .map(|(mtu, lengths)| {
            (mtu.options().tendon == TendonModel::Rigid).then(|| {
                let l: Vec<f64> = lengths.iter().map(|&l| mtu.rigid_fiber_length(l)).collect();
                let mut v = Vec::new();
                online_spline_velocity(&trial.time, &l, &mut v);
                (l, v)
            })
        })
        .collect();
    let mut states: Vec<MtuState> = mtus.iter().map(Mtu::new_state).collect();
    let mut traces: Vec<CeinmsMtuTrace> = vec![CeinmsMtuTrace::default(); mtus.len()];
    // The force of MTU m at activation a in frame k, from the state of the previous frame,
    // with `mtus` the model's MTUs or their `newton` copies; an elastic MTU's online velocity
    // from `lines[m]` (`online_line`).
    let force_with =
        |mtus: &[Mtu], states: &[MtuState], lines: &[(f64, f64)], m: usize, a: f64, k: usize| {
            match &rigid_fibre[m] {
                Some((l, v)) => mtus[m].fiber_forces(l[k], v[k], a).along_tendon,
                None => {
                    let mut state = states[m];
                    // An input the MTU refuses fails again, with its message, when the frame
                    // is committed below.
                    elastic_frame(&mtus[m], &mut state, lines[m], trial, m, k, a)
                        .map_or(f64::NAN, |o| o.force)
                }
            }
        };
    let force = |states: &[MtuState], lines: &[(f64, f64)], m: usize, a: f64, k: usize| {
        force_with(mtus, states, lines, m, a, k)
    };
    let mut lines = vec![(0.0, 0.0); mtus.len()];
    // A fixed elastic MTU's frame as evaluated (its activation, state and output), kept for
    // the commit when it is at the same activation.
    let mut pending: Vec<Option<(f64, MtuState, MtuOutput)>> = vec![None; mtus.len()];
    let elastic_free = free.iter().any(|&m| rigid_fibre[m].is_none());
    // Moment arms of every MTU about every DOF at frame k (0 where it does not span it).
    let arm = |m: usize, j: usize, k: usize| -> f64 {
        model.dofs()[j]
            .mtus
            .iter()
            .position(|&x| x == m)
            .map_or(0.0, |p| trial.moment_arms[j][p][k])
    };
    let zero_torques = vec![vec![0.0; n_frames]; n_dofs];
    let target = trial.external_torques.as_ref().unwrap_or(&zero_torques);
    let mut solver = FrameSolver::new(free.len(), n_dofs);
    let mut hybrid = HybridTrace {
        excitations: vec![Vec::with_capacity(n_frames); mtus.len()],
        ..HybridTrace::default()
    };
    // Before the first frame, a synthesised MTU's previous excitation is the last pre-roll
    // sample (0 without pre-roll, CEINMS's `getPastEmgs` at rest).
    let mut x: Vec<f64> = free
        .iter()
        .map(|&m| match pre {
            0 => 0.0,
            p => trial.excitations[m][p - 1].clamp(0.0, 1.0),
        })
        .collect();
    let mut tracked = vec![None; free.len()];
    let mut arms = vec![0.0; free.len() * n_dofs];
    let mut fixed = vec![0.0; n_dofs];
    let mut goal = vec![0.0; n_dofs];
    let mut excitation = vec![0.0; mtus.len()];
    for k in 0..n_frames {
        for (m, e) in excitation.iter_mut().enumerate() {
            *e = trial.excitations[m][pre + k].clamp(0.0, 1.0);
            if rigid_fibre[m].is_none() {
                lines[m] = online_line(&trial.time, &traces[m].fiber_length, k);
            }
        }
        fixed.fill(0.0);
        let mut fixed_squares = 0.0;
        for (m, role) in roles.roles().iter().enumerate() {
            if *role == HybridRole::Fixed {
                let a = filters[m].preview(excitation[m]);
                let f = match &rigid_fibre[m] {
                    Some((l, v)) => mtus[m].fiber_forces(l[k], v[k], a).along_tendon,
                    None => {
                        let mut state = states[m];
                        elastic_frame(&mtus[m], &mut state, lines[m], trial, m, k, a).map_or(
                            f64::NAN,
                            |o| {
                                pending[m] = Some((a, state, o));
                                o.force
                            },
                        )
                    }
                };
                for (j, t) in fixed.iter_mut().enumerate() {
                    *t += arm(m, j, k) * f;
                }
                fixed_squares += excitation[m] * excitation[m];
            }
        }
        for (i, &m) in free.iter().enumerate() {
            tracked[i] = (roles.roles()[m] == HybridRole::Adjusted).then_some(excitation[m]);
            for j in 0..n_dofs {
                arms[i * n_dofs + j] = arm(m, j, k);
            }
        }
        for (g, t) in goal.iter_mut().zip(target) {
            *g = t[k];
        }
        let problem = FrameProblem {
            fixed_moments: &fixed,
            target_moments: &goal,
            fixed_excitation_squares: fixed_squares,
            arms: &arms,
            tracked: &tracked,
            weights,
        };
        let forces = |i: usize, e: f64| {
            let m = free[i];
            force(&states, &lines, m, filters[m].preview(e), k)
        };
        let mut evaluations = 0;
        if elastic_free {
            let newton_forces = |i: usize, e: f64| {
                let m = free[i];
                force_with(&newton, &states, &lines, m, filters[m].preview(e), k)
            };
            evaluations += solver.solve(&problem, &newton_forces, &mut x).evaluations;
        }
        let solution = solver.solve(&problem, &forces, &mut x);
        hybrid.objective.push(solution.objective);
        hybrid.start_objective.push(solution.start_objective);
        hybrid.evaluations += evaluations + solution.evaluations;
        for (i, &m) in free.iter().enumerate() {
            excitation[m] = x[i];
        }
        for (m, trace) in traces.iter_mut().enumerate() {
            hybrid.excitations[m].push(excitation[m]);
            if let Some(along) = along {
                excitation[m] = along[m][k];
            }
            let a = filters[m].step(excitation[m])?;
            let (l, v, fiber, penalty) = match &rigid_fibre[m] {
                Some((l, v)) => {
                    let norm = l[k] / mtus[m].parameters().optimal_fiber_length;
                    let fiber = mtus[m].fiber_forces(l[k], v[k], a);
                    (l[k], v[k], fiber, fiber_length_penalty(norm))
                }
                None => {
                    let o = match pending[m].take() {
                        Some((evaluated, state, o)) if evaluated == a => {
                            states[m] = state;
                            o
                        }
                        _ => elastic_frame(&mtus[m], &mut states[m], lines[m], trial, m, k, a)?,
                    };
                    (o.fiber_length, o.fiber_velocity, o.fiber, o.penalty())
                }
            };
            trace.fiber_length.push(l);
            trace.fiber_velocity.push(v);
            trace.activation.push(a);
            trace
                .norm_fiber_length
                .push(l / mtus[m].parameters().optimal_fiber_length);
            trace.norm_fiber_velocity.push(fiber.norm_fiber_velocity);
            trace.pennation_angle.push(fiber.pennation_angle);
            trace.force.push(fiber.along_tendon);
            trace.penalty.push(penalty);
        }
    }
    let torques = torques(model, trial, &traces);
    Ok(CeinmsRun {
        time: trial.time.clone(),
        mtu_names: names.iter().map(|n| n.to_string()).collect(),
        dof_names: model.dofs().iter().map(|d| d.name.clone()).collect(),
        penalty: traces.iter().map(CeinmsMtuTrace::total_penalty).collect(),
        traces,
        torques,
        hybrid: Some(hybrid),
    })
}

/// `mtu` with its elastic equilibrium solved by Newton's method on the same bracket
/// (`RootFinder::Newton`, `EquilibriumSettings::CEINMS`'s tolerance); a rigid tendon as it is.
fn newton_equilibrium(mtu: &Mtu) -> impulso_hill::Result<Mtu> {
    let mut options = *mtu.options();
    if options.tendon == TendonModel::Rigid {
        return Ok(mtu.clone());
    }
    options.equilibrium = EquilibriumSettings {
        root_finder: RootFinder::Newton,
        force_tolerance: EquilibriumSettings::CEINMS.force_tolerance,
        ..options.equilibrium
    };
    Mtu::new(mtu.parameters().clone(), mtu.curves().clone(), options)
}

/// Frame `k` of elastic MTU `m` at activation `a` as CEINMS's online run computes it
/// (`updateFibreLength`, `updateFibreVelocity`, `updateMuscleForce`): the equilibrium from
/// `state` (which advances: pass a copy to evaluate a candidate), then the fibre velocity
/// `v0 + w l_m` of the frame's `line` (`online_line`: CEINMS's window with the candidate's
/// fibre length as its newest point, `updateFibreLengthAndVelocity_HYBRID`) and the fibre
/// force along the tendon at it.
fn elastic_frame(
    mtu: &Mtu,
    state: &mut MtuState,
    (v0, w): (f64, f64),
    trial: &ScheduledTrial,
    m: usize,
    k: usize,
    a: f64,
) -> impulso_hill::Result<MtuOutput> {
    let mut o = mtu.step(state, trial.mtu_lengths[m][k], a, frame_dt(trial, k))?;
    o.fiber_velocity = v0 + w * o.fiber_length;
    o.fiber = mtu.fiber_forces(o.fiber_length, o.fiber_velocity, a);
    o.force = o.fiber.along_tendon;
    Ok(o)
}

/// CEINMS's online velocity at frame `k` (the slope at the newest point of the spline
/// through the last [`ONLINE_WINDOW`] fibre lengths, as `impulso_hill::OnlineWindow`) as an
/// affine function `v0 + w l_m` of the frame's fibre length `l_m`, from the fibre lengths of
/// the frames before (`history`, at least `k` of them) and the trial's times (strictly
/// increasing): the slope is linear in the lengths, so two spline solves per frame serve the
/// frame's every evaluation.
fn online_line(time: &[f64], history: &[f64], k: usize) -> (f64, f64) {
    let from = (k + 1).saturating_sub(ONLINE_WINDOW);
    let n = k + 1 - from;
    let (mut lengths, mut unit) = ([0.0; ONLINE_WINDOW], [0.0; ONLINE_WINDOW]);
    lengths[..n - 1].copy_from_slice(&history[from..k]);
    unit[n - 1] = 1.0;
    let x = &time[from..=k];
    (
        last_knot_slope(x, &lengths[..n]),
        last_knot_slope(x, &unit[..n]),
    )
}

/// The step from frame `k - 1` to frame `k`, s (0 at the first frame).
fn frame_dt(trial: &ScheduledTrial, k: usize) -> f64 {
    if k == 0 {
        0.0
    } else {
        trial.time[k] - trial.time[k - 1]
    }
}

/// The torque of each DOF at each frame from the MTU forces of `traces`.
fn torques(
    model: &CeinmsModel,
    trial: &ScheduledTrial,
    traces: &[CeinmsMtuTrace],
) -> Vec<Vec<f64>> {
    model
        .dofs()
        .iter()
        .zip(&trial.moment_arms)
        .map(|(dof, arms)| {
            (0..trial.frames())
                .map(|k| {
                    dof.mtus
                        .iter()
                        .zip(arms)
                        .fold(0.0, |torque, (&m, r)| torque + traces[m].force[k] * r[k])
                })
                .collect()
        })
        .collect()
}
