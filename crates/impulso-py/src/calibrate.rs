//! Calibration (`impulso-calibration`, as `impulso calibrate`): the subject's parameters
//! adjusted by simulated annealing on windows of recorded trials, with a progress callback,
//! checkpoints, resume, and Ctrl-C stopping cleanly.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use impulso_calibration::{
    CalibrationProblem, CalibrationSettings, Checkpoint, ParameterSet, RunControl, RunProgress,
    Window,
};
use impulso_core::Trial as RustTrial;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::drives::Drive;
use crate::errors::{CalibrationError, FileError, Raise};
use crate::primitives::Primitives;
use crate::subject::Subject;
use crate::trial::Trial;

/// What a calibration gives: the calibrated `subject`, the objective before (`initial_value`)
/// and after (`best_value`), the `status` ("Converged", "BudgetExhausted" or "Stopped"), the
/// `evaluations`, the calibration `trials` (windows) and the last `checkpoint` (JSON text, for
/// `resume=`).
#[pyclass(frozen, get_all, module = "impulso")]
pub(crate) struct CalibrationResult {
    /// The calibrated subject (the best point found).
    subject: Py<Subject>,
    /// The objective at the subject's initial parameters.
    initial_value: f64,
    /// The objective at the best point.
    best_value: f64,
    /// "Converged", "BudgetExhausted" or "Stopped".
    status: String,
    /// Evaluations, all chains together (across resumed sessions).
    evaluations: u64,
    /// The names of the calibration windows, `<trial>#<stance>` or `<trial>`.
    trials: Vec<String>,
    /// The checkpoint at the end of the run (JSON text): `calibrate(..., resume=...)` continues
    /// from it.
    checkpoint: String,
}

#[pymethods]
impl CalibrationResult {
    fn __repr__(&self) -> String {
        format!(
            "CalibrationResult(status={:?}, best_value={}, evaluations={})",
            self.status, self.best_value, self.evaluations
        )
    }
}

/// The windows of `trial`: each of its stances `selected` (all by default) with `lead_in`
/// before it, or the whole trial when it has none.
fn windows(
    trial: &RustTrial,
    selected: Option<&[usize]>,
    lead_in: f64,
) -> PyResult<Vec<(String, Window)>> {
    if trial.stances.is_empty() {
        let (start, end) = trial.angles.span().ok_or_else(|| {
            PyValueError::new_err(format!("{}: the trial has no frames", trial.name))
        })?;
        let window = Window {
            start,
            end,
            lead_in: 0.0,
        };
        return Ok(vec![(trial.name.clone(), window)]);
    }
    let all: Vec<usize> = (0..trial.stances.len()).collect();
    selected
        .unwrap_or(&all)
        .iter()
        .map(|&i| {
            let s = trial.stances.get(i).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "stances: stance {i} asked for, trial {:?} has {} (0 to {})",
                    trial.name,
                    trial.stances.len(),
                    trial.stances.len().saturating_sub(1)
                ))
            })?;
            let window = Window {
                start: s.start,
                end: s.end,
                lead_in,
            };
            Ok((format!("{}#{i}", trial.name), window))
        })
        .collect()
}

/// The DOFs of the subject every trial has a moment for.
fn default_dofs(subject: &impulso_model::Subject, trials: &[RustTrial]) -> Vec<String> {
    subject
        .dofs
        .iter()
        .filter(|d| {
            trials.iter().all(|t| {
                t.moments
                    .as_ref()
                    .is_some_and(|m| m.column_index(d).is_some())
            })
        })
        .cloned()
        .collect()
}

/// The progress report as the dict the callback receives.
fn progress_dict<'py>(py: Python<'py>, p: &RunProgress) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("evaluations", p.evaluations)?;
    d.set_item("max_evaluations", p.max_evaluations)?;
    d.set_item("best_value", p.best_value)?;
    d.set_item("temperature", p.temperature)?;
    d.set_item("temperatures_done", p.temperatures_done)?;
    d.set_item("running_chains", p.running_chains)?;
    Ok(d)
}

/// The settings: `recommended`, then `settings` (JSON), then the keyword overrides.
fn settings(
    given: Option<&Bound<'_, PyAny>>,
    max_evaluations: Option<u64>,
    seed: Option<u64>,
    chains: Option<usize>,
) -> PyResult<CalibrationSettings> {
    let mut settings = match given {
        Some(s) => serde_json::from_str(&crate::args::json(s, "settings")?)
            .map_err(|e| PyValueError::new_err(format!("settings: {e}")))?,
        None => CalibrationSettings::recommended(),
    };
    if let Some(n) = max_evaluations {
        settings.anneal.max_evaluations = n;
    }
    if let Some(seed) = seed {
        settings.seed = seed;
    }
    if let Some(chains) = chains {
        settings.chains = chains;
    }
    Ok(settings)
}

/// Calibrates `subject` on `trials` (a list of `impulso.Trial` with inverse-dynamics moments):
/// every stance of each (or those in `stances`, indices), with `lead_in` seconds simulated
/// before it, or the whole trial when it has no stances; the DOFs every trial has a moment for
/// (or `dofs`); `parameters` a parameter-set JSON (default: the paper's, SPEC §9). Driven by
/// each trial's EMG (`emg_mapping`, by name by default) or by `primitives` (with `mapping`).
/// `settings` is the settings JSON of `impulso calibrate --settings`; `max_evaluations`,
/// `seed` and `chains` override it. `progress(dict)` is called a few times per second (keys
/// evaluations, max_evaluations, best_value, temperature, temperatures_done, running_chains);
/// an exception it raises stops the run cleanly and is raised again. A checkpoint is written
/// to `checkpoint` every `checkpoint_every` s and at the end; `resume` (a checkpoint file)
/// continues a run exactly. Ctrl-C stops cleanly and raises `KeyboardInterrupt` whose
/// `result` attribute holds the best subject so far and the checkpoint. The GIL is released
/// while annealing.
#[pyfunction]
#[pyo3(signature = (subject, trials, *, dofs = None, parameters = None, emg_mapping = None, primitives = None, mapping = None, outside_stance = "hold", stances = None, lead_in = 0.3, settings = None, max_evaluations = None, seed = None, chains = None, progress = None, checkpoint = None, checkpoint_every = 5.0, resume = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn calibrate(
    py: Python<'_>,
    subject: PyRef<'_, Subject>,
    trials: Vec<PyRef<'_, Trial>>,
    dofs: Option<Vec<String>>,
    parameters: Option<&Bound<'_, PyAny>>,
    emg_mapping: Option<&Bound<'_, PyAny>>,
    primitives: Option<PyRef<'_, Primitives>>,
    mapping: Option<&Bound<'_, PyAny>>,
    outside_stance: &str,
    stances: Option<Vec<usize>>,
    lead_in: f64,
    settings: Option<&Bound<'_, PyAny>>,
    max_evaluations: Option<u64>,
    seed: Option<u64>,
    chains: Option<usize>,
    progress: Option<Py<PyAny>>,
    checkpoint: Option<PathBuf>,
    checkpoint_every: f64,
    resume: Option<PathBuf>,
) -> PyResult<CalibrationResult> {
    if !(lead_in.is_finite() && lead_in >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "lead_in: must be >= 0 s, got {lead_in}"
        )));
    }
    if !(checkpoint_every.is_finite() && checkpoint_every > 0.0) {
        return Err(PyValueError::new_err(format!(
            "checkpoint_every: must be > 0 s, got {checkpoint_every}"
        )));
    }
    if trials.is_empty() {
        return Err(PyValueError::new_err("trials: no trial given"));
    }
    if let Some(p) = &progress
        && !p.bind(py).is_callable()
    {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "progress: expected a callable taking one dict",
        ));
    }
    let initial = subject.inner.clone();
    let trials: Vec<RustTrial> = trials.iter().map(|t| t.inner.clone()).collect();
    let drive = Drive::from_args(None, emg_mapping, primitives, mapping, outside_stance)?;
    let set = match parameters {
        Some(p) => serde_json::from_str(&crate::args::json(p, "parameters")?)
            .map_err(|e| PyValueError::new_err(format!("parameters: {e}")))?,
        None => ParameterSet::sartori2013(),
    };
    let settings = self::settings(settings, max_evaluations, seed, chains)?;
    let dofs = dofs.unwrap_or_else(|| default_dofs(&initial, &trials));
    if dofs.is_empty() {
        return Err(PyErr::new::<CalibrationError, _>(
            "no DOF of the subject has moments in every trial",
        ));
    }
    let resumed: Option<Checkpoint> = match &resume {
        Some(path) => {
            let text = impulso_io::read_text(path).raise::<FileError>()?;
            Some(
                serde_json::from_str(&text)
                    .map_err(|e| PyErr::new::<FileError, _>(format!("{}: {e}", path.display())))?,
            )
        }
        None => None,
    };

    let stop = AtomicBool::new(false);
    let mut raised: Option<PyErr> = None;
    let mut saved: Option<Checkpoint> = None;
    let mut save_error: Option<PyErr> = None;
    let run = py.detach(|| -> PyResult<_> {
        let mut problem =
            CalibrationProblem::new(&initial, &dofs).with_objective(settings.objective);
        let layout = problem.layout(&set).raise::<CalibrationError>()?;
        for trial in &trials {
            let selected = stances.as_deref();
            for (name, window) in windows(trial, selected, lead_in)? {
                let mut built = drive.build(&initial, trial.emg.as_ref(), &trial.stances, &name)?;
                problem
                    .add_window(name, trial, window, built.as_mut())
                    .raise::<CalibrationError>()?;
            }
        }
        let names = problem.names();
        let mut calibration = match resumed {
            Some(c) => problem.resume(layout.clone(), c),
            None => problem.calibration(layout.clone(), settings.clone()),
        }
        .raise::<CalibrationError>()?;
        let initial_value = calibration
            .evaluate(&layout.start())
            .raise::<CalibrationError>()?;
        let mut on_progress = |p: &RunProgress| {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            Python::attach(|py| {
                let called = py.check_signals().and_then(|()| match &progress {
                    Some(callback) => callback.call1(py, (progress_dict(py, p)?,)).map(|_| ()),
                    None => Ok(()),
                });
                if let Err(e) = called {
                    raised = Some(e);
                    stop.store(true, Ordering::Relaxed);
                }
            });
        };
        let mut on_checkpoint = |c: &Checkpoint| {
            if let Some(path) = &checkpoint {
                let written = serde_json::to_string(c)
                    .map_err(|e| PyErr::new::<CalibrationError, _>(e.to_string()))
                    .and_then(|text| {
                        impulso_io::atomic_write(path, text.as_bytes()).raise::<FileError>()
                    });
                if let Err(e) = written {
                    save_error.get_or_insert(e);
                    stop.store(true, Ordering::Relaxed);
                }
            }
            saved = Some(c.clone());
        };
        let mut control = RunControl::new()
            .with_stop(&stop)
            .with_progress(&mut on_progress)
            .with_checkpoint(
                &mut on_checkpoint,
                Duration::from_secs_f64(checkpoint_every),
            );
        let outcome = calibration.run(&mut control).raise::<CalibrationError>()?;
        let calibrated = layout
            .calibrated_subject(&outcome.best, &initial)
            .raise::<CalibrationError>()?;
        Ok((outcome, calibrated, names, initial_value))
    });
    let (outcome, calibrated, names, initial_value) = run?;
    let checkpoint_text = saved
        .map(|c| serde_json::to_string(&c))
        .transpose()
        .map_err(|e| PyErr::new::<CalibrationError, _>(e.to_string()))?
        .unwrap_or_default();
    let result = CalibrationResult {
        subject: Py::new(py, Subject { inner: calibrated })?,
        initial_value,
        best_value: outcome.best_value,
        status: format!("{:?}", outcome.status),
        evaluations: outcome.evaluations,
        trials: names,
        checkpoint: checkpoint_text,
    };
    if let Some(e) = save_error {
        return Err(e);
    }
    match raised {
        None => Ok(result),
        Some(e) => {
            // The run stopped cleanly: the exception carries what it found.
            let e = if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                PyKeyboardInterrupt::new_err(
                    "calibration stopped cleanly: the best subject so far and the last \
                     checkpoint are in this exception's `result`",
                )
            } else {
                e
            };
            e.value(py).setattr("result", Py::new(py, result)?)?;
            Err(e)
        }
    }
}
