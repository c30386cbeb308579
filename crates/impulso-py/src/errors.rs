//! The exception hierarchy: `impulso.ImpulsoError` and one subclass per kind of failure, each
//! carrying the Rust error's message (file, line, column, MTU, DOF, field) unchanged.

use std::error::Error;

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    impulso,
    ImpulsoError,
    PyException,
    "Every error Impulso raises (other than TypeError/ValueError for arrays and arguments)."
);
create_exception!(
    impulso,
    FileError,
    ImpulsoError,
    "A file could not be read, parsed or written; the message names the file and, for parse errors, the line and column."
);
create_exception!(
    impulso,
    SignalError,
    ImpulsoError,
    "The signal processing, factorisation or primitives fit refused its input or settings."
);
create_exception!(
    impulso,
    ModelError,
    ImpulsoError,
    "A subject or model is invalid, or a run failed; the message names the MTU, DOF and field."
);
create_exception!(
    impulso,
    CalibrationError,
    ImpulsoError,
    "A calibration could not be set up, run or resumed."
);
create_exception!(
    impulso,
    CeinmsError,
    ImpulsoError,
    "A CEINMS setup or one of its files is invalid, or its run failed."
);

/// The message of `error` and of every source it does not already quote, joined by ": ".
pub(crate) fn message(error: &dyn Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let part = cause.to_string();
        if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = cause.source();
    }
    text
}

/// The exception class each library's errors become.
pub(crate) trait Raise<T> {
    /// Turns the error into an exception of class `E`.
    fn raise<E: pyo3::PyTypeInfo>(self) -> PyResult<T>;
    /// The same, the message prefixed with the file it concerns (`path: message`).
    fn raise_at<E: pyo3::PyTypeInfo>(self, path: &std::path::Path) -> PyResult<T>;
}

impl<T, X: Error> Raise<T> for Result<T, X> {
    fn raise<E: pyo3::PyTypeInfo>(self) -> PyResult<T> {
        self.map_err(|e| PyErr::new::<E, _>(message(&e)))
    }

    fn raise_at<E: pyo3::PyTypeInfo>(self, path: &std::path::Path) -> PyResult<T> {
        self.map_err(|e| PyErr::new::<E, _>(format!("{}: {}", path.display(), message(&e))))
    }
}
