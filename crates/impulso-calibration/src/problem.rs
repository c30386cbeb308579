//! [`CalibrationProblem`]: a subject, the DOFs it is calibrated on and its calibration trials,
//! each a [`Window`] of a recorded trial, built one window at a time; then the run.

use std::sync::Arc;

use impulso_core::{TimeSeries, Trial};
use impulso_model::{ExcitationDrive, Model, ModelOptions, PreparedTrial, Subject, TrialGeometry};

use crate::error::{CalibrationError, Result};
use crate::layout::Layout;
use crate::model_trial::ModelTrial;
use crate::objective::TrialModel;
use crate::parameters::ParameterSet;
use crate::run::{Calibration, CalibrationSettings, Checkpoint};
use crate::score::{ObjectiveSettings, TrialScore};

/// A window of a recorded trial to calibrate on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// First scored instant, s.
    pub start: f64,
    /// Last scored instant, s.
    pub end: f64,
    /// Seconds simulated before `start` and not scored (the activation filter and the fibre
    /// history settle there).
    pub lead_in: f64,
}

/// A calibration problem on `impulso-model`: the subject, the DOFs whose moments are scored,
/// how trials are scored ([`ObjectiveSettings`], default) and the calibration trials
/// ([`CalibrationProblem::add_window`]). [`CalibrationProblem::calibration`] (or
/// [`CalibrationProblem::resume`]) then gives the run of a [`Layout`] of it
/// ([`CalibrationProblem::layout`]).
///
/// The sample rate is decided here, once for every caller: each window is simulated at the
/// rate of its own frames (the rate of its slice of the angles, as [`PreparedTrial`] estimates
/// it), by a model built for that rate and shared by every window at exactly the same rate.
#[derive(Debug, Clone)]
pub struct CalibrationProblem<'s> {
    subject: &'s Subject,
    dofs: Vec<String>,
    objective: ObjectiveSettings,
    models: Vec<Arc<Model>>,
    trials: Vec<(ModelTrial, TrialScore)>,
}

impl<'s> CalibrationProblem<'s> {
    /// A problem without trials calibrating `subject` on its DOFs `dofs` (a DOF the subject
    /// does not have is an error of the first window and of the layout).
    pub fn new(subject: &'s Subject, dofs: &[String]) -> Self {
        CalibrationProblem {
            subject,
            dofs: dofs.to_vec(),
            objective: ObjectiveSettings::default(),
            models: Vec::new(),
            trials: Vec::new(),
        }
    }

    /// Trials added from now on are scored with `objective`.
    pub fn with_objective(mut self, objective: ObjectiveSettings) -> Self {
        self.objective = objective;
        self
    }

    /// Adds the calibration trial `name` cut from `trial` (angles and inverse-dynamics moments
    /// in radians and N·m) over `window`: the frames from `window.start − window.lead_in` to
    /// `window.end` are prepared with `drive` (geometry from the subject's kinematics), those
    /// from `window.start` on are scored against the moments of the problem's DOFs
    /// (interpolated at the frame times when the moments are on another grid).
    pub fn add_window(
        &mut self,
        name: impl Into<String>,
        trial: &Trial,
        window: Window,
        drive: &mut dyn ExcitationDrive,
    ) -> Result<&mut Self> {
        let name = name.into();
        let bad = |reason: String| CalibrationError::InvalidTrial {
            trial: name.clone(),
            reason,
        };
        if !(window.start < window.end && window.lead_in >= 0.0 && window.lead_in.is_finite()) {
            return Err(bad(format!(
                "window [{}, {}] s with {} s lead-in: need start < end and a lead-in >= 0",
                window.start, window.end, window.lead_in
            )));
        }
        let time = trial.angles.time();
        let first = time.partition_point(|&t| t < window.start - window.lead_in - 1e-9);
        let scored_first = time.partition_point(|&t| t < window.start - 1e-9);
        let last = time.partition_point(|&t| t <= window.end + 1e-9);
        if last <= scored_first + 1 {
            return Err(bad(format!(
                "the window [{}, {}] s holds fewer than 2 frames of the angles",
                window.start, window.end
            )));
        }
        let angles = trial.angles.slice(first, last);
        let geometry = TrialGeometry::from_angles(self.subject, &angles)?;
        let prepared = Arc::new(PreparedTrial::new(self.subject, geometry, drive)?);
        let model = self.model_for(&prepared)?;
        let scored = scored_first - first..last - first;
        let model_trial = ModelTrial::new(
            name.clone(),
            self.subject,
            model,
            prepared,
            scored,
            &self.dofs,
        )?;
        let moments = trial
            .moments
            .as_ref()
            .ok_or_else(|| bad("has no inverse-dynamics moments".into()))?;
        let experimental =
            experimental_moments(&name, moments, model_trial.scored_times(), &self.dofs)?;
        let score = TrialScore::new(&name, &self.dofs, experimental, self.objective)?
            .with_penalty_frames(model_trial.prepared().len());
        self.trials.push((model_trial, score));
        Ok(self)
    }

    /// The model at the rate of `prepared` (the one place the rate is decided): an earlier
    /// window's when it is at exactly that rate and delay, otherwise a new one.
    fn model_for(&mut self, prepared: &PreparedTrial) -> Result<Arc<Model>> {
        if let Some(model) = self.models.iter().find(|m| m.delay() == prepared.delay()) {
            return Ok(model.clone());
        }
        let options = ModelOptions::default();
        let model = Arc::new(Model::for_trial(self.subject, prepared, options)?);
        self.models.push(model.clone());
        Ok(model)
    }

    /// The trials' names.
    pub fn names(&self) -> Vec<String> {
        self.trials
            .iter()
            .map(|(t, _)| t.name().to_string())
            .collect()
    }

    /// The trials' scores (their experimental moments), in order.
    pub fn scores(&self) -> Vec<TrialScore> {
        self.trials.iter().map(|(_, s)| s.clone()).collect()
    }

    /// The calibration trials, for a [`Calibration`] built by hand.
    pub fn into_trials(self) -> Vec<(ModelTrial, TrialScore)> {
        self.trials
    }

    /// `set` resolved against the subject and the calibrated DOFs ([`Layout::resolve`]).
    pub fn layout(&self, set: &ParameterSet) -> Result<Layout> {
        Layout::resolve(set, self.subject, &self.dofs)
    }

    /// The calibration of `layout` on the trials with `settings`.
    pub fn calibration(
        self,
        layout: Layout,
        settings: CalibrationSettings,
    ) -> Result<Calibration<ModelTrial>> {
        Calibration::new(layout, self.trials, settings)
    }

    /// The calibration of `layout` on the trials continued from `checkpoint` (its settings).
    pub fn resume(self, layout: Layout, checkpoint: Checkpoint) -> Result<Calibration<ModelTrial>> {
        Calibration::resume(layout, self.trials, checkpoint)
    }
}

/// The moments of `dofs` at `times`: the samples themselves when `times` are among the
/// series' instants, otherwise a not-a-knot spline through the neighbourhood.
fn experimental_moments(
    trial: &str,
    moments: &TimeSeries,
    times: &[f64],
    dofs: &[String],
) -> Result<Vec<Vec<f64>>> {
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let near = moments.slice_time(t0 - 0.1, t1 + 0.1);
    let at = near
        .resample_at(times)
        .map_err(|e| CalibrationError::InvalidTrial {
            trial: trial.into(),
            reason: format!("inverse-dynamics moments at the scored frames: {e}"),
        })?;
    dofs.iter()
        .map(|d| {
            at.column(d)
                .map(<[f64]>::to_vec)
                .map_err(|_| CalibrationError::UnknownDof {
                    dof: d.clone(),
                    what: format!("the inverse-dynamics moments of trial '{trial}'"),
                    available: moments.names().join(", "),
                })
        })
        .collect()
}
