//! Recorded trials: joint angles, inverse-dynamics moments, EMG envelopes, ground reactions
//! and the stances found in them (`impulso_core::Trial`).

use std::path::PathBuf;

use impulso_core::{StanceDetector, Trial as RustTrial};
use impulso_io::TrialFiles;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::errors::{FileError, Raise};
use crate::storage::Storage;

/// A recorded trial: `angles` (radians), optional `moments` (N·m), `emg` (envelopes) and
/// `grf`, and the `stances` as (foot strike, foot off) pairs, s.
#[pyclass(frozen, module = "impulso")]
pub(crate) struct Trial {
    pub(crate) inner: RustTrial,
}

fn storage(
    py: Python<'_>,
    name: &str,
    series: &Option<impulso_core::TimeSeries>,
) -> PyResult<Option<Storage>> {
    series
        .as_ref()
        .map(|s| Storage::from_series(py, name.into(), s.clone(), false, Vec::new()))
        .transpose()
}

#[pymethods]
impl Trial {
    /// A trial from storages; the stances are given, or found in `grf`'s `vertical_force`
    /// column (threshold 20 N, as `impulso stances`).
    #[new]
    #[pyo3(signature = (name, angles, *, moments = None, emg = None, grf = None, stances = None, vertical_force = "ground_force_vy"))]
    fn new(
        name: String,
        angles: PyRef<'_, Storage>,
        moments: Option<PyRef<'_, Storage>>,
        emg: Option<PyRef<'_, Storage>>,
        grf: Option<PyRef<'_, Storage>>,
        stances: Option<Vec<(f64, f64)>>,
        vertical_force: &str,
    ) -> PyResult<Self> {
        let mut trial = RustTrial::new(name, angles.series().clone());
        trial.moments = moments.map(|m| m.series().clone());
        trial.emg = emg.map(|m| m.series().clone());
        trial.ground_reaction = grf.map(|m| m.series().clone());
        match stances {
            Some(list) => {
                for (i, &(start, end)) in list.iter().enumerate() {
                    if !(start.is_finite() && end.is_finite() && start < end) {
                        return Err(PyValueError::new_err(format!(
                            "stances[{i}]: ({start}, {end}) is not a (foot strike, foot off) pair with strike < off"
                        )));
                    }
                }
                trial.stances = list
                    .into_iter()
                    .map(|(start, end)| impulso_core::Stance { start, end })
                    .collect();
            }
            None if trial.ground_reaction.is_some() => {
                trial
                    .detect_stances(vertical_force, &StanceDetector::default())
                    .raise::<PyValueError>()?;
            }
            None => {}
        }
        trial.check().raise::<PyValueError>()?;
        Ok(Trial { inner: trial })
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Joint angles, radians.
    #[getter]
    fn angles(&self, py: Python<'_>) -> PyResult<Storage> {
        Storage::from_series(
            py,
            "angles".into(),
            self.inner.angles.clone(),
            false,
            Vec::new(),
        )
    }

    /// Inverse-dynamics moments, N·m, or None.
    #[getter]
    fn moments(&self, py: Python<'_>) -> PyResult<Option<Storage>> {
        storage(py, "moments", &self.inner.moments)
    }

    /// EMG envelopes, or None.
    #[getter]
    fn emg(&self, py: Python<'_>) -> PyResult<Option<Storage>> {
        storage(py, "emg", &self.inner.emg)
    }

    /// Ground reactions, or None.
    #[getter]
    fn grf(&self, py: Python<'_>) -> PyResult<Option<Storage>> {
        storage(py, "grf", &self.inner.ground_reaction)
    }

    /// The stances, (foot strike, foot off) in s.
    #[getter]
    fn stances(&self) -> Vec<(f64, f64)> {
        self.inner
            .stances
            .iter()
            .map(|s| (s.start, s.end))
            .collect()
    }

    /// Pickles as its storages and stances.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let t = slf.get();
        let args = PyTuple::new(
            py,
            [
                t.inner.name.clone().into_pyobject(py)?.into_any(),
                Bound::new(py, t.angles(py)?)?.into_any(),
                t.moments(py)?.into_pyobject(py)?.into_any(),
                t.emg(py)?.into_pyobject(py)?.into_any(),
                t.grf(py)?.into_pyobject(py)?.into_any(),
                t.stances().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((slf.get_type().getattr("_restore")?, args))
    }

    /// A trial as pickled (`__reduce__`): the stances as they were.
    #[staticmethod]
    fn _restore(
        name: String,
        angles: PyRef<'_, Storage>,
        moments: Option<PyRef<'_, Storage>>,
        emg: Option<PyRef<'_, Storage>>,
        grf: Option<PyRef<'_, Storage>>,
        stances: Vec<(f64, f64)>,
    ) -> PyResult<Self> {
        Trial::new(name, angles, moments, emg, grf, Some(stances), "")
    }

    fn __repr__(&self) -> String {
        format!(
            "Trial({:?}, {} frames, {} stances)",
            self.inner.name,
            self.inner.angles.len(),
            self.inner.stances.len()
        )
    }
}

/// Reads a trial folder in the CEINMS-RT layout (`ik.sto`, and when present `id.sto`,
/// `emgFilt.sto` and `XLD.mot`, whose vertical force gives the stances).
#[pyfunction]
#[pyo3(signature = (folder, *, name = None))]
pub(crate) fn load_trial(py: Python<'_>, folder: PathBuf, name: Option<String>) -> PyResult<Trial> {
    let name = name.unwrap_or_else(|| {
        folder
            .file_name()
            .map_or_else(|| "trial".into(), |n| n.to_string_lossy().into_owned())
    });
    let inner = py
        .detach(|| {
            impulso_io::load_trial(
                name,
                &TrialFiles::ceinms_rt(&folder),
                &StanceDetector::default(),
            )
        })
        .raise::<FileError>()?;
    Ok(Trial { inner })
}
