//! [`ModelTrial`]: a calibration trial simulated by `impulso-model`.

use std::ops::Range;
use std::sync::Arc;

use impulso_activation::ActivationParameters;
use impulso_hill::MtuParameters;
use impulso_model::{Model, MtuTrace, PreparedTrial, Subject};

use crate::error::{CalibrationError, Result};
use crate::layout::QuantityValues;
use crate::objective::TrialModel;
use crate::parameters::Quantity;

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
    /// `[mtu][calibrated dof]`: the moment arm over the scored frames at path scale 1 (the
    /// prepared geometry's divided by the subject's path scale).
    arms: Arc<Vec<Vec<Option<Vec<f64>>>>>,
    /// The subject's path scale of every MTU: the prepared geometry has it already.
    path_scales: Arc<Vec<f64>>,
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
        let path_scales: Vec<f64> = (0..subject.mtus.len())
            .map(|m| subject.path_scale(m))
            .collect();
        let arms = (0..subject.mtus.len())
            .map(|m| {
                dof_index
                    .iter()
                    .map(|&d| {
                        pairs.iter().position(|&p| p == (m, d)).map(|p| {
                            let arm = &prepared.geometry().moment_arm(p)[scored.clone()];
                            match path_scales[m] {
                                1.0 => arm.to_vec(),
                                k => arm.iter().map(|r| r / k).collect(),
                            }
                        })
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
            path_scales: Arc::new(path_scales),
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

    fn personalisable_geometry(&self) -> bool {
        self.prepared.geometry().from_subject_splines()
    }

    /// The path scale `k` acts through the MTU's length scale invariance: a Hill MTU of path
    /// `ρ l(q)` with `l_opt`, `l_ts` has exactly the fibre state and force of one of path
    /// `l(q)` with `l_opt / ρ`, `l_ts / ρ` (every length, velocity included, enters
    /// normalised by `l_opt` or `l_ts`; the pennation width is `l_opt sin φ0`), `ρ = k / k₀`
    /// and `k₀` the scale the prepared geometry has. So a path-scale move re-simulates only
    /// its MTU, on the prepared geometry; its moment arms are scaled by the objective. Tested
    /// against a simulation on the scaled splines.
    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut ModelScratch,
    ) -> Result<f64> {
        let hill = &mut scratch.hill[mtu];
        let rho = values[Quantity::PathScale.index()] / self.path_scales[mtu];
        hill.optimal_fiber_length = values[Quantity::OptimalFiberLength.index()] / rho;
        hill.tendon_slack_length = values[Quantity::TendonSlackLength.index()] / rho;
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
