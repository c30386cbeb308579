//! MTU lengths and moment arms from an OpenSim `.osim` model along a motion, without
//! OpenSim (`impulso-osim`; `impulso mtu`).

use std::path::PathBuf;

use impulso_osim::Model as OsimModel;
use impulso_osim::motion::Motion;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::arrays;
use crate::errors::{FileError, ModelError, Raise};

/// Lengths (frames, muscles) and moment arms (frames, muscles, coordinates), m, of the
/// `muscles` about the `coordinates` at each `time`; moment arm r = −∂l/∂q.
#[pyclass(frozen, get_all, module = "impulso")]
pub(crate) struct MtuGeometry {
    /// Time of each frame, s.
    time: Py<PyArray1<f64>>,
    /// MTU lengths, m, (frames, muscles).
    lengths: Py<PyArray2<f64>>,
    /// Moment arms, m, (frames, muscles, coordinates).
    moment_arms: Py<PyArray3<f64>>,
    /// The muscles, in column order.
    muscles: Vec<String>,
    /// The coordinates of the moment arms.
    coordinates: Vec<String>,
    /// What the reader noted about the model and the motion (coordinates held, clamped, …).
    notes: Vec<String>,
}

/// Reads an `.osim` model.
pub(crate) fn read_osim(path: &std::path::Path) -> PyResult<OsimModel> {
    OsimModel::from_file(path).raise::<FileError>()
}

/// MTU lengths and moment arms of an `.osim` model along `motion` (an `impulso.Storage` or a
/// `.mot`/`.sto` path; coordinates by name, the others at their defaults), exactly as OpenSim
/// 4.6 computes them (paths, wrapping, couplers). `muscles` default to every muscle, `about`
/// to every coordinate they span.
#[pyfunction]
#[pyo3(signature = (model, motion, *, muscles = None, about = None))]
pub(crate) fn mtu_geometry(
    py: Python<'_>,
    model: PathBuf,
    motion: &Bound<'_, PyAny>,
    muscles: Option<Vec<String>>,
    about: Option<Vec<String>>,
) -> PyResult<MtuGeometry> {
    let series = crate::args::series(motion, "motion")?;
    let osim = py.detach(|| read_osim(&model))?;
    let context = |e: impulso_osim::OsimError| format!("{}: {e}", model.display());
    let muscles: Vec<String> = match muscles {
        Some(m) => m,
        None => osim.muscle_names().into_iter().map(String::from).collect(),
    };
    let about = match about {
        Some(a) => a,
        None => {
            let mut spanned = vec![false; osim.coordinates().len()];
            for m in &muscles {
                let cs = osim
                    .spanned_coordinates(m)
                    .map_err(|e| PyErr::new::<ModelError, _>(context(e)))?;
                cs.into_iter().for_each(|c| spanned[c] = true);
            }
            osim.coordinates()
                .iter()
                .zip(&spanned)
                .filter(|(_, s)| **s)
                .map(|(c, _)| c.name.clone())
                .collect()
        }
    };
    let computed = py.detach(|| {
        let mut evaluator = osim.evaluator(&muscles, &about).map_err(context)?;
        let motion = Motion::from_series(&osim, &series, false).map_err(context)?;
        let mut notes: Vec<String> = osim.notes().to_vec();
        if !motion.defaulted.is_empty() {
            notes.push(format!(
                "held at their default values (no column): {}",
                motion.defaulted.join(", ")
            ));
        }
        evaluator
            .evaluate_motion(&motion, |_| {})
            .map(|s| (s, notes))
            .map_err(context)
    });
    let (series, notes) = computed.map_err(PyErr::new::<ModelError, _>)?;
    let (frames, m, c) = (
        series.time.len(),
        series.muscles.len(),
        series.coordinates.len(),
    );
    let arms = Array3::from_shape_fn((frames, m, c), |(i, j, k)| series.moment_arms[k][j][i]);
    Ok(MtuGeometry {
        time: arrays::vector(py, series.time).unbind(),
        lengths: arrays::from_columns(py, frames, &series.lengths)?.unbind(),
        moment_arms: arms.into_pyarray(py).unbind(),
        muscles: series.muscles,
        coordinates: series.coordinates,
        notes,
    })
}
