//! The EMG-assisted mode on a [`Model`]: frame by frame ([`Model::step_hybrid_prescribed`],
//! no allocation) or over a prepared trial ([`Model::simulate_hybrid`]).
//!
//! At each frame the excitations of the free MTUs (synthesised and adjusted) are chosen by
//! [`FrameSolver`] from the state the previous frames left (activation filters, fibre
//! history), the others are the drive's; the adjusted MTUs track the drive's excitation, which
//! enters the filter after the electromechanical delay, so the delayed excitation is what is
//! tracked and replaced. The state then advances with the chosen excitations.

use impulso_core::TimeSeries;
use impulso_hill::{
    EquilibriumSettings, Mtu, MtuOutput, MtuState, ONLINE_WINDOW, OnlineWindow, TendonModel,
    VelocityEstimate, last_knot_slope, rigid_frame, with_online_velocity,
};

use super::{FrameProblem, FrameSolution, FrameSolver, HybridRole, HybridRoles, HybridWeights};
use crate::error::check_len;
use crate::model::{Clock, Model, TimeBase, finite_excitation};
use crate::output::{FrameOutput, MtuColumns, TrialOutput};
use crate::{ModelError, PreparedTrial, Result};

/// The optimisation state of a hybrid run on one model: the roles, the weights, the solver
/// and its buffers, the previous frame's solution (the warm start).
#[derive(Debug, Clone)]
pub struct HybridRun {
    roles: HybridRoles,
    weights: HybridWeights,
    free: Vec<usize>,
    solver: FrameSolver,
    x: Vec<f64>,
    tracked: Vec<Option<f64>>,
    arms: Vec<f64>,
    fixed: Vec<f64>,
    delayed: Vec<f64>,
    fibre: Vec<(f64, f64)>,
    last: FrameSolution,
    /// The MTUs a first descent evaluates (`HybridOptions::presolve`), when there is one.
    presolve: Option<Vec<Mtu>>,
    /// The excitations were set before the first frame (`HybridStart::PreviousInput`).
    started: bool,
    /// With `TimeBase::FrameTimes`: the online spline's window on the frame times.
    times: Option<TimeWindow>,
    /// Per MTU: the online velocity of the frame as `v0 + w l_m` (elastic, frame times).
    lines: Vec<(f64, f64)>,
    /// Per fixed MTU: its frame as evaluated (activation, state, window, output), committed
    /// as it is when the activation is the same.
    pending: Vec<Option<(f64, MtuState, OnlineWindow, MtuOutput)>>,
}

/// The last [`ONLINE_WINDOW`] frame times (s) and each MTU's fibre lengths at them, for the
/// online spline velocity on the frame times: its slope at the newest point is linear in the
/// lengths, `v0 + w l_m` with `l_m` the frame's, so two spline solves per MTU and frame serve
/// every evaluation of the frame (`OnlineWindow` would recompute its weights at every push,
/// the spacing of times in s changing in the last bit).
#[derive(Debug, Clone)]
struct TimeWindow {
    time: [f64; ONLINE_WINDOW],
    len: usize,
    /// Per MTU, the fibre lengths at `time[..len]` (the newest: the frame being solved).
    lengths: Vec<[f64; ONLINE_WINDOW]>,
    /// The slope's weight of the newest length.
    weight: f64,
}

impl TimeWindow {
    fn new(n_mtus: usize) -> Self {
        TimeWindow {
            time: [0.0; ONLINE_WINDOW],
            len: 0,
            lengths: vec![[0.0; ONLINE_WINDOW]; n_mtus],
            weight: 0.0,
        }
    }

    /// A new frame at `at` s: the oldest point leaves a full window.
    fn open(&mut self, at: f64) {
        if self.len == ONLINE_WINDOW {
            self.time.copy_within(1.., 0);
            for l in &mut self.lengths {
                l.copy_within(1.., 0);
            }
            self.len -= 1;
        }
        self.time[self.len] = at;
        self.len += 1;
        let mut unit = [0.0; ONLINE_WINDOW];
        unit[self.len - 1] = 1.0;
        self.weight = last_knot_slope(&self.time[..self.len], &unit[..self.len]);
    }

    /// Sets MTU `m`'s fibre length at the frame being solved.
    fn set(&mut self, m: usize, length: f64) {
        self.lengths[m][self.len - 1] = length;
    }

    /// MTU `m`'s slope with its frame's length as set.
    fn slope(&self, m: usize) -> f64 {
        last_knot_slope(&self.time[..self.len], &self.lengths[m][..self.len])
    }

    /// MTU `m`'s slope as `(v0, w)`: `v0 + w l_m` for a frame length `l_m`.
    fn line(&mut self, m: usize) -> (f64, f64) {
        self.set(m, 0.0);
        (self.slope(m), self.weight)
    }
}

/// `o` (an elastic MTU's equilibrium) with the online velocity `v0 + w l_m` of `line` and the
/// fibre force along the tendon at it (CEINMS's `updateMuscleForce`).
fn on_line(mtu: &Mtu, (v0, w): (f64, f64), a: f64, mut o: MtuOutput) -> MtuOutput {
    o.fiber_velocity = v0 + w * o.fiber_length;
    o.fiber = mtu.fiber_forces(o.fiber_length, o.fiber_velocity, a);
    o.force = o.fiber.along_tendon;
    o
}

impl HybridRun {
    /// The roles and weights for `model` (its MTUs must be those `roles` was built for).
    pub fn new(model: &Model, roles: HybridRoles, weights: HybridWeights) -> Result<Self> {
        check_len("hybrid roles", model.mtus.len(), roles.roles().len())?;
        let free: Vec<usize> = roles.free().collect();
        let (n, d) = (free.len(), model.dof_names.len());
        Ok(HybridRun {
            solver: FrameSolver::new(n, d),
            x: vec![0.0; n],
            tracked: vec![None; n],
            arms: vec![0.0; n * d],
            fixed: vec![0.0; d],
            delayed: vec![0.0; model.mtus.len()],
            fibre: vec![(0.0, 0.0); model.mtus.len()],
            last: FrameSolution::default(),
            presolve: None,
            started: false,
            times: (model.options.time_base == TimeBase::FrameTimes)
                .then(|| TimeWindow::new(model.mtus.len())),
            lines: vec![(0.0, 0.0); model.mtus.len()],
            pending: vec![None; model.mtus.len()],
            roles,
            weights,
            free,
        })
    }

    /// The roles.
    pub fn roles(&self) -> &HybridRoles {
        &self.roles
    }

    /// The weights.
    pub fn weights(&self) -> HybridWeights {
        self.weights
    }

    /// What the last frame's solve reached.
    pub fn last(&self) -> FrameSolution {
        self.last
    }

    /// Each frame first descended with the elastic MTUs' equilibrium solved by `settings`
    /// (with an elastic MTU among the free ones), then from that result with the model's own:
    /// the first descent on a smooth, cheap force (Newton's equilibrium), the second to the
    /// model's numbers.
    pub fn with_presolve(mut self, model: &Model, settings: EquilibriumSettings) -> Result<Self> {
        let mtus = model
            .mtus
            .iter()
            .map(|mtu| {
                let mut options = *mtu.options();
                options.equilibrium = settings;
                Mtu::new(mtu.parameters().clone(), mtu.curves().clone(), options)
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        self.presolve = Some(mtus);
        Ok(self)
    }

    /// The free MTUs start the first frame from `previous` (one excitation per MTU of the
    /// model, clamped to `[0, 1]`), not from their own excitation of that frame.
    fn start_from(&mut self, previous: &[f64]) {
        for (x, &m) in self.x.iter_mut().zip(&self.free) {
            *x = previous[m].clamp(0.0, 1.0);
        }
        self.started = true;
    }
}

/// Where the free MTUs' excitations start the first frame of a hybrid trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HybridStart {
    /// From their own excitation of that frame (after the delay).
    #[default]
    Excitation,
    /// From the last input of the filter before the first frame: the last sample of the
    /// trial's warm-up (`PreparedTrial::warm_up`), 0 without one (CEINMS 0.9's
    /// `getPastEmgs` at rest).
    PreviousInput,
}

/// How [`Model::simulate_hybrid_with`] runs a hybrid trial (the default is
/// [`Model::simulate_hybrid`]'s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HybridOptions<'a> {
    /// With an elastic MTU among the free ones, a first descent with this equilibrium
    /// (CEINMS's runs: Newton's method, `EquilibriumSettings::CEINMS`) before the descent with
    /// the model's own ([`HybridRun::with_presolve`]); `None`: one descent.
    pub presolve: Option<EquilibriumSettings>,
    /// Where the first frame starts.
    pub start: HybridStart,
    /// Per MTU, one excitation per frame that the state advances with instead of the
    /// solution's (each frame then solved from the state they lead to: to compare optimisers
    /// from the same state); the outputs are those of these excitations, the solutions are in
    /// [`HybridOutput::excitations`].
    pub along: Option<&'a [Vec<f64>]>,
}

/// A hybrid trial: the model's outputs (the `Excitation` columns hold the excitations used,
/// after the delay: the chosen ones for the free MTUs) and each frame's objective.
#[derive(Debug, Clone)]
pub struct HybridOutput {
    /// The outputs, as [`Model::simulate`] gives them.
    pub output: TrialOutput,
    /// The objective reached at each frame.
    pub objective: Vec<f64>,
    /// The objective at the start of each frame's (last) descent.
    pub start_objective: Vec<f64>,
    /// Per MTU, the excitation each frame's solve chose (the drive's for the fixed MTUs).
    pub excitations: Vec<Vec<f64>>,
    /// Force evaluations over the trial.
    pub evaluations: usize,
}

impl Model {
    /// One hybrid frame from given MTU lengths and moment arms (as
    /// [`Model::step_prescribed`]), the drive's current excitations and the moments to track
    /// (N·m, one per DOF of the subject). Allocates nothing. The frame output's excitations
    /// are those used after the delay. After an error, [`Model::reset`] before stepping on.
    pub fn step_hybrid_prescribed(
        &mut self,
        mtu_lengths: &[f64],
        moment_arms: &[f64],
        excitations: &[f64],
        target_moments: &[f64],
        run: &mut HybridRun,
    ) -> Result<&FrameOutput> {
        if self.options.time_base == TimeBase::FrameTimes {
            return Err(ModelError::input(
                "Model::step_hybrid_prescribed",
                "steps from the trial's frame times need the trial: use simulate_hybrid",
            ));
        }
        let clock = self.clock();
        self.hybrid_frame(
            mtu_lengths,
            moment_arms,
            excitations,
            target_moments,
            run,
            clock,
            None,
            &mut |_, _, _, _, _| {},
        )?;
        Ok(&self.out)
    }

    /// Runs `trial` from rest in the hybrid mode (the model's own state is left alone),
    /// tracking `moments` (a column per DOF of the subject, by name, interpolated at the
    /// trial's times; it must span them).
    pub fn simulate_hybrid(
        &self,
        trial: &PreparedTrial,
        moments: &TimeSeries,
        roles: HybridRoles,
        weights: HybridWeights,
    ) -> Result<HybridOutput> {
        self.simulate_hybrid_with(trial, moments, roles, weights, HybridOptions::default())
    }

    /// [`Model::simulate_hybrid`] with `options`: a first descent with another equilibrium,
    /// where the first frame starts, excitations to follow. A trial's warm-up
    /// (`PreparedTrial::scheduled`) is stepped through the filters first; with
    /// `TimeBase::FrameTimes` each step and the online spline's abscissa are the trial's frame
    /// times.
    pub fn simulate_hybrid_with(
        &self,
        trial: &PreparedTrial,
        moments: &TimeSeries,
        roles: HybridRoles,
        weights: HybridWeights,
        options: HybridOptions<'_>,
    ) -> Result<HybridOutput> {
        self.check_trial(trial)?;
        if self.options.velocity == VelocityEstimate::TrialSpline {
            return Err(ModelError::input(
                "hybrid mode",
                "whole-trial spline velocities are not causal: use the online or history velocity",
            ));
        }
        let n = trial.len();
        let n_mtus = self.mtus.len();
        if let Some(along) = options.along {
            check_len("excitations to follow (MTUs)", n_mtus, along.len())?;
            for e in along {
                check_len("excitations to follow (frames)", n, e.len())?;
            }
        }
        let targets = moments
            .select(&self.dof_names)
            .and_then(|m| m.resample_at(trial.time()))
            .map_err(|e| ModelError::input("inverse-dynamics moments to track", e.to_string()))?;
        let mut model = self.clone();
        model.reset();
        for j in 0..trial.delay().samples() {
            model.preload(&trial.pre_roll_frame(j))?;
        }
        let mut previous = vec![0.0; n_mtus];
        for (m, (filter, p)) in model.filters.iter_mut().zip(&mut previous).enumerate() {
            for &e in trial.warm_up(m) {
                filter.step(e)?;
                *p = e;
            }
        }
        let mut run = HybridRun::new(&model, roles, weights)?;
        if let Some(settings) = options.presolve {
            run = run.with_presolve(&model, settings)?;
        }
        if options.start == HybridStart::PreviousInput {
            run.start_from(&previous);
        }
        let (n_pairs, n_dofs) = (model.pairs.len(), model.dof_names.len());
        let mut columns: Vec<MtuColumns> =
            (0..n_mtus).map(|_| MtuColumns::with_frames(n)).collect();
        let (mut lengths, mut arms, mut e, mut goal, mut follow) = (
            vec![0.0; n_mtus],
            vec![0.0; n_pairs],
            vec![0.0; n_mtus],
            vec![0.0; n_dofs],
            vec![0.0; n_mtus],
        );
        let mut objective = Vec::with_capacity(n);
        let mut start_objective = Vec::with_capacity(n);
        let mut chosen = vec![Vec::with_capacity(n); n_mtus];
        let mut evaluations = 0;
        let time = trial.time();
        for k in 0..n {
            for m in 0..n_mtus {
                lengths[m] = trial.geometry().mtu_length(m)[k];
                e[m] = trial.excitation(m)[k];
            }
            for (p, r) in arms.iter_mut().enumerate() {
                *r = trial.geometry().moment_arm(p)[k];
            }
            for (d, g) in goal.iter_mut().enumerate() {
                *g = targets.column_at(d)[k];
            }
            let clock = match model.options.time_base {
                TimeBase::Rate => model.clock(),
                TimeBase::FrameTimes => Clock {
                    frame: k,
                    at: time[k],
                    scale: 1.0,
                    dt: if k == 0 { 0.0 } else { time[k] - time[k - 1] },
                },
            };
            let commit = options.along.map(|along| {
                for (f, a) in follow.iter_mut().zip(along) {
                    *f = a[k];
                }
                follow.as_slice()
            });
            model.hybrid_frame(
                &lengths,
                &arms,
                &e,
                &goal,
                &mut run,
                clock,
                commit,
                &mut |m, e, a, l, o| columns[m].push(e, a, l, o),
            )?;
            objective.push(run.last.objective);
            start_objective.push(run.last.start_objective);
            evaluations += run.last.evaluations;
            for (c, &x) in chosen.iter_mut().zip(&run.delayed) {
                c.push(x);
            }
        }
        for (c, f) in columns.iter_mut().zip(&model.filters) {
            c.clamped_excitations = f.clamped_samples();
        }
        Ok(HybridOutput {
            output: model.assemble(trial, columns),
            objective,
            start_objective,
            excitations: chosen,
            evaluations,
        })
    }

    /// One hybrid frame at `clock`; the state advances with the solution, or with `commit`
    /// (one excitation per MTU) when given; `sink(m, e, a, l_mt, output)` sees each MTU's
    /// committed frame.
    #[allow(clippy::too_many_arguments)]
    fn hybrid_frame(
        &mut self,
        mtu_lengths: &[f64],
        moment_arms: &[f64],
        excitations: &[f64],
        target_moments: &[f64],
        run: &mut HybridRun,
        clock: Clock,
        commit: Option<&[f64]>,
        sink: &mut dyn FnMut(usize, f64, f64, f64, &MtuOutput),
    ) -> Result<()> {
        let n_mtus = self.mtus.len();
        check_len("MTU lengths", n_mtus, mtu_lengths.len())?;
        check_len("moment arms", self.pairs.len(), moment_arms.len())?;
        check_len("excitations", n_mtus, excitations.len())?;
        check_len("target moments", self.dof_names.len(), target_moments.len())?;
        check_len("hybrid roles", n_mtus, run.roles.roles().len())?;
        if let Some(d) = target_moments.iter().position(|t| !t.is_finite()) {
            return Err(ModelError::Dof {
                dof: self.dof_names[d].clone(),
                grid: false,
                reason: format!("the moment to track is non-finite at frame {}", self.frames),
            });
        }
        if self.options.velocity == VelocityEstimate::TrialSpline {
            return Err(ModelError::input(
                "hybrid mode",
                "whole-trial spline velocities need the whole trial",
            ));
        }
        let online = self.options.velocity == VelocityEstimate::OnlineSpline;
        // Per MTU: online with a rigid tendon (its fibre length and velocity are the
        // geometry's, whatever the activation).
        let rigid_online = |mtu: &Mtu| online && mtu.options().tendon == TendonModel::Rigid;
        if let (Some(times), true) = (run.times.as_mut(), online) {
            times.open(clock.at);
        }
        for (m, &e) in excitations.iter().enumerate() {
            finite_excitation(&self.mtu_names[m], e, self.frames)?;
            run.delayed[m] = self.delay_lines[m].push(e).clamp(0.0, 1.0);
            if !online {
                continue;
            }
            if rigid_online(&self.mtus[m]) {
                // Rigid tendon: the fibre length and its online velocity do not depend on
                // the activation, so the window advances now.
                let l = self.mtus[m].rigid_fiber_length(mtu_lengths[m]);
                let v = match run.times.as_mut() {
                    Some(times) => {
                        times.set(m, l);
                        times.slope(m)
                    }
                    None => self.windows[m].push(clock.at, l) * clock.scale,
                };
                run.fibre[m] = (l, v);
            } else if let Some(times) = run.times.as_mut() {
                run.lines[m] = times.line(m);
            }
        }
        let d = self.dof_names.len();
        let on_times = online && run.times.is_some();
        // MTU m's frame (of `mtus`: the model's or the presolve's) at activation a, from the
        // state of the previous frame, which `state` and `window` (copies) then hold.
        let frame = |mtus: &[Mtu],
                     fibre: &[(f64, f64)],
                     lines: &[(f64, f64)],
                     m: usize,
                     a: f64,
                     state: &mut MtuState,
                     window: &mut OnlineWindow|
         -> impulso_hill::Result<MtuOutput> {
            let mtu = &mtus[m];
            if rigid_online(mtu) {
                let (l, v) = fibre[m];
                rigid_frame(mtu, clock.frame, mtu_lengths[m], l, v, a)
            } else if on_times {
                let o = mtu.step(state, mtu_lengths[m], a, clock.dt)?;
                Ok(on_line(mtu, lines[m], a, o))
            } else if online {
                mtu.step(state, mtu_lengths[m], a, clock.dt)
                    .map(|o| with_online_velocity(mtu, window, clock.at, clock.scale, a, o))
            } else {
                mtu.step(state, mtu_lengths[m], a, clock.dt)
            }
        };
        // The force of MTU m at excitation e. An input the MTU refuses fails again, with its
        // message, when the frame is committed below.
        let force = |model: &Model,
                     mtus: &[Mtu],
                     fibre: &[(f64, f64)],
                     lines: &[(f64, f64)],
                     m: usize,
                     e: f64|
         -> f64 {
            let a = model.filters[m].preview(e);
            let (mut state, mut window) = (model.states[m], model.windows[m]);
            frame(mtus, fibre, lines, m, a, &mut state, &mut window).map_or(f64::NAN, |o| o.force)
        };
        run.fixed.fill(0.0);
        run.arms.fill(0.0);
        let mut fixed_squares = 0.0;
        for (m, role) in run.roles.roles().iter().enumerate() {
            run.pending[m] = None;
            if *role != HybridRole::Fixed {
                continue;
            }
            let a = self.filters[m].preview(run.delayed[m]);
            let (mut state, mut window) = (self.states[m], self.windows[m]);
            let f = match frame(
                &self.mtus,
                &run.fibre,
                &run.lines,
                m,
                a,
                &mut state,
                &mut window,
            ) {
                Ok(o) => {
                    run.pending[m] = Some((a, state, window, o));
                    o.force
                }
                Err(_) => f64::NAN,
            };
            for (p, &(pm, j)) in self.pairs.iter().enumerate() {
                if pm == m {
                    run.fixed[j] += moment_arms[p] * f;
                }
            }
            fixed_squares += run.delayed[m] * run.delayed[m];
        }
        for (i, &m) in run.free.iter().enumerate() {
            run.tracked[i] =
                (run.roles.roles()[m] == HybridRole::Adjusted).then_some(run.delayed[m]);
            if self.frames == 0 && !run.started {
                run.x[i] = run.delayed[m];
            }
        }
        for (p, &(m, j)) in self.pairs.iter().enumerate() {
            if let Ok(i) = run.free.binary_search(&m) {
                run.arms[i * d + j] = moment_arms[p];
            }
        }
        let problem = FrameProblem {
            fixed_moments: &run.fixed,
            target_moments,
            fixed_excitation_squares: fixed_squares,
            arms: &run.arms,
            tracked: &run.tracked,
            weights: run.weights,
        };
        let model: &Model = self;
        let (fibre, lines) = (&run.fibre, &run.lines);
        let free = &run.free;
        let mut evaluations = 0;
        let elastic_free = free
            .iter()
            .any(|&m| model.mtus[m].options().tendon != TendonModel::Rigid);
        if let (Some(presolve), true) = (&run.presolve, elastic_free) {
            evaluations += run
                .solver
                .solve(
                    &problem,
                    &|i: usize, e: f64| force(model, presolve, fibre, lines, free[i], e),
                    &mut run.x,
                )
                .evaluations;
        }
        let mut solution = run.solver.solve(
            &problem,
            &|i: usize, e: f64| force(model, &model.mtus, fibre, lines, free[i], e),
            &mut run.x,
        );
        solution.evaluations += evaluations;
        run.last = solution;
        for (i, &m) in run.free.iter().enumerate() {
            run.delayed[m] = run.x[i];
        }
        self.out.mtu_length_mut().copy_from_slice(mtu_lengths);
        self.out.moment_arms.copy_from_slice(moment_arms);
        self.out.clamped = false;
        for (m, &l_mt) in mtu_lengths.iter().enumerate() {
            let e = commit.map_or(run.delayed[m], |c| c[m]);
            let a = self.filters[m].step(e)?;
            let o = match run.pending[m].take() {
                // The fixed MTU's frame as evaluated, at the same activation.
                Some((evaluated, state, window, o)) if evaluated == a => {
                    self.states[m] = state;
                    self.windows[m] = window;
                    o
                }
                _ if rigid_online(&self.mtus[m]) || on_times => {
                    let (mut state, mut window) = (self.states[m], self.windows[m]);
                    let o = frame(
                        &self.mtus,
                        &run.fibre,
                        &run.lines,
                        m,
                        a,
                        &mut state,
                        &mut window,
                    )?;
                    self.states[m] = state;
                    self.windows[m] = window;
                    o
                }
                _ => self.step_mtu(m, l_mt, a, clock)?,
            };
            if let (Some(times), true) = (run.times.as_mut(), online) {
                times.set(m, o.fiber_length);
            }
            self.out.set_mtu(m, e, a, l_mt, &o);
            sink(m, e, a, l_mt, &o);
        }
        self.finish_frame();
        Ok(())
    }
}
