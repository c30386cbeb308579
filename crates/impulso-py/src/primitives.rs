//! Excitation primitives (`impulso-primitives`): the Gaussian fit of averaged factors, the
//! evaluation of a set over a stance, and the XP→MTU mapping, all JSON as the CLI writes them.

use std::path::PathBuf;

use impulso_primitives::{FitParams, MtuMapping, Primitive, PrimitiveSet, StancePhase, fit_factor};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{self, Input};
use crate::errors::{FileError, Raise, SignalError};

/// A set of excitation primitives g(t) = h·exp(−(t − b)²/(2c²)) − s (t in % of stance),
/// evaluated clamped to [0, 1]; the `primitives.json` of `impulso primitives`.
#[pyclass(frozen, module = "impulso")]
#[derive(Clone)]
pub(crate) struct Primitives {
    pub(crate) set: PrimitiveSet,
}

#[pymethods]
impl Primitives {
    /// From JSON text (`primitives.json`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let set = serde_json::from_str(text).raise::<SignalError>()?;
        Ok(Primitives { set })
    }

    /// Reads a `primitives.json`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = impulso_io::read_text(&path).raise::<FileError>()?;
        let set = serde_json::from_str(&text)
            .map_err(|e| PyErr::new::<FileError, _>(format!("{}: {e}", path.display())))?;
        Ok(Primitives { set })
    }

    /// The JSON text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.set).raise::<SignalError>()
    }

    /// Writes the JSON atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        let text = self.to_json()?;
        impulso_io::atomic_write(&path, text.as_bytes()).raise::<FileError>()
    }

    /// The primitives' names, in order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.set
            .primitives()
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }

    /// Each primitive's parameters and fit quality: name, labels, h, b, c, s, r2, nrmsd,
    /// single_impulse.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.set
            .primitives()
            .iter()
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("name", &p.name)?;
                d.set_item("labels", &p.labels)?;
                d.set_item("h", p.h)?;
                d.set_item("b", p.b)?;
                d.set_item("c", p.c)?;
                d.set_item("s", p.s)?;
                d.set_item("r2", p.r2)?;
                d.set_item("nrmsd", p.nrmsd)?;
                d.set_item("single_impulse", p.not_single_impulse.is_none())?;
                Ok(d)
            })
            .collect()
    }

    /// The excitations at `percent` of stance (points,) → (points, primitives), in [0, 1].
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        percent: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let input = Input::new(percent, "percent")?;
        input.expect_ndim(&[1], "(points,)")?;
        let values = input.values()?;
        let k = self.set.len();
        let mut out = vec![0.0; values.len() * k];
        for (row, &p) in out.chunks_mut(k).zip(values.iter()) {
            let phase = StancePhase::from_percent(p).raise::<PyValueError>()?;
            self.set.evaluate(phase, row);
        }
        arrays::matrix(py, values.len(), k, out)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let text = slf.get().to_json()?;
        Ok((slf.get_type().getattr("from_json")?, (text,)))
    }

    fn __repr__(&self) -> String {
        format!("Primitives({})", self.set.names_and_labels())
    }
}

/// Fits the paper's Gaussian (Eq. 1) to each averaged factor, by simulated annealing and a
/// Nelder–Mead polish (`impulso primitives`). `factors` is (k, points) over `percent` of
/// stance (default: `points` evenly from 0 to 100). A factor one Gaussian does not describe
/// (R² < 0.7 or NRMSD > 0.3) is also fitted with two, used when `two_impulses`.
#[pyfunction]
#[pyo3(signature = (factors, percent = None, *, names = None, seed = None, two_impulses = false))]
pub(crate) fn fit_primitives(
    py: Python<'_>,
    factors: &Bound<'_, PyAny>,
    percent: Option<&Bound<'_, PyAny>>,
    names: Option<Vec<String>>,
    seed: Option<u64>,
    two_impulses: bool,
) -> PyResult<Primitives> {
    let input = Input::new(factors, "factors")?;
    input.expect_ndim(&[2], "(factors, points)")?;
    let (k, n) = (input.shape()[0], input.shape()[1]);
    let percent: Vec<f64> = match percent {
        Some(p) => {
            let p = Input::new(p, "percent")?;
            if p.shape() != [n] {
                return Err(p.shape_error(&format!("({n},) (one per column of factors)")));
            }
            p.values()?.into_owned()
        }
        None => (0..n)
            .map(|i| 100.0 * i as f64 / (n.max(2) - 1) as f64)
            .collect(),
    };
    let names = names.unwrap_or_else(|| (1..=k).map(|i| format!("factor{i}")).collect());
    if names.len() != k {
        return Err(PyValueError::new_err(format!(
            "names: expected {k} names (one per factor), got {}",
            names.len()
        )));
    }
    let mut params = FitParams::default();
    if let Some(seed) = seed {
        params.seed = seed;
    }
    let settings = params.check().raise::<SignalError>()?;
    let values = input.values()?;
    let set = py
        .detach(|| {
            let primitives = names
                .iter()
                .zip(values.chunks(n.max(1)))
                .map(|(name, curve)| {
                    fit_factor(name, &percent, curve, &settings)
                        .map(|fit| Primitive::from_fit(&fit, None, &percent, two_impulses))
                })
                .collect::<Result<Vec<_>, _>>()?;
            PrimitiveSet::new(primitives)
        })
        .raise::<SignalError>()?;
    Ok(Primitives { set })
}

/// The XP→MTU mapping: Table 1 of the paper (default), or a mapping's JSON text or file.
pub(crate) fn mapping(given: Option<&Bound<'_, PyAny>>) -> PyResult<MtuMapping> {
    let Some(given) = given else {
        return Ok(MtuMapping::sartori2013());
    };
    let text = crate::args::json(given, "mapping")?;
    serde_json::from_str(&text).raise::<SignalError>()
}
