//! The bridge to `impulso-model`: a subject as a [`SubjectTable`], calibrated values written
//! back into a subject, and [`ModelTrial`], a calibration trial simulated by the model.

use std::ops::Range;
use std::sync::Arc;

use impulso_activation::ActivationParameters;
use impulso_core::{TimeSeries, Trial};
use impulso_hill::MtuParameters;
use impulso_model::{ExcitationDrive, Model, MtuTrace, PreparedTrial, Subject, TrialGeometry};

use crate::error::{CalibrationError, Result};
use crate::layout::{Layout, MtuEntry, QuantityValues, SubjectTable};
use crate::objective::TrialModel;
use crate::parameters::{MtuGroup, Quantity};
use crate::score::{ObjectiveSettings, TrialScore};

impl SubjectTable {
    /// The calibratable values of `subject`, its DOFs and its strength groups (members by
    /// their OpenSim names).
    pub fn from_subject(subject: &Subject) -> Result<Self> {
        let mtus = subject
            .mtus
            .iter()
            .map(|m| {
                let mut values = [0.0; Quantity::COUNT];
                for q in Quantity::ALL {
                    values[q.index()] = match q {
                        Quantity::C1 => m.activation.c1,
                        Quantity::C2 => m.activation.c2,
                        Quantity::ShapeFactor => m.activation.shape_factor,
                        Quantity::OptimalFiberLength => m.optimal_fiber_length,
                        Quantity::TendonSlackLength => m.tendon_slack_length,
                        Quantity::Strength => m.strength,
                    };
                }
                MtuEntry {
                    name: m.name.clone(),
                    short_name: (!m.short_name.is_empty()).then(|| m.short_name.clone()),
                    dofs: m.dofs.clone(),
                    values,
                }
            })
            .collect();
        let strength_groups = subject
            .strength_groups
            .iter()
            .map(|g| {
                let members = g
                    .mtus
                    .iter()
                    .map(|n| {
                        subject
                            .mtu_index(n)
                            .map(|i| subject.mtus[i].name.clone())
                            .ok_or_else(|| CalibrationError::UnknownMtu {
                                mtu: n.clone(),
                                what: format!("strength group '{}' of the subject", g.name),
                                available: subject
                                    .mtus
                                    .iter()
                                    .map(|m| m.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", "),
                            })
                    })
                    .collect::<Result<Vec<_>>>()?;
                Ok(MtuGroup::new(g.name.clone(), members))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(SubjectTable {
            dofs: subject.dofs.clone(),
            mtus,
            strength_groups,
        })
    }
}

impl Layout {
    /// `subject` with the values of point `x` (the other parameters untouched), validated.
    /// `subject` must be the one the layout was resolved for.
    pub fn calibrated_subject(&self, x: &[f64], subject: &Subject) -> Result<Subject> {
        if subject.mtus.len() != self.mtu_names().len()
            || subject
                .mtus
                .iter()
                .zip(self.mtu_names())
                .any(|(m, n)| &m.name != n)
        {
            return Err(CalibrationError::setting(
                "subject",
                &subject.name,
                "is not the subject the parameter set was resolved for",
            ));
        }
        let mut out = subject.clone();
        for (m, v) in out.mtus.iter_mut().zip(self.values(x)) {
            m.activation.c1 = v[Quantity::C1.index()];
            m.activation.c2 = v[Quantity::C2.index()];
            m.activation.shape_factor = v[Quantity::ShapeFactor.index()];
            m.optimal_fiber_length = v[Quantity::OptimalFiberLength.index()];
            m.tendon_slack_length = v[Quantity::TendonSlackLength.index()];
            m.strength = v[Quantity::Strength.index()];
        }
        out.validate()?;
        Ok(out)
    }
}

/// One calibration trial simulated by `impulso-model`: a [`PreparedTrial`] (usually a stance
/// with some lead-in frames before it, so that the activation filter and the fibre-length
/// history are settled when scoring starts) and the range of its frames that is scored.
///
/// Cheap to clone (the model and the prepared trial are shared).
#[derive(Debug, Clone)]
pub struct ModelTrial {
    name: String,
    model: Arc<Model>,
    prepared: Arc<PreparedTrial>,
    scored: Range<usize>,
    /// `[mtu][calibrated dof]`: the moment arm over the scored frames.
    arms: Arc<Vec<Vec<Option<Vec<f64>>>>>,
    /// The subject's parameters of every MTU (strength and the calibrated values are
    /// overwritten per call).
    hill: Arc<Vec<MtuParameters>>,
}

/// The working memory of [`ModelTrial::simulate`].
#[derive(Debug, Clone)]
pub struct ModelScratch {
    hill: Vec<MtuParameters>,
    trace: MtuTrace,
}

impl ModelTrial {
    /// A trial of `subject` on `model` (built for the trial's rate) scoring the frames
    /// `scored` of `prepared` on the calibrated DOFs `dofs`.
    pub fn new(
        name: impl Into<String>,
        subject: &Subject,
        model: Arc<Model>,
        prepared: Arc<PreparedTrial>,
        scored: Range<usize>,
        dofs: &[String],
    ) -> Result<Self> {
        let name = name.into();
        if scored.start >= scored.end || scored.end > prepared.len() {
            return Err(CalibrationError::InvalidTrial {
                trial: name,
                reason: format!(
                    "scored frames {}..{} are not within its {} frames",
                    scored.start,
                    scored.end,
                    prepared.len()
                ),
            });
        }
        let dof_index = dofs
            .iter()
            .map(|d| {
                subject
                    .dof_index(d)
                    .ok_or_else(|| CalibrationError::UnknownDof {
                        dof: d.clone(),
                        what: "the subject".into(),
                        available: subject.dofs.join(", "),
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let pairs = prepared.geometry().pairs();
        let arms = (0..subject.mtus.len())
            .map(|m| {
                dof_index
                    .iter()
                    .map(|&d| {
                        pairs
                            .iter()
                            .position(|&p| p == (m, d))
                            .map(|p| prepared.geometry().moment_arm(p)[scored.clone()].to_vec())
                    })
                    .collect()
            })
            .collect();
        Ok(ModelTrial {
            name,
            model,
            prepared,
            scored,
            arms: Arc::new(arms),
            hill: Arc::new(
                (0..subject.mtus.len())
                    .map(|m| subject.hill_parameters(m))
                    .collect(),
            ),
        })
    }

    /// The prepared trial.
    pub fn prepared(&self) -> &PreparedTrial {
        &self.prepared
    }

    /// The scored frames.
    pub fn scored(&self) -> Range<usize> {
        self.scored.clone()
    }

    /// The times of the scored frames, s.
    pub fn scored_times(&self) -> &[f64] {
        &self.prepared.time()[self.scored.clone()]
    }
}

impl TrialModel for ModelTrial {
    type Scratch = ModelScratch;

    fn new_scratch(&self) -> ModelScratch {
        ModelScratch {
            hill: self.hill.as_ref().clone(),
            trace: MtuTrace::with_frames(self.prepared.len()),
        }
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn scored_frames(&self) -> usize {
        self.scored.len()
    }

    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]> {
        self.arms[mtu][dof].as_deref()
    }

    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut ModelScratch,
    ) -> Result<f64> {
        let hill = &mut scratch.hill[mtu];
        hill.optimal_fiber_length = values[Quantity::OptimalFiberLength.index()];
        hill.tendon_slack_length = values[Quantity::TendonSlackLength.index()];
        hill.strength = 1.0;
        let activation = ActivationParameters::new(
            values[Quantity::C1.index()],
            values[Quantity::C2.index()],
            values[Quantity::ShapeFactor.index()],
        );
        self.model
            .simulate_mtu(&self.prepared, mtu, hill, activation, &mut scratch.trace)?;
        force.copy_from_slice(&scratch.trace.force[self.scored.clone()]);
        Ok(scratch.trace.penalty)
    }
}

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

/// Builds the calibration trial `name` from `trial` (angles and inverse-dynamics moments in
/// radians and N·m) over `window`: the frames from `window.start − window.lead_in` to
/// `window.end` are prepared with `drive` (geometry from the subject's kinematics), those from
/// `window.start` on are scored against the moments of `dofs` (interpolated at the frame
/// times when the moments are on another grid). `model` should be built for the trial's rate
/// (it is rebuilt for the window when the window's own rate estimate differs from it).
#[allow(clippy::too_many_arguments)]
pub fn window_trial(
    name: impl Into<String>,
    subject: &Subject,
    model: Arc<Model>,
    trial: &Trial,
    window: Window,
    drive: &mut dyn ExcitationDrive,
    dofs: &[String],
    objective: ObjectiveSettings,
) -> Result<(ModelTrial, TrialScore)> {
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
    let geometry = TrialGeometry::from_angles(subject, &angles)?;
    let prepared = Arc::new(PreparedTrial::new(subject, geometry, drive)?);
    // The model refuses a trial whose rate differs from its own in the last bits (the rate of
    // a window is estimated from its own times): build one for the window then.
    let model = if model.delay() == prepared.delay() {
        model
    } else {
        Arc::new(Model::for_trial(subject, &prepared, *model.options())?)
    };
    let scored = scored_first - first..last - first;
    let model_trial = ModelTrial::new(name.clone(), subject, model, prepared, scored, dofs)?;
    let moments = trial
        .moments
        .as_ref()
        .ok_or_else(|| bad("has no inverse-dynamics moments".into()))?;
    let experimental = experimental_moments(&name, moments, model_trial.scored_times(), dofs)?;
    let score = TrialScore::new(&name, dofs, experimental, objective)?
        .with_penalty_frames(model_trial.prepared().len());
    Ok((model_trial, score))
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
