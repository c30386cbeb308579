//! CEINMS calibrations run with `impulso-calibration`: a calibration file's step (DOFs,
//! `minimizeTorqueError`, parameter set) over its trials, each trial simulated as CEINMS
//! simulates it ([`CeinmsTrialModel`]), and the result written back into the CEINMS subject.
//!
//! What maps onto what:
//!
//! * CEINMS's parameters `c1`, `c2`, `shapeFactor`, `optimalFibreLength`, `tendonSlackLength`,
//!   `strengthCoefficient`; the four CEINMS reads and ignores (`pennationAngle`,
//!   `maxIsometricForce`, `emDelay`, `percentageChange`) are ignored here too; `damping` and
//!   `maxContractionVelocity` (which CEINMS calibrates) are refused.
//! * `<single/>` → one value per MTU spanning a calibrated DOF, `<global/>` → one value,
//!   `<muscleGroups>` → one value per group; `<absolute>` and `<relativeToSubjectValue>` ranges.
//!   CEINMS bounds a relative group by its first MTU's value; Impulso scales each MTU's own
//!   value (the same when the members start equal, as CEINMS's strength coefficients do).
//! * the objective is CEINMS's (`impulso_calibration::ObjectiveKind::Ceinms`, the same as
//!   [`crate::TorqueErrorObjective`]); the annealer is Corana/Goffe with CEINMS's settings and
//!   CEINMS's initial steps (half of each range). CEINMS checks its evaluation budget only after
//!   a whole temperature: [`ceinms_budget`] gives the number of evaluations it then makes.

use std::sync::Arc;

use impulso_activation::ActivationParameters;
use impulso_calibration::{
    Assignment as GroupAssignment, CalibrationError, CalibrationSettings, Layout, MtuGroup,
    ObjectiveKind, ObjectiveSettings, ParameterSet, ParameterSpec as Spec, Quantity,
    QuantityValues, Range as Bounds, TrialModel, TrialScore,
};
use impulso_hill::EquilibriumSettings;
use impulso_model::{Model, ModelOptions, MtuTrace, PreparedTrial};

use crate::calibration::{
    AnnealingSettings, CalibrationStep, CeinmsAssignment, CeinmsCalibration, CeinmsRange,
    ParameterKind,
};
use crate::convert::to_model_subject;
use crate::error::{CeinmsError, Result};
use crate::excitation::ExcitationGenerator;
use crate::execution::CeinmsTendon;
use crate::run::{CeinmsModel, ScheduledTrial};
use crate::subject::{CalibrationInfo, CeinmsSubject, Dialect};
use crate::trial::CeinmsTrial;

/// How a CEINMS calibration solves each frame's elastic-tendon equilibrium (a stiff tendon has
/// none to solve: both give the same numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CalibrationSolver {
    /// CEINMS's: Brent's method on `[0.2, 2] l_opt` to the calibration file's tolerance, as
    /// CEINMS and `impulso ceinms run` solve it, so that the calibrated subject, run, gives the
    /// objective the annealer reported.
    #[default]
    Ceinms,
    /// Newton's method to 1e-10 N on the same bracket (`EquilibriumSettings::CEINMS`, as
    /// `impulso-model` solves it by default): about 3× faster with an elastic tendon (most of a
    /// CEINMS calibration's time is Brent's iterations); each frame's fibre length differs
    /// from CEINMS's within the file's tolerance, so the annealer takes another path.
    Newton,
}

impl CalibrationSolver {
    /// `options` (the run's, [`CeinmsModel::model_options`]) with this solver.
    fn apply(self, options: ModelOptions) -> ModelOptions {
        match self {
            CalibrationSolver::Newton => ModelOptions {
                equilibrium: EquilibriumSettings::CEINMS,
                ..options
            },
            CalibrationSolver::Ceinms => options,
        }
    }
}

/// One calibration trial, simulated as CEINMS simulates it: each evaluation is
/// `impulso_model::Model::simulate_mtu` on the trial laid out on CEINMS's frames.
#[derive(Debug, Clone)]
pub struct CeinmsTrialModel {
    name: String,
    model: Arc<CeinmsModel>,
    /// The model's engine for this trial (its options, with the calibration's solver).
    engine: Model,
    prepared: PreparedTrial,
    trial: Arc<ScheduledTrial>,
    /// Calibrated DOF → the model's DOF.
    dofs: Vec<usize>,
    /// Per MTU, per calibrated DOF: the MTU's position in that DOF's list.
    positions: Vec<Vec<Option<usize>>>,
}

impl CeinmsTrialModel {
    /// The trial `trial` of `model` scored on the DOFs `dofs` (names of the model's DOFs),
    /// each MTU simulated as the model simulates it ([`CalibrationSolver::Ceinms`]).
    pub fn new(
        name: impl Into<String>,
        model: Arc<CeinmsModel>,
        trial: Arc<ScheduledTrial>,
        dofs: &[String],
    ) -> Result<Self> {
        let indices = dofs
            .iter()
            .map(|name| {
                model
                    .dofs()
                    .iter()
                    .position(|d| &d.name == name)
                    .ok_or_else(|| CeinmsError::UnknownDof { dof: name.clone() })
            })
            .collect::<Result<Vec<_>>>()?;
        let positions = (0..model.subject().mtus.len())
            .map(|m| {
                indices
                    .iter()
                    .map(|&d| model.dofs()[d].mtus.iter().position(|&k| k == m))
                    .collect()
            })
            .collect();
        let prepared = model.model_trial(&trial)?;
        let engine = model.engine(&prepared, model.model_options())?;
        Ok(CeinmsTrialModel {
            name: name.into(),
            engine,
            prepared,
            model,
            trial,
            dofs: indices,
            positions,
        })
    }

    /// The trial with each frame's elastic equilibrium solved by `solver`.
    pub fn with_solver(mut self, solver: CalibrationSolver) -> Result<Self> {
        let options = solver.apply(self.model.model_options());
        self.engine = self.model.engine(&self.prepared, options)?;
        Ok(self)
    }

    /// The external torques of the calibrated DOFs, for the trial's [`TrialScore`].
    pub fn experimental(&self) -> Result<Vec<Vec<f64>>> {
        let torques = self.trial.external_torques.as_ref().ok_or_else(|| {
            CeinmsError::mismatch(format!(
                "trial '{}' has no external torques to calibrate against",
                self.name
            ))
        })?;
        Ok(self.dofs.iter().map(|&d| torques[d].clone()).collect())
    }
}

impl TrialModel for CeinmsTrialModel {
    type Scratch = MtuTrace;

    fn new_scratch(&self) -> MtuTrace {
        MtuTrace::with_frames(self.trial.frames())
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn scored_frames(&self) -> usize {
        self.trial.frames()
    }

    fn moment_arm(&self, mtu: usize, dof: usize) -> Option<&[f64]> {
        let k = (*self.positions.get(mtu)?.get(dof)?)?;
        Some(&self.trial.moment_arms[self.dofs[dof]][k])
    }

    fn simulate(
        &self,
        mtu: usize,
        values: &QuantityValues,
        force: &mut [f64],
        scratch: &mut MtuTrace,
    ) -> impulso_calibration::Result<f64> {
        let mut params = self.engine.mtu(mtu).parameters().clone();
        params.optimal_fiber_length = values[Quantity::OptimalFiberLength.index()];
        params.tendon_slack_length = values[Quantity::TendonSlackLength.index()];
        params.strength = 1.0;
        let activation = ActivationParameters::new(
            values[Quantity::C1.index()],
            values[Quantity::C2.index()],
            values[Quantity::ShapeFactor.index()],
        );
        self.engine
            .simulate_mtu(&self.prepared, mtu, &params, activation, scratch)
            .map_err(|e| CalibrationError::InvalidTrial {
                trial: self.name.clone(),
                reason: CeinmsError::from(e).to_string(),
            })?;
        force.copy_from_slice(&scratch.force);
        Ok(scratch.penalty)
    }
}

/// The number of evaluations CEINMS makes with `settings` on `n` parameters: it checks
/// `maxNoEval` only after each temperature (`NS · NT · n` evaluations), and counts the first
/// evaluation too.
pub fn ceinms_budget(settings: &AnnealingSettings, n: usize) -> u64 {
    let per_temperature = u64::from(settings.ns) * u64::from(settings.nt) * n as u64;
    if per_temperature == 0 {
        return 1;
    }
    1 + settings.max_no_eval.div_ceil(per_temperature) * per_temperature
}

/// `impulso-calibration` settings equal to CEINMS's annealing settings, for `n` parameters,
/// with CEINMS's objective and a budget of [`ceinms_budget`] evaluations.
pub fn calibration_settings(
    settings: &AnnealingSettings,
    n: usize,
    seed: u64,
) -> CalibrationSettings {
    let mut out = CalibrationSettings::recommended();
    out.anneal.initial_temperature = settings.t;
    out.anneal.temperature_reduction = settings.rt;
    out.anneal.cycles_per_step_adjustment = settings.ns as usize;
    out.anneal.step_adjustments_per_temperature = settings.nt as usize;
    out.anneal.tolerance = settings.epsilon;
    out.anneal.tolerance_temperatures = settings.no_epsilon as usize;
    out.anneal.max_evaluations = ceinms_budget(settings, n);
    out.anneal.initial_steps = impulso_anneal::InitialSteps::FractionOfRange(0.5);
    out.seed = seed;
    out.objective = ObjectiveSettings {
        kind: ObjectiveKind::Ceinms,
        penalty_weight: 1.0,
    };
    out
}

/// The parameter set of a CEINMS calibration step.
pub fn parameter_set(step: &CalibrationStep) -> Result<ParameterSet> {
    let mut parameters = Vec::new();
    for p in &step.parameters {
        let quantity = match p.kind {
            ParameterKind::C1 => Quantity::C1,
            ParameterKind::C2 => Quantity::C2,
            ParameterKind::ShapeFactor => Quantity::ShapeFactor,
            ParameterKind::OptimalFibreLength => Quantity::OptimalFiberLength,
            ParameterKind::TendonSlackLength => Quantity::TendonSlackLength,
            ParameterKind::StrengthCoefficient => Quantity::Strength,
            ParameterKind::Damping | ParameterKind::MaxContractionVelocity => {
                return Err(CeinmsError::mismatch(format!(
                    "calibrating '{}' is not supported (c1, c2, shapeFactor, optimalFibreLength, \
                     tendonSlackLength and strengthCoefficient are)",
                    p.kind.name()
                )));
            }
            // CEINMS reads these and leaves the subject unchanged.
            _ => continue,
        };
        let assignment = match &p.assignment {
            CeinmsAssignment::Single => GroupAssignment::PerMtu,
            CeinmsAssignment::Global => GroupAssignment::Global,
            CeinmsAssignment::Groups(groups) => GroupAssignment::Groups(
                groups
                    .iter()
                    .enumerate()
                    .map(|(i, g)| {
                        MtuGroup::new(format!("{} group {}", p.kind.name(), i + 1), g.clone())
                    })
                    .collect(),
            ),
        };
        let range = match p.range {
            CeinmsRange::Absolute(l, u) => Bounds::Absolute([l, u]),
            CeinmsRange::RelativeToSubjectValue(l, u) => Bounds::Relative([l, u]),
        };
        parameters.push(Spec {
            quantity,
            assignment,
            range,
            mtus: None,
            regularisation: None,
        });
    }
    Ok(ParameterSet { parameters })
}

/// A CEINMS calibration step ready to run: the layout of its parameters and its trials.
pub struct PreparedCalibration {
    /// Where each parameter goes.
    pub layout: Layout,
    /// The trials and their scoring.
    pub trials: Vec<(CeinmsTrialModel, TrialScore)>,
    /// The model the trials were prepared with (the starting subject).
    pub model: Arc<CeinmsModel>,
}

impl PreparedCalibration {
    /// The annealing of this step as `impulso ceinms calibrate` runs it: CEINMS's settings
    /// `annealing` ([`calibration_settings`], its evaluation budget included) with `seed`,
    /// from [`Layout::start`].
    pub fn annealing(
        self,
        annealing: &AnnealingSettings,
        seed: u64,
    ) -> Result<impulso_calibration::Calibration<CeinmsTrialModel>> {
        let settings = calibration_settings(annealing, self.layout.len(), seed);
        Ok(impulso_calibration::Calibration::new(
            self.layout,
            self.trials,
            settings,
        )?)
    }
}

/// Prepares step `step` of `calibration` for `subject`, its excitations made by `generator`,
/// the elastic equilibria solved by `solver`.
pub fn prepare_calibration(
    subject: &CeinmsSubject,
    generator: &ExcitationGenerator,
    calibration: &CeinmsCalibration,
    step: usize,
    solver: CalibrationSolver,
) -> Result<PreparedCalibration> {
    if subject.dialect == Dialect::CeinmsRt {
        return Err(CeinmsError::mismatch(
            "CEINMS calibration files calibrate CEINMS 0.9 subjects; convert a CEINMS-RT subject \
             first (set its dialect to CEINMS 0.9 and give it an excitation generator)",
        ));
    }
    let tendon = match calibration.tendon {
        t @ (CeinmsTendon::Stiff | CeinmsTendon::EquilibriumElastic { .. }) => t,
        CeinmsTendon::IntegrationElastic { .. } => {
            return Err(CeinmsError::mismatch(
                "<integrationElastic> is not supported: use <equilibriumElastic/> or <stiff/>",
            ));
        }
    };
    let step = calibration.steps.get(step).ok_or_else(|| {
        CeinmsError::mismatch(format!(
            "the calibration has {} steps, not {}",
            calibration.steps.len(),
            step + 1
        ))
    })?;
    let model = Arc::new(CeinmsModel::with_tendon(subject, tendon)?);
    let converted = to_model_subject(subject, impulso_model::TendonModel::Rigid)?;
    let layout = Layout::resolve(&parameter_set(step)?, &converted.subject, &step.dofs)?;
    let objective = ObjectiveSettings {
        kind: ObjectiveKind::Ceinms,
        penalty_weight: 1.0,
    };
    let mut trials = Vec::new();
    for path in &calibration.trials {
        let trial = CeinmsTrial::load_file(path, subject, generator)?;
        let prepared = Arc::new(model.prepare(&trial)?);
        let name = path.display().to_string();
        let trial_model = CeinmsTrialModel::new(name.clone(), model.clone(), prepared, &step.dofs)?
            .with_solver(solver)?;
        let score = TrialScore::new(&name, &step.dofs, trial_model.experimental()?, objective)?;
        trials.push((trial_model, score));
    }
    Ok(PreparedCalibration {
        layout,
        trials,
        model,
    })
}

/// `subject` with the values of the optimiser's point `x` of `layout` (c1, c2, shape factor,
/// optimal fibre length, tendon slack length, strength coefficient of every MTU), and its
/// `<calibrationInfo>` saying where it comes from.
pub fn calibrated_subject(
    subject: &CeinmsSubject,
    layout: &Layout,
    x: &[f64],
    start_subject_file: &str,
    steps: &[String],
) -> CeinmsSubject {
    let values = layout.values(x);
    let mut out = subject.clone();
    for (m, name) in layout.mtu_names().iter().enumerate() {
        if let Some(mtu) = out.mtus.iter_mut().find(|k| &k.name == name) {
            let v = &values[m];
            mtu.c1 = v[Quantity::C1.index()];
            mtu.c2 = v[Quantity::C2.index()];
            mtu.shape_factor = v[Quantity::ShapeFactor.index()];
            mtu.optimal_fibre_length = v[Quantity::OptimalFiberLength.index()];
            mtu.tendon_slack_length = v[Quantity::TendonSlackLength.index()];
            mtu.strength_coefficient = v[Quantity::Strength.index()];
        }
    }
    out.calibration_info = Some(CalibrationInfo::Calibrated {
        start_subject_file: start_subject_file.to_string(),
        calibration_sequence: steps.to_vec(),
    });
    out
}
