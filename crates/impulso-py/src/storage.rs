//! OpenSim storage files (`.sto`, `.mot`) to and from numpy: `read_storage`, `write_storage`.

use std::path::PathBuf;

use impulso_core::{TimeSeries, Unit};
use impulso_io::storage::{Header, HeaderStyle, Storage as RustStorage, WriteOptions};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::IntoPyDict;

use crate::arrays::{self, Input};
use crate::errors::{FileError, Raise};

/// A storage file's contents: `time` (n,), `data` (n, columns) row per sample, the column
/// `names` and `units`, the header's `name`, `in_degrees` flag and other lines (`header`).
#[pyclass(frozen, module = "impulso")]
pub(crate) struct Storage {
    /// The first header line (e.g. "Coordinates").
    #[pyo3(get)]
    name: String,
    /// Time, s, strictly increasing.
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    /// One row per sample, one column per name.
    #[pyo3(get)]
    data: Py<PyArray2<f64>>,
    /// The column labels (time excluded).
    #[pyo3(get)]
    names: Vec<String>,
    /// Each column's unit: "radian", "degree", "metre", … or "unknown".
    #[pyo3(get)]
    units: Vec<String>,
    /// What the file's `inDegrees` said (the angles in `data` are radians unless read with
    /// `radians=False`).
    #[pyo3(get)]
    in_degrees: bool,
    /// The header's other lines, verbatim.
    #[pyo3(get)]
    header: Vec<String>,
    /// The same data, for the bindings that take a storage.
    series: TimeSeries,
}

impl Storage {
    /// The storage of `series` (its arrays copied out once).
    pub(crate) fn from_series(
        py: Python<'_>,
        name: String,
        series: TimeSeries,
        in_degrees: bool,
        header: Vec<String>,
    ) -> PyResult<Self> {
        let (time, data) = series_arrays(py, &series)?;
        // Read-only: the arrays and `series` stay the same data.
        let write = [("write", false)].into_py_dict(py)?;
        time.call_method("setflags", (), Some(&write))?;
        data.call_method("setflags", (), Some(&write))?;
        Ok(Storage {
            name,
            time: time.unbind(),
            data: data.unbind(),
            names: series.names().to_vec(),
            units: series
                .units()
                .iter()
                .map(|u| unit_name(*u).to_string())
                .collect(),
            in_degrees,
            header,
            series,
        })
    }

    /// The data as a time series.
    pub(crate) fn series(&self) -> &TimeSeries {
        &self.series
    }
}

#[pymethods]
impl Storage {
    /// A storage from arrays: `time` (n,), `data` (n, len(names)); angles in radians.
    #[new]
    #[pyo3(signature = (time, data, names, *, name = String::new()))]
    fn new(
        py: Python<'_>,
        time: &Bound<'_, PyAny>,
        data: &Bound<'_, PyAny>,
        names: Vec<String>,
        name: String,
    ) -> PyResult<Self> {
        Storage::from_series(py, name, series_from(time, data, names)?, false, Vec::new())
    }

    /// A storage as pickled (`__reduce__`).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _restore(
        py: Python<'_>,
        time: &Bound<'_, PyAny>,
        data: &Bound<'_, PyAny>,
        names: Vec<String>,
        name: String,
        in_degrees: bool,
        header: Vec<String>,
        units: Vec<String>,
    ) -> PyResult<Self> {
        let mut series = series_from(time, data, names)?;
        for (i, unit) in units.iter().enumerate().take(series.names().len()) {
            if let Some(u) = UNITS.iter().find(|u| unit_name(**u) == unit) {
                series.set_unit(i, *u);
            }
        }
        Storage::from_series(py, name, series, in_degrees, header)
    }

    /// Pickles as its arrays, names and header.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (
            Py<PyArray1<f64>>,
            Py<PyArray2<f64>>,
            Vec<String>,
            String,
            bool,
            Vec<String>,
            Vec<String>,
        ),
    )> {
        let py = slf.py();
        let s = slf.get();
        Ok((
            slf.get_type().getattr("_restore")?,
            (
                s.time.clone_ref(py),
                s.data.clone_ref(py),
                s.names.clone(),
                s.name.clone(),
                s.in_degrees,
                s.header.clone(),
                s.units.clone(),
            ),
        ))
    }

    /// The column named `name`, (n,).
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.series
            .column(name)
            .map(|c| arrays::vector_from(py, c))
            .map_err(|e| pyo3::exceptions::PyKeyError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Storage(name={:?}, {} columns, in_degrees={})",
            self.name,
            self.names.len(),
            self.in_degrees
        )
    }
}

/// Every unit, for reading a name back.
const UNITS: [Unit; 9] = [
    Unit::Unknown,
    Unit::Dimensionless,
    Unit::Radian,
    Unit::Degree,
    Unit::Metre,
    Unit::MetrePerSecond,
    Unit::Newton,
    Unit::NewtonMetre,
    Unit::Volt,
];

/// The lowercase name of a unit.
pub(crate) fn unit_name(unit: Unit) -> &'static str {
    match unit {
        Unit::Unknown => "unknown",
        Unit::Dimensionless => "dimensionless",
        Unit::Radian => "radian",
        Unit::Degree => "degree",
        Unit::Metre => "metre",
        Unit::MetrePerSecond => "metre_per_second",
        Unit::Newton => "newton",
        Unit::NewtonMetre => "newton_metre",
        Unit::Volt => "volt",
    }
}

/// A series' time (n,) and data (n, columns).
pub(crate) type SeriesArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A series as (time, data) arrays.
pub(crate) fn series_arrays<'py>(
    py: Python<'py>,
    series: &TimeSeries,
) -> PyResult<SeriesArrays<'py>> {
    Ok((
        arrays::vector_from(py, series.time()),
        arrays::from_columns(py, series.len(), series.columns())?,
    ))
}

/// A series from numpy: `time` (n,) and `data` (n, len(names)).
pub(crate) fn series_from(
    time: &Bound<'_, PyAny>,
    data: &Bound<'_, PyAny>,
    names: Vec<String>,
) -> PyResult<TimeSeries> {
    let time = Input::new(time, "time")?;
    time.expect_ndim(&[1], "(n,)")?;
    let data = Input::new(data, "data")?;
    let n = time.shape()[0];
    let expected = format!(
        "({n}, {}) (one row per time, one column per name)",
        names.len()
    );
    if data.shape() != [n, names.len()] {
        return Err(data.shape_error(&expected));
    }
    let values = data.values()?;
    let columns = (0..names.len())
        .map(|j| {
            values
                .iter()
                .skip(j)
                .step_by(names.len().max(1))
                .copied()
                .collect()
        })
        .collect();
    TimeSeries::new(time.values()?.into_owned(), names, columns).raise::<PyValueError>()
}

/// Reads a `.sto`/`.mot` file (also CSV with time first). With `radians=True` (the default)
/// the columns a `inDegrees=yes` header marks as degrees are converted to radians.
#[pyfunction]
#[pyo3(signature = (path, *, radians = true))]
pub(crate) fn read_storage(py: Python<'_>, path: PathBuf, radians: bool) -> PyResult<Storage> {
    let storage = py
        .detach(|| {
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
            {
                impulso_io::read_series(&path).map(|s| RustStorage::new("", s))
            } else {
                impulso_io::read_storage(&path)
            }
        })
        .raise::<FileError>()?;
    let in_degrees = storage.in_degrees();
    let series = if radians {
        storage.series_in_radians()
    } else {
        storage.series
    };
    Storage::from_series(
        py,
        storage.header.name,
        series,
        in_degrees,
        storage.header.extra,
    )
}

/// Writes `time` (n,) and `data` (n, len(names)) as an OpenSim version-1 storage, atomically,
/// numbers written so that they read back exactly. `in_degrees` only sets the header flag: the
/// numbers are written as given.
#[pyfunction]
#[pyo3(signature = (path, time, data, names, *, name = String::new(), in_degrees = false, header = Vec::new()))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_storage(
    py: Python<'_>,
    path: PathBuf,
    time: &Bound<'_, PyAny>,
    data: &Bound<'_, PyAny>,
    names: Vec<String>,
    name: String,
    in_degrees: bool,
    header: Vec<String>,
) -> PyResult<()> {
    let series = series_from(time, data, names)?;
    let storage = RustStorage {
        header: Header {
            name,
            version: Some("1".into()),
            in_degrees: Some(in_degrees),
            extra: header,
            style: HeaderStyle::Version1,
        },
        series,
    };
    py.detach(|| impulso_io::write_storage(&path, &storage, &WriteOptions::default()))
        .raise::<FileError>()
}
