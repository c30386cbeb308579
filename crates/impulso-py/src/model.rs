//! The model (`impulso-model`): a whole trial open loop (`Model.run`) or frame by frame for
//! controllers (`Model.step`).

use impulso_core::{Stance, TimeSeries};
use impulso_model::{
    Model as RustModel, ModelOptions, PreparedTrial, Quantity, TrialGeometry, TrialOutput,
};
use numpy::{PyArray1, PyArray2};
use std::borrow::Cow;
use std::sync::{Mutex, MutexGuard};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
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

/// Where a run's moments are among its slots, after the quantities.
const MOMENTS: usize = QUANTITIES.len();

/// One (frames, columns) array of a run: Impulso's own columns (one buffer per MTU or DOF)
/// until Python first reads it, then the array made from them, kept.
enum Slot {
    Columns(Vec<Vec<f64>>),
    Array(Py<PyArray2<f64>>),
}

/// What a run gives: `time` (frames,), one (frames, MTUs) array per quantity in `quantities`
/// (excitation, activation, mtu_length, fiber_length, norm_fiber_length, fiber_velocity,
/// norm_fiber_velocity, pennation_angle, tendon_strain, force — SI units) and `moments`
/// (frames, DOFs), N·m, M = Σ r·F. `time` is the run's own buffer (no copy); the other arrays
/// are made on first read (one copy of their columns, then the same array at every read).
#[pyclass(frozen, module = "impulso")]
pub(crate) struct RunOutput {
    /// Time of each frame, s.
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    /// The MTU names (columns of the per-MTU arrays).
    #[pyo3(get)]
    mtu_names: Vec<String>,
    /// The DOF names (columns of `moments`).
    #[pyo3(get)]
    dof_names: Vec<String>,
    frames: usize,
    /// The quantities in `QUANTITIES` order, then the moments (`MOMENTS`).
    slots: Mutex<[Slot; 11]>,
}

impl RunOutput {
    fn new(py: Python<'_>, out: TrialOutput) -> PyResult<Self> {
        let frames = out.len();
        let mut columns = out.into_columns();
        let mut slots: [Slot; 11] = std::array::from_fn(|_| Slot::Columns(Vec::new()));
        for (slot, (q, _)) in slots.iter_mut().zip(QUANTITIES) {
            *slot = Slot::Columns(columns.take(q));
        }
        slots[MOMENTS] = Slot::Columns(columns.moments);
        Ok(RunOutput {
            time: arrays::vector(py, columns.time).unbind(),
            mtu_names: columns.mtu_names,
            dof_names: columns.dof_names,
            frames,
            slots: Mutex::new(slots),
        })
    }

    fn slots(&self) -> PyResult<MutexGuard<'_, [Slot; 11]>> {
        self.slots
            .lock()
            .map_err(|_| PyRuntimeError::new_err("RunOutput: a conversion panicked"))
    }

    /// Slot `i`'s array, made from the columns on first read. No lock is held while Python
    /// allocates (a finalizer run by the garbage collector may read this output).
    fn quantity<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (values, n) = match &self.slots()?[i] {
            Slot::Array(a) => return Ok(a.bind(py).clone()),
            Slot::Columns(columns) => (arrays::concatenate(self.frames, columns)?, columns.len()),
        };
        let array = arrays::fortran(py, self.frames, n, values)?;
        let mut slots = self.slots()?;
        if let Slot::Array(a) = &slots[i] {
            return Ok(a.bind(py).clone());
        }
        slots[i] = Slot::Array(array.clone().unbind());
        Ok(array)
    }
}

#[pymethods]
impl RunOutput {
    /// Joint moments, N·m, (frames, DOFs).
    #[getter]
    fn moments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.quantity(py, MOMENTS)
    }

    /// The per-MTU quantities by name.
    #[getter]
    fn quantities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (i, (_, name)) in QUANTITIES.iter().enumerate() {
            dict.set_item(name, self.quantity(py, i)?)?;
        }
        Ok(dict)
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        match QUANTITIES.iter().position(|(_, n)| *n == name) {
            Some(i) => Ok(self.quantity(py, i)?.into_any()),
            None => Err(pyo3::exceptions::PyAttributeError::new_err(
                name.to_string(),
            )),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "RunOutput({} MTUs, {} DOFs)",
            self.mtu_names.len(),
            self.dof_names.len()
        )
    }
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
        // A Trial's series are borrowed (the object is frozen and alive for the call), not copied.
        let trial = ik.cast::<Trial>().ok().map(|t| &t.get().inner);
        let owned;
        let (name, angles, trial_emg, trial_stances) = match trial {
            Some(t) => (
                t.name.as_str(),
                &t.angles,
                t.emg.as_ref(),
                t.stances.as_slice(),
            ),
            None => {
                owned = crate::args::series(ik, "ik")?;
                ("ik", &owned, None, &[][..])
            }
        };
        let stances: Cow<'_, [Stance]> = match stances {
            Some(list) => list
                .into_iter()
                .map(|(start, end)| Stance { start, end })
                .collect(),
            None => Cow::Borrowed(trial_stances),
        };
        let drive = Drive::from_args(emg, emg_mapping, primitives, mapping, outside_stance)?;
        let mut drive = drive.build(&self.subject, trial_emg, &stances, name)?;
        let subject = &self.subject;
        let options = self.options;
        let out = py.detach(|| simulate(subject, angles, drive.as_mut(), options))?;
        RunOutput::new(py, out)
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
