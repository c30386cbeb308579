//! Arguments that take several forms: a storage or a path to one, JSON as a dict, text or a
//! file.

use std::path::PathBuf;

use impulso_core::TimeSeries;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use crate::errors::{FileError, Raise};
use crate::storage::Storage;

/// A time series from a `Storage` (as it holds it; degrees converted to radians) or from a
/// `.sto`/`.mot`/`.csv` path (degrees converted as `inDegrees` says).
pub(crate) fn series(object: &Bound<'_, PyAny>, name: &str) -> PyResult<TimeSeries> {
    if let Ok(storage) = object.cast::<Storage>() {
        return Ok(storage.get().series().to_radians());
    }
    let Ok(path) = object.extract::<PathBuf>() else {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an impulso.Storage or a path to a .sto/.mot/.csv file, got {}",
            object.get_type().name()?
        )));
    };
    object
        .py()
        .detach(|| {
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
            {
                impulso_io::read_series(&path)
            } else {
                impulso_io::read_storage(&path).map(|s| s.series_in_radians())
            }
        })
        .raise::<FileError>()
}

/// JSON text from a dict or list (serialised by Python's `json`), a `str` of JSON text
/// (starting with `{` or `[`), or a path to a JSON file.
pub(crate) fn json(object: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    let py = object.py();
    if object.is_instance_of::<PyDict>() || object.is_instance_of::<PyList>() {
        return py
            .import("json")?
            .call_method1("dumps", (object,))?
            .extract();
    }
    if let Ok(text) = object.cast::<PyString>() {
        let text = text.to_cow()?;
        if text.trim_start().starts_with(['{', '[']) {
            return Ok(text.into_owned());
        }
    }
    let Ok(path) = object.extract::<PathBuf>() else {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a dict, JSON text or a path to a JSON file, got {}",
            object.get_type().name()?
        )));
    };
    impulso_io::read_text(&path).raise::<FileError>()
}
