//! The model (`impulso-model`): a whole trial open loop (`Model.run`) or frame by frame for
//! controllers (`Model.step`).

use impulso_core::{Stance, TimeSeries};
use impulso_model::{
    Model as RustModel, ModelOptions, PreparedTrial, Quantity, TrialGeometry, TrialOutput,
};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, Input};
use crate::drives::Drive;
use crate::errors::{ModelError, Raise};
use crate::primitives::Primitives;
use crate::subject::Subject;
use crate::trial::Trial;

/// Each per-MTU quantity and its Python name.
const QUANTITIES: [(Quantity, &str); 10] = [
    (Quantity::Excitation, "excitation"),
    (Quantity::Activation, "activation"),
    (Quantity::MtuLength, "mtu_length"),
    (Quantity::FiberLength, "fiber_length"),
    (Quantity::NormFiberLength, "norm_fiber_length"),
    (Quantity::FiberVelocity, "fiber_velocity"),
    (Quantity::NormFiberVelocity, "norm_fiber_velocity"),
    (Quantity::PennationAngle, "pennation_angle"),
    (Quantity::TendonStrain, "tendon_strain"),
    (Quantity::Force, "force"),
];

/// What a run gives: `time` (frames,), one (frames, MTUs) array per quantity in `quantities`
/// (excitation, activation, mtu_length, fiber_length, norm_fiber_length, fiber_velocity,
/// norm_fiber_velocity, pennation_angle, tendon_strain, force — SI units) and `moments`
/// (frames, DOFs), N·m, M = Σ r·F.
#[pyclass(frozen, module = "impulso")]
pub(crate) struct RunOutput {
    /// Time of each frame, s.
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    /// Joint moments, N·m, (frames, DOFs).
    #[pyo3(get)]
    moments: Py<PyArray2<f64>>,
    /// The MTU names (columns of the per-MTU arrays).
    #[pyo3(get)]
    mtu_names: Vec<String>,
    /// The DOF names (columns of `moments`).
    #[pyo3(get)]
    dof_names: Vec<String>,
    /// The per-MTU quantities by name.
    #[pyo3(get)]
    quantities: Py<PyDict>,
}

#[pymethods]
impl RunOutput {
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        self.quantities
            .bind(py)
            .get_item(name)?
            .ok_or_else(|| pyo3::exceptions::PyAttributeError::new_err(name.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "RunOutput({} MTUs, {} DOFs)",
            self.mtu_names.len(),
            self.dof_names.len()
        )
    }
}

fn run_output(py: Python<'_>, out: &TrialOutput) -> PyResult<RunOutput> {
    let frames = out.len();
    let quantities = PyDict::new(py);
    for (q, name) in QUANTITIES {
        let columns: Vec<&[f64]> = (0..out.mtu_names().len()).map(|m| out.mtu(q, m)).collect();
        quantities.set_item(name, arrays::from_columns(py, frames, &columns)?)?;
    }
    let moments: Vec<&[f64]> = (0..out.dof_names().len()).map(|d| out.moment(d)).collect();
    Ok(RunOutput {
        time: arrays::vector_from(py, out.time()).unbind(),
        moments: arrays::from_columns(py, frames, &moments)?.unbind(),
        mtu_names: out.mtu_names().to_vec(),
        dof_names: out.dof_names().to_vec(),
        quantities: quantities.unbind(),
    })
}

/// The model options by name.
fn options(name: &str, subject: &impulso_model::Subject) -> PyResult<ModelOptions> {
    match name {
        "default" => Ok(ModelOptions::default()),
        "ceinms_offline" => Ok(ModelOptions::ceinms_offline(subject.tendon)),
        "ceinms_online" => Ok(ModelOptions::ceinms_online()),
        other => Err(PyValueError::new_err(format!(
            "options: expected one of [\"default\", \"ceinms_offline\", \"ceinms_online\"], got {other:?}"
        ))),
    }
}

/// A subject's model. `run` simulates whole trials at the rate of their angles; `step`
/// advances one frame at `rate` Hz (given at construction) from joint angles and
/// excitations, for controllers.
#[pyclass(module = "impulso")]
pub(crate) struct Model {
    subject: impulso_model::Subject,
    options: ModelOptions,
    stepper: Option<RustModel>,
}

#[pymethods]
impl Model {
    /// `options`: "default", "ceinms_offline" (CEINMS 0.9 offline, step for step; no `step`)
    /// or "ceinms_online".
    #[new]
    #[pyo3(signature = (subject, *, rate = None, options = "default"))]
    fn new(subject: PyRef<'_, Subject>, rate: Option<f64>, options: &str) -> PyResult<Self> {
        let subject = subject.inner.clone();
        let options = self::options(options, &subject)?;
        let stepper = rate
            .map(|r| RustModel::new(&subject, r, options))
            .transpose()
            .raise::<ModelError>()?;
        Ok(Model {
            subject,
            options,
            stepper,
        })
    }

    /// Runs the model open loop over a trial: `ik` joint angles (an `impulso.Trial`, a
    /// `Storage` or a path), driven by EMG envelopes (`emg`: a `Storage` or path, or the
    /// trial's own; `emg_mapping` channels → MTUs, by name by default) or by `primitives`
    /// stretched to each stance (`stances`, or the trial's; `mapping` the XP→MTU mapping,
    /// Table 1 by default). The MTU geometry is the subject's B-splines at the angles.
    #[pyo3(signature = (ik, *, emg = None, emg_mapping = None, primitives = None, mapping = None, stances = None, outside_stance = "hold"))]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        py: Python<'_>,
        ik: &Bound<'_, PyAny>,
        emg: Option<&Bound<'_, PyAny>>,
        emg_mapping: Option<&Bound<'_, PyAny>>,
        primitives: Option<PyRef<'_, Primitives>>,
        mapping: Option<&Bound<'_, PyAny>>,
        stances: Option<Vec<(f64, f64)>>,
        outside_stance: &str,
    ) -> PyResult<RunOutput> {
        let (name, angles, trial_emg, trial_stances) = match ik.cast::<Trial>() {
            Ok(t) => {
                let t = &t.get().inner;
                (
                    t.name.clone(),
                    t.angles.clone(),
                    t.emg.clone(),
                    t.stances.clone(),
                )
            }
            Err(_) => (
                "ik".to_string(),
                crate::args::series(ik, "ik")?,
                None,
                Vec::new(),
            ),
        };
        let stances = match stances {
            Some(list) => list
                .into_iter()
                .map(|(start, end)| Stance { start, end })
                .collect(),
            None => trial_stances,
        };
        let drive = Drive::from_args(emg, emg_mapping, primitives, mapping, outside_stance)?;
        let mut drive = drive.build(&self.subject, trial_emg.as_ref(), &stances, &name)?;
        let subject = &self.subject;
        let options = self.options;
        let out = py.detach(|| simulate(subject, &angles, drive.as_mut(), options))?;
        run_output(py, &out)
    }

    /// One frame: `angles` (radians, one per `angle_dofs`) and `excitations` (one per MTU, in
    /// [0, 1]) → a dict of (MTUs,) arrays per quantity and "moments" (DOFs,). Needs `rate=`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        angles: &Bound<'py, PyAny>,
        excitations: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let stepper = self.stepper.as_mut().ok_or_else(|| {
            PyValueError::new_err("Model.step needs the frame rate: Model(subject, rate=...)")
        })?;
        let a = Input::new(angles, "angles")?;
        if a.shape() != [stepper.angle_dofs().len()] {
            return Err(a.shape_error(&format!(
                "({},) (one per Model.angle_dofs)",
                stepper.angle_dofs().len()
            )));
        }
        let e = Input::new(excitations, "excitations")?;
        if e.shape() != [stepper.mtu_names().len()] {
            return Err(e.shape_error(&format!("({},) (one per MTU)", stepper.mtu_names().len())));
        }
        let (a, e) = (a.values()?, e.values()?);
        let frame = stepper.step(&a, &e).raise::<ModelError>()?;
        let out = PyDict::new(py);
        for (q, name) in QUANTITIES {
            out.set_item(name, arrays::vector_from(py, frame.get(q)))?;
        }
        out.set_item("moments", arrays::vector_from(py, frame.moments()))?;
        Ok(out)
    }

    /// Feeds one frame of `excitations` (one per MTU) into the delay lines without advancing:
    /// call it `delay_samples` times before the first `step` to start from a known excitation
    /// history instead of rest. Needs `rate=`.
    fn preload(&mut self, excitations: &Bound<'_, PyAny>) -> PyResult<()> {
        let stepper = self.stepper.as_mut().ok_or_else(|| {
            PyValueError::new_err("Model.preload needs the frame rate: Model(subject, rate=...)")
        })?;
        let e = Input::new(excitations, "excitations")?;
        if e.shape() != [stepper.mtu_names().len()] {
            return Err(e.shape_error(&format!("({},) (one per MTU)", stepper.mtu_names().len())));
        }
        stepper.preload(&e.values()?).raise::<ModelError>()
    }

    /// The electromechanical delay in frames at `rate` (0 without `rate=`).
    #[getter]
    fn delay_samples(&self) -> usize {
        self.stepper.as_ref().map_or(0, |s| s.delay().samples())
    }

    /// Back to rest (the activation filters, delay lines and fibre states).
    fn reset(&mut self) {
        if let Some(s) = self.stepper.as_mut() {
            s.reset();
        }
    }

    /// The MTU names, in output order.
    #[getter]
    fn mtu_names(&self) -> Vec<String> {
        self.subject.mtus.iter().map(|m| m.name.clone()).collect()
    }

    /// The DOFs of the moments.
    #[getter]
    fn dof_names(&self) -> Vec<String> {
        self.subject.dofs.clone()
    }

    /// The DOFs of the angles `step` takes, in order (needs `rate=`).
    #[getter]
    fn angle_dofs(&self) -> Vec<String> {
        self.stepper
            .as_ref()
            .map_or_else(Vec::new, |s| s.angle_dofs().to_vec())
    }
}

/// Geometry, excitations and the open-loop run of one trial.
fn simulate(
    subject: &impulso_model::Subject,
    angles: &TimeSeries,
    drive: &mut dyn impulso_model::ExcitationDrive,
    options: ModelOptions,
) -> PyResult<TrialOutput> {
    let geometry = TrialGeometry::from_angles(subject, angles).raise::<ModelError>()?;
    let prepared = PreparedTrial::new(subject, geometry, drive).raise::<ModelError>()?;
    let model = RustModel::for_trial(subject, &prepared, options).raise::<ModelError>()?;
    model.simulate(&prepared).raise::<ModelError>()
}
