//! CEINMS 0.9's open-loop run (`ModelEvaluationOffline`, `ModelEvaluationOnline` + `NMSmodel`)
//! on `impulso_model::Model`: a CEINMS subject and execution become an `impulso-model` subject
//! and the [`ModelOptions`] that run it as CEINMS does ([`CeinmsModel::model_options`]), a trial
//! laid out on CEINMS's frames ([`ScheduledTrial`]) an `impulso-model` trial with CEINMS's
//! warm-up and pairing of samples and frames as data ([`CeinmsModel::model_trial`]). CEINMS's
//! differences are those options:
//!
//! 1. the activation filter stepped through every pre-roll EMG row, then once per frame
//!    (`Startup::Ceinms`, an `ExcitationSchedule`); `<piecewise/>` is
//!    `ActivationShape::Piecewise` (Manal & Buchanan's curve, [`Dynamics`]);
//! 2. the fibre velocity: offline, the derivative at each logged time of the
//!    Forsythe–Malcolm–Moler spline through the whole trial's fibre lengths
//!    (`initOfflineCurve`, `updateFibreVelocity_OFFLINE`: `VelocityEstimate::TrialSpline`);
//!    online, the slope of the spline through the last 15 (`VelocityEstimate::OnlineSpline`),
//!    both on the logged times in s (`TimeBase::FrameTimes`, which also gives each step's `dt`);
//! 3. the equilibrium-elastic tendon solved as CEINMS solves it (Brent on `[0.2, 2] l_opt` to
//!    the execution's tolerance, the velocity inside the solve from the last four lengths); the
//!    logged force is the fibre force along the tendon at the spline's velocity
//!    (`MTU::updateMuscleForce`);
//! 4. torque of each DOF = Σ r F over its MTUs.
//!
//! Offline, everything is logged at the frame's EMG time plus the delay; online, at its
//! MTU-length time, as CEINMS logs them.

use std::path::Path;

use impulso_activation::{ActivationParameters, ActivationShape};
use impulso_core::TimeSeries;
use impulso_hill::{EquilibriumSettings, RootFinder, VelocityEstimate};
use impulso_model::{
    ExcitationSchedule, Model, ModelOptions, MtuTrace, PreparedTrial, Quantity, TimeBase,
    TrialGeometry, TrialOutput,
};

use crate::convert::{model_curves, model_mtu};
use crate::error::{CeinmsError, Result};
use crate::execution::{ActivationModel, CeinmsTendon, Execution, HybridSettings, Mode, ModelType};
use crate::hybrid::{HybridTrace, run_hybrid};
use crate::output::{CeinmsOutput, write_ceinms_output};
use crate::schedule::{Schedule, ScheduledFrame};
use crate::subject::{CeinmsSubject, CurveName};
use crate::trial::CeinmsTrial;

/// Checks the curves of `subject` (its own points where it gives them, CEINMS's defaults
/// otherwise, as `to_model_subject` takes them): their values, and that they draw.
fn check_curves(subject: &CeinmsSubject) -> Result<()> {
    let curves = model_curves(subject);
    for (name, points) in [
        (CurveName::ActiveForceLength, &curves.active_force_length),
        (CurveName::PassiveForceLength, &curves.passive_force_length),
        (CurveName::ForceVelocity, &curves.force_velocity),
        (CurveName::TendonForceStrain, &curves.tendon_force_strain),
    ] {
        impulso_hill::limits::check_curve_values(name.as_str(), &points.y)?;
    }
    curves.curve_set()?;
    Ok(())
}

/// The equilibrium solver of `tendon` as CEINMS runs it: Brent's method to the execution's
/// tolerance on CEINMS's bracket (a stiff tendon has no equilibrium: CEINMS's settings).
pub fn ceinms_equilibrium(tendon: CeinmsTendon) -> EquilibriumSettings {
    match tendon {
        CeinmsTendon::Stiff => EquilibriumSettings::CEINMS,
        CeinmsTendon::EquilibriumElastic { tolerance }
        | CeinmsTendon::IntegrationElastic { tolerance } => EquilibriumSettings {
            root_finder: RootFinder::Brent { tolerance },
            ..EquilibriumSettings::CEINMS
        },
    }
}

/// A trial laid out on CEINMS's frames: for every MTU its excitations in filter order
/// (pre-roll first), its length at each frame; for every DOF its moment arms and external
/// torque at each frame. Built once, it serves every run and calibration evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledTrial {
    /// The pairing of EMG samples and frames.
    pub schedule: Schedule,
    /// Logged time of each frame, s.
    pub time: Vec<f64>,
    /// Per MTU: the excitations fed to the filter, pre-roll rows first, then one per frame.
    pub excitations: Vec<Vec<f64>>,
    /// Per MTU: its length at each frame, m.
    pub mtu_lengths: Vec<Vec<f64>>,
    /// Per DOF: per MTU of the DOF (its order), the moment arm at each frame, m.
    pub moment_arms: Vec<Vec<Vec<f64>>>,
    /// Per DOF: the external torque at each frame, N·m (when the trial has them).
    pub external_torques: Option<Vec<Vec<f64>>>,
}

impl ScheduledTrial {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.time.len()
    }

    /// Number of pre-roll samples.
    pub fn pre_roll(&self) -> usize {
        self.schedule.pre_roll.len()
    }
}

/// Everything CEINMS logs for one MTU over a trial, one value per frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CeinmsMtuTrace {
    /// Activation.
    pub activation: Vec<f64>,
    /// Fibre length, m.
    pub fiber_length: Vec<f64>,
    /// Fibre length / optimal fibre length.
    pub norm_fiber_length: Vec<f64>,
    /// Fibre velocity, m/s.
    pub fiber_velocity: Vec<f64>,
    /// Fibre velocity / (optimal fibre length · maximum contraction velocity), clipped to ±1.
    pub norm_fiber_velocity: Vec<f64>,
    /// Pennation angle, rad.
    pub pennation_angle: Vec<f64>,
    /// MTU force, N.
    pub force: Vec<f64>,
    /// CEINMS's penalty (`MTU::getPenalty`) at each frame.
    pub penalty: Vec<f64>,
}

impl CeinmsMtuTrace {
    /// The sum of the penalties over the trial.
    pub fn total_penalty(&self) -> f64 {
        self.penalty.iter().sum()
    }
}

/// A DOF of the model: its name and the indices of its MTUs.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMtus {
    /// The DOF's name.
    pub name: String,
    /// Indices into the model's MTUs, in the DOF's order.
    pub mtus: Vec<usize>,
}

/// How CEINMS runs each MTU: the activation non-linearity (`<exponential/>`, `<piecewise/>`)
/// and where the fibre velocity comes from (`<offline/>`: the whole trial's spline;
/// `<online/>`: the spline through the last 15 frames, `impulso_hill::OnlineWindow`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dynamics {
    /// The shape non-linearity.
    pub activation: ActivationShape,
    /// Offline or online.
    pub mode: Mode,
}

impl Dynamics {
    /// Exponential activation, offline: what calibrations run.
    pub const OFFLINE_EXPONENTIAL: Dynamics = Dynamics {
        activation: ActivationShape::Exponential,
        mode: Mode::Offline,
    };

    /// The dynamics `execution` asks for.
    pub fn of(execution: &Execution) -> Self {
        Dynamics {
            activation: match execution.activation {
                ActivationModel::Exponential => ActivationShape::Exponential,
                ActivationModel::Piecewise => ActivationShape::Piecewise,
            },
            mode: execution.mode,
        }
    }
}

/// A CEINMS subject and execution as an `impulso-model` subject and the options that run it
/// as CEINMS does; each trial runs on an `impulso_model::Model` built for it.
#[derive(Debug, Clone)]
pub struct CeinmsModel {
    /// The subject's MTUs and DOFs, with no delay (the schedule applies it).
    subject: impulso_model::Subject,
    options: ModelOptions,
    dofs: Vec<DofMtus>,
    tendon: CeinmsTendon,
    dynamics: Dynamics,
    em_delay: f64,
    hybrid: Option<HybridSettings>,
}

impl CeinmsModel {
    /// The model of `subject` under `execution` (which must be supported, see
    /// [`Execution::check_supported`]). Parameters are validated here; errors name the MTU and
    /// the field.
    pub fn new(subject: &CeinmsSubject, execution: &Execution) -> Result<Self> {
        execution.check_supported()?;
        let mut model = Self::with_dynamics(subject, execution.tendon, Dynamics::of(execution))?;
        if let ModelType::Hybrid(settings) = &execution.model_type {
            // Checked now, so that a wrong MTU name fails before any work.
            impulso_model::HybridWeights::new(settings.alpha, settings.beta, settings.gamma)?;
            impulso_model::HybridRoles::new(
                &model.mtu_names(),
                &settings.synthesised,
                &settings.adjusted,
            )
            .map_err(|e| CeinmsError::mismatch(format!("{}: {e}", execution.path.display())))?;
            model.hybrid = Some(settings.clone());
        }
        Ok(model)
    }

    /// The model of `subject` with `tendon`, open loop, offline, exponential activation.
    pub fn with_tendon(subject: &CeinmsSubject, tendon: CeinmsTendon) -> Result<Self> {
        Self::with_dynamics(subject, tendon, Dynamics::OFFLINE_EXPONENTIAL)
    }

    /// The model of `subject` with `tendon` and `dynamics`, open loop.
    pub fn with_dynamics(
        subject: &CeinmsSubject,
        tendon: CeinmsTendon,
        dynamics: Dynamics,
    ) -> Result<Self> {
        check_curves(subject)?;
        for m in &subject.mtus {
            model_mtu(subject, m)
                .hill_parameters(subject.defaults.percentage_change)
                .check_plausible()?;
            ActivationParameters::new(m.c1, m.c2, m.shape_factor)
                .validate_with(&m.name, dynamics.activation)?;
        }
        let dofs = subject
            .dofs
            .iter()
            .map(|d| DofMtus {
                name: d.name.clone(),
                mtus: d
                    .mtus
                    .iter()
                    // Checked when the subject was read: every MTU of a DOF exists.
                    .filter_map(|n| subject.mtu_index(n))
                    .collect(),
            })
            .collect();
        let options = ModelOptions {
            activation_shape: dynamics.activation,
            equilibrium: ceinms_equilibrium(tendon),
            velocity: match dynamics.mode {
                Mode::Offline => VelocityEstimate::TrialSpline,
                Mode::Online => VelocityEstimate::OnlineSpline,
            },
            time_base: TimeBase::FrameTimes,
            ..ModelOptions::default()
        };
        let model_subject = impulso_model::Subject {
            name: String::from("CEINMS subject"),
            dofs: subject.dof_names().iter().map(|d| d.to_string()).collect(),
            mtus: subject.mtus.iter().map(|m| model_mtu(subject, m)).collect(),
            strength_groups: Vec::new(),
            electromechanical_delay: 0.0,
            tendon: match tendon {
                CeinmsTendon::Stiff => impulso_model::TendonModel::Rigid,
                _ => impulso_model::TendonModel::ElasticEquilibrium,
            },
            optimal_fiber_length_change: subject.defaults.percentage_change,
            curves: model_curves(subject).into(),
            kinematics: None,
            path_scales: Vec::new(),
        };
        // Every MTU, curve and filter built once, so that a subject the model refuses fails
        // here, naming the MTU and the field.
        Model::new(&model_subject, 1.0, options)?;
        Ok(CeinmsModel {
            subject: model_subject,
            options,
            dofs,
            tendon,
            dynamics,
            em_delay: subject.em_delay(),
            hybrid: None,
        })
    }

    /// The MTU names, in the subject's order.
    pub fn mtu_names(&self) -> Vec<&str> {
        self.subject.mtus.iter().map(|m| m.name.as_str()).collect()
    }

    /// The activation parameters of each MTU.
    pub fn activation_parameters(&self) -> Vec<ActivationParameters> {
        self.subject
            .mtus
            .iter()
            .map(|m| m.activation_parameters())
            .collect()
    }

    /// The DOFs.
    pub fn dofs(&self) -> &[DofMtus] {
        &self.dofs
    }

    /// The tendon model.
    pub fn tendon(&self) -> CeinmsTendon {
        self.tendon
    }

    /// The activation non-linearity and the velocity mode.
    pub fn dynamics(&self) -> Dynamics {
        self.dynamics
    }

    /// The `impulso-model` subject (no delay: the schedule applies it).
    pub fn subject(&self) -> &impulso_model::Subject {
        &self.subject
    }

    /// Lays `trial` out on CEINMS's frames ([`Schedule::ceinms`]).
    pub fn prepare(&self, trial: &CeinmsTrial) -> Result<ScheduledTrial> {
        let lmt = &trial.mtu_lengths;
        let emg = &trial.excitations;
        if lmt.n_columns() != self.subject.mtus.len() || emg.n_columns() != self.subject.mtus.len()
        {
            return Err(CeinmsError::mismatch(format!(
                "the trial has {} MTU lengths and {} excitations for a model of {} MTUs",
                lmt.n_columns(),
                emg.n_columns(),
                self.subject.mtus.len()
            )));
        }
        let torque_time = trial.external_torques.as_ref().map(|t| t.time());
        let schedule = Schedule::ceinms(lmt.time(), emg.time(), self.em_delay, torque_time);
        if schedule.frames.is_empty() {
            return Err(CeinmsError::mismatch(
                "no frame to run: the excitations end before the first MTU-length frame",
            ));
        }
        // Offline, CEINMS logs a frame at its EMG time; online, at its MTU-length time
        // (`ModelEvaluationOnline` logs `lmtMaTime`), which is also the spline's abscissa.
        let times = match self.dynamics.mode {
            Mode::Offline => schedule.times(),
            Mode::Online => schedule.frames.iter().map(|f| lmt.time()[f.lmt]).collect(),
        };
        if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
            return Err(CeinmsError::mismatch(format!(
                "frames {} and {} would both be logged at t = {} s: the excitations are sampled \
                 more slowly than the MTU lengths (CEINMS reuses one EMG sample for both); \
                 resample the excitations to the MTU-length rate",
                k,
                k + 1,
                times[k]
            )));
        }
        let emg_rows: Vec<usize> = schedule
            .pre_roll
            .iter()
            .copied()
            .chain(schedule.frames.iter().map(|f| f.emg))
            .collect();
        let excitations = emg
            .columns()
            .iter()
            .map(|c| emg_rows.iter().map(|&r| c[r]).collect())
            .collect();
        // Every column of `series` at the frames' MTU-length rows.
        let at_frames = |series: &TimeSeries| -> Vec<Vec<f64>> {
            let rows = |c: &Vec<f64>| schedule.frames.iter().map(|f| c[f.lmt]).collect();
            series.columns().iter().map(rows).collect()
        };
        let mtu_lengths = at_frames(lmt);
        let moment_arms = trial.moment_arms.iter().map(at_frames).collect();
        let external_torques = trial.external_torques.as_ref().map(|torques| {
            let rows = |c: &Vec<f64>| {
                let at = |f: &ScheduledFrame| f.torque.map_or(0.0, |r| c[r]);
                schedule.frames.iter().map(at).collect()
            };
            torques.columns().iter().map(rows).collect()
        });
        Ok(ScheduledTrial {
            time: times,
            schedule,
            excitations,
            mtu_lengths,
            moment_arms,
            external_torques,
        })
    }

    /// The hybrid settings this model runs with (`None`: open loop).
    pub fn hybrid(&self) -> Option<&HybridSettings> {
        self.hybrid.as_ref()
    }

    /// The options of `impulso_model::Model` that run this model as CEINMS does: its
    /// activation shape and Brent tolerance, the whole-trial (offline) or 15-frame (online)
    /// spline velocity, the steps from the frame times.
    pub fn model_options(&self) -> ModelOptions {
        self.options
    }

    /// `trial` as an `impulso-model` trial: its frames (at their logged times), its warm-up
    /// and frame excitations as the schedule lays them out.
    pub fn model_trial(&self, trial: &ScheduledTrial) -> Result<PreparedTrial> {
        let subject = &self.subject;
        let series = |names: Vec<String>, columns: Vec<Vec<f64>>| {
            TimeSeries::new(trial.time.clone(), names, columns)
                .map_err(|e| CeinmsError::mismatch(format!("the scheduled trial: {e}")))
        };
        let names = |mtus: &mut dyn Iterator<Item = usize>| -> Vec<String> {
            mtus.map(|m| subject.mtus[m].name.clone()).collect()
        };
        let lengths = series(
            names(&mut (0..subject.mtus.len())),
            trial.mtu_lengths.clone(),
        )?;
        let arms = self
            .dofs
            .iter()
            .zip(&trial.moment_arms)
            .map(|(dof, arms)| {
                let columns = series(names(&mut dof.mtus.iter().copied()), arms.clone())?;
                Ok((dof.name.clone(), columns))
            })
            .collect::<Result<Vec<_>>>()?;
        let geometry = TrialGeometry::prescribed(subject, &lengths, &arms)?;
        let pre = trial.pre_roll();
        let schedule = ExcitationSchedule {
            warm_up: (0..pre).collect(),
            frames: (pre..pre + trial.frames()).collect(),
        };
        Ok(PreparedTrial::scheduled(
            subject,
            geometry,
            &trial.excitations,
            &schedule,
            "CEINMS excitation generator",
        )?)
    }

    /// The `impulso_model::Model` that runs `prepared` (one of [`CeinmsModel::model_trial`])
    /// with `options` (this model's, [`CeinmsModel::model_options`], or a variant of them).
    pub fn engine(&self, prepared: &PreparedTrial, options: ModelOptions) -> Result<Model> {
        Ok(Model::for_trial(&self.subject, prepared, options)?)
    }

    /// Runs `trial` open loop on `impulso_model::Model` ([`CeinmsModel::model_options`]).
    pub fn simulate(&self, trial: &ScheduledTrial) -> Result<TrialOutput> {
        let prepared = self.model_trial(trial)?;
        Ok(self.engine(&prepared, self.options)?.simulate(&prepared)?)
    }

    /// Simulates MTU `index` alone over `trial` with its current parameters, as a calibration
    /// evaluation does (`impulso_model::Model::simulate_mtu`).
    pub fn simulate_mtu(&self, index: usize, trial: &ScheduledTrial) -> Result<MtuTrace> {
        let prepared = self.model_trial(trial)?;
        let engine = self.engine(&prepared, self.options)?;
        let mtu = self
            .subject
            .mtus
            .get(index)
            .ok_or(impulso_model::ModelError::MtuIndex {
                index,
                count: self.subject.mtus.len(),
            })?;
        let mut trace = MtuTrace::default();
        engine.simulate_mtu(
            &prepared,
            index,
            &self.subject.hill_parameters(index),
            mtu.activation_parameters(),
            &mut trace,
        )?;
        Ok(trace)
    }

    /// Runs every MTU over `trial` and sums the torques; with `<hybrid>`, chooses the
    /// synthesised and adjusted excitations frame by frame (the `hybrid` module).
    pub fn run(&self, trial: &ScheduledTrial) -> Result<CeinmsRun> {
        if let Some(settings) = &self.hybrid {
            return run_hybrid(self, trial, settings, None);
        }
        Ok(self.ceinms_run(trial, &self.simulate(trial)?))
    }

    /// CEINMS's outputs of `trial` from the model's.
    pub(crate) fn ceinms_run(&self, trial: &ScheduledTrial, out: &TrialOutput) -> CeinmsRun {
        let traces = (0..self.subject.mtus.len())
            .map(|m| {
                let column = |q| out.mtu(q, m).to_vec();
                let fiber_length = column(Quantity::FiberLength);
                // CEINMS prints l_m / l_opt.
                let l_opt = self.subject.hill_parameters(m).optimal_fiber_length;
                CeinmsMtuTrace {
                    activation: column(Quantity::Activation),
                    norm_fiber_length: fiber_length.iter().map(|l| l / l_opt).collect(),
                    fiber_length,
                    fiber_velocity: column(Quantity::FiberVelocity),
                    norm_fiber_velocity: column(Quantity::NormFiberVelocity),
                    pennation_angle: column(Quantity::PennationAngle),
                    force: column(Quantity::Force),
                    penalty: Vec::new(),
                }
            })
            .collect::<Vec<_>>();
        CeinmsRun {
            time: trial.time.clone(),
            mtu_names: out.mtu_names().to_vec(),
            dof_names: out.dof_names().to_vec(),
            penalty: (0..traces.len()).map(|m| out.penalty(m)).collect(),
            torques: (0..self.dofs.len())
                .map(|d| out.moment(d).to_vec())
                .collect(),
            traces,
            hybrid: None,
        }
    }

    /// The hybrid run solved, at every frame, from the state that the excitations `along`
    /// (per MTU, one per frame: another run's `AdjustedEmgs`) lead to, the state advancing
    /// with them: what this model's optimiser reaches where the other run stood. The
    /// [`CeinmsRun::hybrid`] trace holds the solutions and their objectives; the other outputs
    /// are those of `along`. Fails for an open-loop model or when `along` does not fit.
    pub fn run_hybrid_along(
        &self,
        trial: &ScheduledTrial,
        along: &[Vec<f64>],
    ) -> Result<CeinmsRun> {
        let settings = self
            .hybrid
            .as_ref()
            .ok_or_else(|| CeinmsError::mismatch("run_hybrid_along needs a <hybrid> execution"))?;
        let n = self.subject.mtus.len();
        if along.len() != n || along.iter().any(|e| e.len() != trial.frames()) {
            return Err(CeinmsError::mismatch(format!(
                "the excitations to follow need {n} MTUs × {} frames",
                trial.frames()
            )));
        }
        run_hybrid(self, trial, settings, Some(along))
    }
}

/// The outputs of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsRun {
    /// Logged time of each frame, s.
    pub time: Vec<f64>,
    /// MTU names, in the subject's order.
    pub mtu_names: Vec<String>,
    /// DOF names, in the subject's order.
    pub dof_names: Vec<String>,
    /// One trace per MTU.
    pub traces: Vec<CeinmsMtuTrace>,
    /// Per DOF, the torque at each frame, N·m.
    pub torques: Vec<Vec<f64>>,
    /// The hybrid run's excitations and objectives (`None` open loop).
    pub hybrid: Option<HybridTrace>,
    /// Per MTU, its penalties (CEINMS's `MTU::getPenalty`) summed over the frames.
    pub penalty: Vec<f64>,
}

impl CeinmsRun {
    /// One of CEINMS's output files as a time series; `None` for `AdjustedEmgs` after an
    /// open-loop run.
    pub fn output(&self, file: CeinmsOutput) -> Option<TimeSeries> {
        let per_mtu = |f: fn(&CeinmsMtuTrace) -> &Vec<f64>| -> Vec<Vec<f64>> {
            self.traces.iter().map(|t| f(t).clone()).collect()
        };
        let (names, columns) = match file {
            CeinmsOutput::Torques => (self.dof_names.clone(), self.torques.clone()),
            CeinmsOutput::Activations => (self.mtu_names.clone(), per_mtu(|t| &t.activation)),
            CeinmsOutput::FiberLengths => (self.mtu_names.clone(), per_mtu(|t| &t.fiber_length)),
            CeinmsOutput::NormFiberLengths => {
                (self.mtu_names.clone(), per_mtu(|t| &t.norm_fiber_length))
            }
            CeinmsOutput::FiberVelocities => {
                (self.mtu_names.clone(), per_mtu(|t| &t.fiber_velocity))
            }
            CeinmsOutput::NormFiberVelocities => {
                (self.mtu_names.clone(), per_mtu(|t| &t.norm_fiber_velocity))
            }
            CeinmsOutput::PennationAngles => {
                (self.mtu_names.clone(), per_mtu(|t| &t.pennation_angle))
            }
            CeinmsOutput::MuscleForces => (self.mtu_names.clone(), per_mtu(|t| &t.force)),
            CeinmsOutput::AdjustedEmgs => (
                self.mtu_names.clone(),
                self.hybrid.as_ref()?.excitations.clone(),
            ),
        };
        // The columns are built from the same frames as the time axis.
        TimeSeries::new(self.time.clone(), names, columns).ok()
    }

    /// The files [`CeinmsRun::write`] writes: [`CeinmsOutput::OPEN_LOOP`], and
    /// `AdjustedEmgs` after a hybrid run.
    pub fn output_files(&self) -> Vec<CeinmsOutput> {
        let mut files = CeinmsOutput::OPEN_LOOP.to_vec();
        if self.hybrid.is_some() {
            files.push(CeinmsOutput::AdjustedEmgs);
        }
        files
    }

    /// Writes CEINMS's output files into `dir` (which must exist): the eight of
    /// [`CeinmsOutput::OPEN_LOOP`], and `AdjustedEmgs.sto` after a hybrid run.
    pub fn write(&self, dir: &Path) -> Result<()> {
        for file in self.output_files() {
            if let Some(series) = self.output(file) {
                write_ceinms_output(dir, file, &series)?;
            }
        }
        Ok(())
    }

    /// The sum of every MTU's penalties over the trial.
    pub fn total_penalty(&self) -> f64 {
        self.penalty.iter().sum()
    }
}
