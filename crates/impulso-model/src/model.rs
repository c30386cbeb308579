//! [`Model`]: a subject prepared for execution, frame by frame ([`Model::step`], no allocation)
//! or over a whole trial ([`Model::simulate`], MTUs in parallel), with identical numbers.

use rayon::prelude::*;

use impulso_activation::{
    ActivationFilter, ActivationParameters, ActivationShape, DelayLine, ElectromechanicalDelay,
    Startup,
};
use impulso_core::spline::{CubicSpline, EndCondition};
use impulso_hill::{
    EquilibriumSettings, Mtu, MtuOptions, MtuOutput, MtuParameters, MtuState, OnlineWindow, Status,
    TendonModel, VelocityEstimate, online_spline_velocity, rigid_frame, with_online_velocity,
};
use impulso_kinematics::{FrameBuffer, MtuKinematics};

use crate::error::check_len;
use crate::lanes::FrameLanes;
use crate::output::{FrameOutput, MtuColumns, MtuTrace, TrialOutput};
use crate::prepared::{PreparedTrial, delay_at};
use crate::subject::{Subject, kinematics_dof, kinematics_mtu};
use crate::{ExcitationProblem, ModelError, MtuPart, Result, SamplePlace};

/// Below this many MTU-frames, [`Model::simulate`] stays on one thread.
const PARALLEL_WORK: usize = 20_000;

/// How the model computes what the subject does not say: the activation start-up, the
/// elastic-equilibrium solver, the fibre-velocity estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    /// How the activation filter starts (default CEINMS 0.9's rule).
    pub startup: Startup,
    /// The shape non-linearity (default exponential; piecewise needs shape factors in
    /// `(0, 0.12]`, refused naming the MTU otherwise).
    pub activation_shape: ActivationShape,
    /// The elastic-equilibrium solver (default Newton to 1e-10 N on CEINMS's bracket;
    /// `EquilibriumSettings::CEINMS_BRENT` takes CEINMS's own steps).
    pub equilibrium: EquilibriumSettings,
    /// Past fibre lengths in the streaming velocity estimate (1–3; 3 as CEINMS).
    pub velocity_history: usize,
    /// Fibre velocity: from the fibre-length history (causal); from the spline through the
    /// last 15 fibre lengths (causal, CEINMS 0.9 online); or, [`Model::simulate`] only,
    /// through the whole trial (CEINMS 0.9 offline). With an elastic tendon and a spline
    /// velocity the equilibrium is solved with the history velocity and the force is then the
    /// fibre's along the tendon at the spline's velocity, as CEINMS logs it.
    pub velocity: VelocityEstimate,
    /// Where the time steps come from: the rate (default) or, [`Model::simulate`] only, the
    /// trial's own frame times (unevenly spaced or not, as CEINMS 0.9 takes them).
    pub time_base: TimeBase,
}

/// Where the model's time steps come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeBase {
    /// Steps of `1 / rate`; the online spline's abscissa is the frame number, scaled by the
    /// rate (its weights computed once).
    #[default]
    Rate,
    /// The differences of the trial's frame times (CEINMS 0.9's `dt`, which it takes from the
    /// rows it reads); the splines go through the times in s. [`Model::simulate`] only: a
    /// stepped frame has no time.
    FrameTimes,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            startup: Startup::Ceinms,
            activation_shape: ActivationShape::Exponential,
            equilibrium: EquilibriumSettings::CEINMS,
            velocity_history: 3,
            velocity: VelocityEstimate::History,
            time_base: TimeBase::Rate,
        }
    }
}

impl ModelOptions {
    /// CEINMS 0.9 offline, step for step: whole-trial spline velocities (rigid tendons) and
    /// Brent's solver to 1e-6 m (elastic tendons). With a rigid tendon this reproduces
    /// CEINMS's stiff outputs to their print precision; it cannot [`Model::step`]. With an
    /// elastic tendon it keeps the history velocity; set `velocity` to
    /// `VelocityEstimate::TrialSpline` as well to reproduce CEINMS's elastic offline outputs
    /// (the force at the whole-trial spline's velocity).
    pub fn ceinms_offline(tendon: TendonModel) -> Self {
        ModelOptions {
            equilibrium: EquilibriumSettings::CEINMS_BRENT,
            velocity: match tendon {
                TendonModel::Rigid => VelocityEstimate::TrialSpline,
                TendonModel::ElasticEquilibrium => VelocityEstimate::History,
            },
            ..ModelOptions::default()
        }
    }

    /// CEINMS 0.9 online, step for step: the 15-point spline velocity
    /// (`VelocityEstimate::OnlineSpline`) and, with an elastic tendon, Brent's solver to
    /// 1e-6 m. It can [`Model::step`], with a rigid or an equilibrium-elastic tendon.
    pub fn ceinms_online() -> Self {
        ModelOptions {
            equilibrium: EquilibriumSettings::CEINMS_BRENT,
            velocity: VelocityEstimate::OnlineSpline,
            ..ModelOptions::default()
        }
    }
}

/// The subject's kinematics and where its MTUs and pairs are in them.
#[derive(Debug, Clone)]
struct Bound {
    kinematics: MtuKinematics,
    buffer: FrameBuffer,
    /// Subject MTU → kinematics MTU.
    mtu: Vec<usize>,
    /// Subject pair → kinematics moment-arm pair.
    pair: Vec<usize>,
    angle_dofs: Vec<String>,
}

impl Bound {
    fn new(subject: &Subject, k: &MtuKinematics, pairs: &[(usize, usize)]) -> Result<Self> {
        let mtu = subject
            .mtus
            .iter()
            .map(|m| {
                kinematics_mtu(k, m).ok_or_else(|| {
                    ModelError::mtu(m.name.as_str(), MtuPart::Kinematics, "no spline")
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let pair = pairs
            .iter()
            .map(|&(m, d)| {
                let kd = kinematics_dof(k, &subject.dofs[d]);
                k.moment_arm_pairs()
                    .iter()
                    .position(|&(km, kdof)| km == mtu[m] && Some(kdof) == kd)
                    .ok_or_else(|| {
                        ModelError::mtu(
                            subject.mtus[m].name.as_str(),
                            MtuPart::Kinematics,
                            format!("no moment arm about '{}'", subject.dofs[d]),
                        )
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Bound {
            buffer: k.buffer(),
            angle_dofs: k.dofs().iter().map(|d| d.name.clone()).collect(),
            kinematics: k.clone(),
            mtu,
            pair,
        })
    }
}

/// A subject prepared for open-loop execution at one sample rate: its MTUs (`impulso-hill`),
/// activation filters and delay lines (`impulso-activation`) and kinematics
/// (`impulso-kinematics`), with the state of a run.
///
/// * [`Model::step`]`(angles, excitations)` advances one frame from joint angles, and
///   [`Model::step_prescribed`] from given MTU lengths and moment arms; the excitations are
///   those of the current instant (the model applies the delay). Neither allocates.
/// * [`Model::simulate`] runs a [`PreparedTrial`] (MTUs on several threads); its numbers are
///   exactly those of stepping the same frames after [`Model::preload`]ing the trial's
///   pre-roll.
/// * [`Model::simulate_mtu`] runs one MTU with given parameters into an [`MtuTrace`] (for
///   calibration).
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) mtu_names: Vec<String>,
    pub(crate) dof_names: Vec<String>,
    pub(crate) mtus: Vec<Mtu>,
    pub(crate) filters: Vec<ActivationFilter>,
    pub(crate) states: Vec<MtuState>,
    pub(crate) windows: Vec<OnlineWindow>,
    pub(crate) delay_lines: Vec<DelayLine>,
    pub(crate) pairs: Vec<(usize, usize)>,
    kinematics: Option<Bound>,
    pub(crate) rate: f64,
    pub(crate) dt: f64,
    pub(crate) delay: ElectromechanicalDelay,
    pub(crate) options: ModelOptions,
    pub(crate) out: FrameOutput,
    pub(crate) frames: usize,
    /// The MTUs-in-lanes path of [`Model::step`], when the options allow it.
    lanes: Option<FrameLanes>,
}

impl Model {
    /// Prepares `subject` (validated again) to run at `rate` Hz, the rate of the trial's
    /// kinematics; the electromechanical delay must be a whole number of samples at it.
    pub fn new(subject: &Subject, rate: f64, options: ModelOptions) -> Result<Self> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(ModelError::input(
                "model rate",
                format!("{rate} Hz: must be > 0"),
            ));
        }
        Model::with_delay(subject, rate, delay_at(subject, rate)?, options)
    }

    /// [`Model::new`] with the delay given (a scheduled trial's is in its schedule).
    fn with_delay(
        subject: &Subject,
        rate: f64,
        delay: ElectromechanicalDelay,
        options: ModelOptions,
    ) -> Result<Self> {
        subject.validate_for(options.activation_shape)?;
        let tendon = subject.tendon;
        let curves = subject
            .curves
            .curve_sets(subject.mtus.iter().map(|m| m.name.as_str()))?;
        let mtu_options = MtuOptions {
            tendon,
            velocity_history: options.velocity_history,
            clip_velocity: true,
            equilibrium: options.equilibrium,
        };
        let mtus = curves
            .into_iter()
            .enumerate()
            .map(|(m, curves)| Mtu::new(subject.hill_parameters(m), curves, mtu_options))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let filters = subject
            .mtus
            .iter()
            .map(|m| {
                ActivationFilter::with_shape(
                    m.name.clone(),
                    m.activation_parameters(),
                    options.startup,
                    options.activation_shape,
                )
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let pairs = subject.moment_arm_pairs();
        let kinematics = subject
            .kinematics
            .as_ref()
            .map(|k| Bound::new(subject, k, &pairs))
            .transpose()?;
        let n = mtus.len();
        Ok(Model {
            mtu_names: subject.mtus.iter().map(|m| m.name.clone()).collect(),
            dof_names: subject.dofs.clone(),
            states: vec![MtuState::new(); n],
            windows: vec![OnlineWindow::new(); n],
            delay_lines: vec![DelayLine::new(delay, 0.0); n],
            out: FrameOutput::new(n, pairs.len(), subject.dofs.len()),
            mtus,
            filters,
            pairs,
            kinematics,
            rate,
            dt: 1.0 / rate,
            delay,
            options,
            frames: 0,
            lanes: FrameLanes::new(options.velocity, n),
        })
    }

    /// A model at the rate and with the delay of `trial` (the subject's, or none for a
    /// [`PreparedTrial::scheduled`] trial, whose schedule applies it).
    pub fn for_trial(
        subject: &Subject,
        trial: &PreparedTrial,
        options: ModelOptions,
    ) -> Result<Self> {
        Model::with_delay(subject, trial.rate(), trial.delay(), options)
    }

    /// The MTU names (output order).
    pub fn mtu_names(&self) -> &[String] {
        &self.mtu_names
    }

    /// The DOF names of the moments (output order).
    pub fn dof_names(&self) -> &[String] {
        &self.dof_names
    }

    /// The DOFs of the angles [`Model::step`] takes, in order (the kinematics' DOFs; empty
    /// without kinematics).
    pub fn angle_dofs(&self) -> &[String] {
        self.kinematics.as_ref().map_or(&[], |k| &k.angle_dofs)
    }

    /// The (MTU, DOF) pair of each moment arm.
    pub fn pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The sample rate, Hz.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The electromechanical delay.
    pub fn delay(&self) -> ElectromechanicalDelay {
        self.delay
    }

    /// The options.
    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// MTU `m` (its parameters, curves and options).
    ///
    /// # Panics
    ///
    /// If `m` is not below the number of MTUs (the subject's, in its order).
    pub fn mtu(&self, m: usize) -> &Mtu {
        &self.mtus[m]
    }

    /// The activation parameters of MTU `m`.
    ///
    /// # Panics
    ///
    /// If `m` is not below the number of MTUs.
    pub fn activation_parameters(&self, m: usize) -> ActivationParameters {
        self.filters[m].parameters()
    }

    /// Replaces MTU `m`'s parameters (validated; nothing changes on error) and resets the run.
    /// An `m` beyond the MTUs is an error.
    pub fn set_mtu_parameters(
        &mut self,
        m: usize,
        hill: MtuParameters,
        activation: ActivationParameters,
    ) -> Result<()> {
        let mut mtu = self
            .mtus
            .get(m)
            .ok_or(ModelError::MtuIndex {
                index: m,
                count: self.mtus.len(),
            })?
            .clone();
        mtu.set_parameters(hill)?;
        let mut filter = self.filters[m].clone();
        filter.set_parameters(activation)?;
        self.mtus[m] = mtu;
        self.filters[m] = filter;
        self.reset();
        Ok(())
    }

    /// Frames stepped since the last reset.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The last frame's output.
    pub fn output(&self) -> &FrameOutput {
        &self.out
    }

    /// Back to rest: delay lines empty (zero excitation), filters and MTU states reset.
    pub fn reset(&mut self) {
        self.delay_lines.iter_mut().for_each(DelayLine::reset);
        self.filters.iter_mut().for_each(ActivationFilter::reset);
        self.states.iter_mut().for_each(MtuState::reset);
        self.windows.iter_mut().for_each(OnlineWindow::reset);
        self.frames = 0;
    }

    /// Feeds one frame of excitations (the subject's MTU order) into the delay lines without
    /// advancing: call it `delay().samples()` times before the first [`Model::step`] to start
    /// with a known excitation history (a trial's pre-roll) instead of rest.
    pub fn preload(&mut self, excitations: &[f64]) -> Result<()> {
        check_len("excitations", self.mtus.len(), excitations.len())?;
        for (m, (line, &e)) in self.delay_lines.iter_mut().zip(excitations).enumerate() {
            finite_excitation(&self.mtu_names[m], e, self.frames)?;
            line.push(e);
        }
        Ok(())
    }

    /// One frame from joint angles (radians, one per [`Model::angle_dofs`]) and the MTUs'
    /// current excitations. Allocates nothing. After an error, [`Model::reset`] before
    /// stepping on.
    pub fn step(&mut self, angles: &[f64], excitations: &[f64]) -> Result<&FrameOutput> {
        let bound = self.kinematics.as_mut().ok_or_else(|| {
            ModelError::input(
                "Model::step",
                "the subject has no kinematics: use step_prescribed",
            )
        })?;
        bound.kinematics.evaluate(angles, &mut bound.buffer)?;
        let lengths = bound.buffer.lengths();
        for (l, &k) in self.out.mtu_length_mut().iter_mut().zip(&bound.mtu) {
            *l = lengths[k];
        }
        let arms = bound.buffer.moment_arms();
        for (r, &k) in self.out.moment_arms.iter_mut().zip(&bound.pair) {
            *r = arms[k];
        }
        self.out.clamped = bound.buffer.any_clamped();
        self.advance(excitations)
    }

    /// One frame from given MTU lengths (m, one per MTU) and moment arms (m, one per
    /// [`Model::pairs`]) and the MTUs' current excitations. Allocates nothing.
    pub fn step_prescribed(
        &mut self,
        mtu_lengths: &[f64],
        moment_arms: &[f64],
        excitations: &[f64],
    ) -> Result<&FrameOutput> {
        check_len("MTU lengths", self.mtus.len(), mtu_lengths.len())?;
        check_len("moment arms", self.pairs.len(), moment_arms.len())?;
        if let Some(p) = moment_arms.iter().position(|r| !r.is_finite()) {
            let (m, d) = self.pairs[p];
            return Err(ModelError::NonFiniteMomentArm {
                mtu: self.mtu_names[m].clone(),
                dof: self.dof_names[d].clone(),
                frame: self.frames,
            });
        }
        self.out.mtu_length_mut().copy_from_slice(mtu_lengths);
        self.out.moment_arms.copy_from_slice(moment_arms);
        self.out.clamped = false;
        self.advance(excitations)
    }

    /// Activation, MTU dynamics and moments for the frame whose geometry is in `self.out`.
    fn advance(&mut self, excitations: &[f64]) -> Result<&FrameOutput> {
        check_len("excitations", self.mtus.len(), excitations.len())?;
        if self.options.velocity == VelocityEstimate::TrialSpline {
            return Err(ModelError::input(
                "Model::step",
                "whole-trial spline velocities need the whole trial: use simulate",
            ));
        }
        if self.options.time_base == TimeBase::FrameTimes {
            return Err(ModelError::input(
                "Model::step",
                "steps from the trial's frame times need the trial: use simulate",
            ));
        }
        if let Some(mut lanes) = self.lanes.take() {
            let frame = crate::lanes::advance(self, &mut lanes, excitations);
            self.lanes = Some(lanes);
            return frame.map(|()| &self.out);
        }
        for (m, &e) in excitations.iter().enumerate() {
            finite_excitation(&self.mtu_names[m], e, self.frames)?;
            let delayed = self.delay_lines[m].push(e);
            let a = self.filters[m].step(delayed)?;
            let l_mt = self.out.get(crate::Quantity::MtuLength)[m];
            let o = self.step_mtu(m, l_mt, a, self.clock())?;
            self.out.set_mtu(m, e, a, l_mt, &o);
        }
        self.finish_frame();
        Ok(&self.out)
    }

    /// Where the frame being stepped is: at `frames` (the abscissa of the online spline, per
    /// frame, its slope scaled by the rate), `1 / rate` after the one before.
    pub(crate) fn clock(&self) -> Clock {
        Clock {
            frame: self.frames,
            at: self.frames as f64,
            scale: self.rate,
            dt: self.dt,
        }
    }

    /// Advances MTU `m`'s state (and online window) by one frame at MTU length `l_mt` and
    /// activation `a`, with the model's velocity estimate (not the whole-trial spline), the
    /// frame at `clock`.
    pub(crate) fn step_mtu(
        &mut self,
        m: usize,
        l_mt: f64,
        a: f64,
        clock: Clock,
    ) -> Result<MtuOutput> {
        if self.options.velocity == VelocityEstimate::OnlineSpline {
            online_frame(
                &self.mtus[m],
                &mut self.states[m],
                &mut self.windows[m],
                clock,
                l_mt,
                a,
            )
        } else {
            Ok(self.mtus[m].step(&mut self.states[m], l_mt, a, clock.dt)?)
        }
    }

    /// The moments `M_X = Σ r F` of the frame in `self.out` (the pairs in order), and the
    /// frame counted.
    pub(crate) fn finish_frame(&mut self) {
        let FrameOutput {
            values,
            moment_arms,
            moments,
            ..
        } = &mut self.out;
        let forces = &values[crate::Quantity::Force.index()];
        moments.fill(0.0);
        for (&(m, d), r) in self.pairs.iter().zip(moment_arms.iter()) {
            moments[d] += r * forces[m];
        }
        self.frames += 1;
    }

    pub(crate) fn check_trial(&self, trial: &PreparedTrial) -> Result<()> {
        if ((trial.rate() - self.rate) / self.rate).abs() > 1e-9 || trial.delay() != self.delay {
            return Err(ModelError::input(
                "prepared trial",
                format!(
                    "is at {} Hz, the model at {} Hz: build the model for the trial (Model::for_trial)",
                    trial.rate(),
                    self.rate
                ),
            ));
        }
        if trial.geometry().pairs() != self.pairs.as_slice() {
            return Err(ModelError::input(
                "prepared trial",
                "was prepared for another subject (its MTU–DOF pairs differ)",
            ));
        }
        Ok(())
    }

    /// The time step into frame `k` of `time`: `1 / rate`, or the frame times' difference
    /// (0 into the first frame, where no step is taken).
    fn step_dt(&self, time: &[f64], k: usize) -> f64 {
        match self.options.time_base {
            TimeBase::Rate => self.dt,
            TimeBase::FrameTimes if k == 0 => 0.0,
            TimeBase::FrameTimes => time[k] - time[k - 1],
        }
    }

    /// Runs MTU `m` of `trial` with `mtu` and `filter` from rest (the filter first stepped
    /// through the trial's warm-up), calling `sink(e, a, l_mt, output)` at every frame.
    fn run_mtu(
        &self,
        trial: &PreparedTrial,
        m: usize,
        mtu: &Mtu,
        filter: &mut ActivationFilter,
        mut sink: impl FnMut(f64, f64, f64, &MtuOutput),
    ) -> Result<()> {
        filter.reset();
        for &e in trial.warm_up(m) {
            filter.step(e)?;
        }
        let lengths = trial.geometry().mtu_length(m);
        let excitation = trial.excitation(m);
        let time = trial.time();
        match (self.options.velocity, self.options.time_base) {
            (VelocityEstimate::History, _) => {
                let mut state = MtuState::new();
                for (k, input) in trial.filter_input(m).enumerate() {
                    let a = filter.step(input)?;
                    let o = mtu.step(&mut state, lengths[k], a, self.step_dt(time, k))?;
                    sink(excitation[k], a, lengths[k], &o);
                }
            }
            (VelocityEstimate::OnlineSpline, TimeBase::Rate) => {
                let (mut state, mut window) = (MtuState::new(), OnlineWindow::new());
                for (k, input) in trial.filter_input(m).enumerate() {
                    let a = filter.step(input)?;
                    let clock = Clock {
                        frame: k,
                        at: k as f64,
                        scale: self.rate,
                        dt: self.dt,
                    };
                    let o = online_frame(mtu, &mut state, &mut window, clock, lengths[k], a)?;
                    sink(excitation[k], a, lengths[k], &o);
                }
            }
            (velocity, _) => {
                let activation = trial
                    .filter_input(m)
                    .map(|e| filter.step(e))
                    .collect::<std::result::Result<Vec<f64>, _>>()?;
                let dt = |k| self.step_dt(time, k);
                spline_trial(mtu, time, lengths, &activation, dt, velocity, |k, o| {
                    sink(excitation[k], activation[k], lengths[k], o)
                })?;
            }
        }
        Ok(())
    }

    /// Runs a whole prepared trial from rest (the model's own state is left alone). MTUs run
    /// on several threads; the numbers are those of [`Model::step_prescribed`] frame by
    /// frame after [`Model::preload`]ing the pre-roll.
    pub fn simulate(&self, trial: &PreparedTrial) -> Result<TrialOutput> {
        self.check_trial(trial)?;
        let n_frames = trial.len();
        let one = |m: usize| -> Result<MtuColumns> {
            let mut columns = MtuColumns::with_frames(n_frames);
            let mut filter = self.filters[m].clone();
            self.run_mtu(trial, m, &self.mtus[m], &mut filter, |e, a, l, o| {
                columns.push(e, a, l, o)
            })?;
            columns.clamped_excitations = filter.clamped_samples();
            Ok(columns)
        };
        let per_mtu: Vec<MtuColumns> = if n_frames * self.mtus.len() >= PARALLEL_WORK {
            (0..self.mtus.len())
                .into_par_iter()
                .map(one)
                .collect::<Result<_>>()?
        } else {
            (0..self.mtus.len()).map(one).collect::<Result<_>>()?
        };
        Ok(self.assemble(trial, per_mtu))
    }

    /// The trial's output from each MTU's columns: the moments summed over the pairs.
    pub(crate) fn assemble(&self, trial: &PreparedTrial, per_mtu: Vec<MtuColumns>) -> TrialOutput {
        let n_frames = trial.len();
        let mut values: [Vec<Vec<f64>>; 10] = Default::default();
        let (mut penalty, mut no_root_frames, mut clamped_excitations) =
            (Vec::new(), Vec::new(), Vec::new());
        for columns in per_mtu {
            for (q, column) in values.iter_mut().zip(columns.values) {
                q.push(column);
            }
            penalty.push(columns.penalty);
            no_root_frames.push(columns.no_root_frames);
            clamped_excitations.push(columns.clamped_excitations);
        }
        let forces = &values[crate::Quantity::Force.index()];
        let mut moments = vec![vec![0.0; n_frames]; self.dof_names.len()];
        for (p, &(m, d)) in self.pairs.iter().enumerate() {
            let arms = trial.geometry().moment_arm(p);
            for ((total, r), f) in moments[d].iter_mut().zip(arms).zip(&forces[m]) {
                *total += r * f;
            }
        }
        TrialOutput {
            time: trial.time().to_vec(),
            mtu_names: self.mtu_names.clone(),
            dof_names: self.dof_names.clone(),
            values,
            moments,
            penalty,
            no_root_frames,
            clamped_excitations,
        }
    }

    /// Runs MTU `m` of `trial` alone with the given parameters (validated; the model is not
    /// changed) into `trace`, whose buffers are reused. With the model's own parameters the
    /// trace equals that MTU's columns of [`Model::simulate`].
    pub fn simulate_mtu(
        &self,
        trial: &PreparedTrial,
        m: usize,
        hill: &MtuParameters,
        activation: ActivationParameters,
        trace: &mut MtuTrace,
    ) -> Result<()> {
        self.check_trial(trial)?;
        if m >= self.mtus.len() {
            return Err(ModelError::MtuIndex {
                index: m,
                count: self.mtus.len(),
            });
        }
        let mtu = Mtu::new(
            hill.clone(),
            self.mtus[m].curves().clone(),
            *self.mtus[m].options(),
        )?;
        let mut filter = ActivationFilter::with_shape(
            self.mtu_names[m].clone(),
            activation,
            self.options.startup,
            self.options.activation_shape,
        )?;
        trace.clear();
        self.run_mtu(trial, m, &mtu, &mut filter, |_, a, _, o| trace.push(a, o))
    }
}

/// Where a frame is: its number `frame`, `at` on the online spline's abscissa (the frame number, or the time in s),
/// `scale` the factor from the spline's slope to a velocity per second (the rate, or 1), `dt`
/// the step from the frame before, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Clock {
    pub frame: usize,
    pub at: f64,
    pub scale: f64,
    pub dt: f64,
}

/// A frame of an MTU with the online spline velocity (CEINMS 0.9 online), at `clock`.
/// Rigid tendon: the fibre length from the geometry. Elastic tendon: the equilibrium advances
/// `state` (its own velocity from the fibre-length history, as CEINMS's solve), then the
/// force is the fibre's along the tendon at the spline's velocity (CEINMS's
/// `updateMuscleForce`); the tendon force stays the equilibrium's. On the frame-number
/// abscissa (exact steps of 1) the window's weights are computed once.
#[inline]
pub(crate) fn online_frame(
    mtu: &Mtu,
    state: &mut MtuState,
    window: &mut OnlineWindow,
    clock: Clock,
    mtu_length: f64,
    activation: f64,
) -> Result<MtuOutput> {
    match mtu.options().tendon {
        TendonModel::Rigid => {
            let l = mtu.rigid_fiber_length(mtu_length);
            let v = window.push(clock.at, l) * clock.scale;
            Ok(rigid_frame(mtu, clock.frame, mtu_length, l, v, activation)?)
        }
        TendonModel::ElasticEquilibrium => {
            let o = mtu.step(state, mtu_length, activation, clock.dt)?;
            Ok(with_online_velocity(
                mtu,
                window,
                clock.at,
                clock.scale,
                activation,
                o,
            ))
        }
    }
}

/// An MTU over a whole trial with a spline velocity through its fibre lengths (`velocity`:
/// the whole trial's, CEINMS 0.9 offline, `initOfflineCurve` and `updateFibreVelocity_OFFLINE`;
/// or the last 15 lengths', CEINMS 0.9 online, on the frame times in s). The fibre lengths
/// come first: from the geometry (rigid tendon), or from each frame's equilibrium solved with
/// the fibre-length-history velocity, the step into frame `k` being `dt(k)` (elastic). Then
/// each frame's force is the fibre's along the tendon at the spline's velocity (CEINMS's
/// `updateMuscleForce`); an elastic tendon's strain and status stay the equilibrium's.
fn spline_trial(
    mtu: &Mtu,
    time: &[f64],
    lengths: &[f64],
    activation: &[f64],
    dt: impl Fn(usize) -> f64,
    velocity: VelocityEstimate,
    mut sink: impl FnMut(usize, &MtuOutput),
) -> Result<()> {
    let rigid = mtu.options().tendon == TendonModel::Rigid;
    let mut outputs = Vec::new();
    let fibre: Vec<f64> = if rigid {
        lengths.iter().map(|&l| mtu.rigid_fiber_length(l)).collect()
    } else {
        let mut state = MtuState::new();
        outputs = (0..lengths.len())
            .map(|k| mtu.step(&mut state, lengths[k], activation[k], dt(k)))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        outputs.iter().map(|o| o.fiber_length).collect()
    };
    let mut v = Vec::with_capacity(fibre.len());
    match velocity {
        VelocityEstimate::OnlineSpline => online_spline_velocity(time, &fibre, &mut v),
        _ => knot_slopes(time, &fibre, &mut v)?,
    }
    if rigid {
        for k in 0..fibre.len() {
            let o = rigid_spline_frame(mtu, k, lengths[k], fibre[k], v[k], activation[k])?;
            sink(k, &o);
        }
        return Ok(());
    }
    for (k, ((o, v), &a)) in outputs.iter_mut().zip(v).zip(activation).enumerate() {
        o.fiber_velocity = v;
        o.fiber = mtu.fiber_forces(o.fiber_length, v, a);
        o.force = o.fiber.along_tendon;
        sink(k, o);
    }
    Ok(())
}

/// The rigid-tendon frame at fibre length `l` and velocity `v`: [`rigid_frame`]'s numbers
/// from the fibre forces alone (the hot path of a calibration on the whole-trial spline).
/// Inputs `rigid_frame` refuses go to it, for its error naming the MTU and the frame.
#[inline]
fn rigid_spline_frame(
    mtu: &Mtu,
    frame: usize,
    mtu_length: f64,
    l: f64,
    v: f64,
    a: f64,
) -> Result<MtuOutput> {
    if !(mtu_length.is_finite() && mtu_length > 0.0 && (0.0..=1.0).contains(&a)) {
        return Ok(rigid_frame(mtu, frame, mtu_length, l, v, a)?);
    }
    let p = mtu.parameters();
    let fiber = mtu.fiber_forces(l, v, a);
    Ok(MtuOutput {
        fiber_length: l,
        norm_fiber_length: l * (1.0 / p.optimal_fiber_length),
        fiber_velocity: v,
        fiber,
        tendon_length: p.tendon_slack_length,
        tendon_strain: 0.0,
        tendon_force: fiber.along_tendon,
        force: fiber.along_tendon,
        residual: 0.0,
        iterations: 0,
        status: Status::Rigid,
    })
}

/// The slope at every knot of the Forsythe–Malcolm–Moler spline through `(time, y)` (its
/// linear coefficient there, the last knot's included): CEINMS's offline fibre velocity at each
/// logged time. One point has no slope (0).
fn knot_slopes(time: &[f64], y: &[f64], out: &mut Vec<f64>) -> Result<()> {
    out.clear();
    if y.len() < 2 {
        out.extend(y.iter().map(|_| 0.0));
        return Ok(());
    }
    let spline = CubicSpline::new(time, y, EndCondition::ForsytheMalcolmMoler)?;
    out.extend_from_slice(&spline.coefficients().0[..y.len()]);
    Ok(())
}

pub(crate) fn finite_excitation(mtu: &str, e: f64, frame: usize) -> Result<()> {
    if e.is_finite() {
        Ok(())
    } else {
        Err(ModelError::Excitation {
            mtu: mtu.to_string(),
            problem: ExcitationProblem::NonFinite {
                value: e,
                at: SamplePlace::Frame(frame),
            },
        })
    }
}
