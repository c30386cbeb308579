//! numpy arrays in and out. An input is borrowed read-only and used in place when it is a
//! C-contiguous float64 array; any other layout of float64 is copied once (documented in
//! `docs/python.md`); any other dtype, a wrong number of dimensions or a NaN/infinity is a
//! `TypeError`/`ValueError` naming the argument, what was expected and what was given.

use std::borrow::Cow;

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A float64 array argument, borrowed read-only.
pub(crate) struct Input<'py> {
    name: &'static str,
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> Input<'py> {
    /// Borrows `object` as a float64 array; `name` is the argument's name for the errors.
    pub(crate) fn new(object: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Self> {
        let Ok(untyped) = object.cast::<PyUntypedArray>() else {
            let given = object.get_type().name()?;
            return Err(PyTypeError::new_err(format!(
                "{name}: expected a numpy.ndarray of dtype float64, got {given} \
                 (use numpy.asarray({name}, dtype=float))"
            )));
        };
        let Ok(array) = untyped.cast::<PyArrayDyn<f64>>() else {
            return Err(PyTypeError::new_err(format!(
                "{name}: expected dtype float64, got {} of shape {:?} \
                 (use {name}.astype(float))",
                untyped.dtype(),
                untyped.shape()
            )));
        };
        Ok(Input {
            name,
            array: array.try_readonly().map_err(|e| {
                PyValueError::new_err(format!("{name}: cannot be borrowed read-only: {e}"))
            })?,
        })
    }

    /// The shape.
    pub(crate) fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// Checks the number of dimensions; `expected` describes the shape for the message.
    pub(crate) fn expect_ndim(&self, ndims: &[usize], expected: &str) -> PyResult<()> {
        if ndims.contains(&self.shape().len()) {
            Ok(())
        } else {
            Err(self.shape_error(expected))
        }
    }

    /// A `ValueError` saying the shape should have been `expected`.
    pub(crate) fn shape_error(&self, expected: &str) -> PyErr {
        PyValueError::new_err(format!(
            "{}: expected shape {expected}, got {:?}",
            self.name,
            self.shape()
        ))
    }

    /// The values in row-major (C) order: the array itself when C-contiguous, else a copy.
    /// Refuses NaN and infinities, naming the row and column.
    pub(crate) fn values(&self) -> PyResult<Cow<'_, [f64]>> {
        // `as_slice` also accepts Fortran order: only C order is the row-major we promise.
        let values = match self.array.as_slice() {
            Ok(slice) if self.array.is_c_contiguous() => Cow::Borrowed(slice),
            _ => Cow::Owned(self.array.as_array().iter().copied().collect()),
        };
        if let Some(at) = values.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "{}: {} at {} (only finite values are accepted)",
                self.name,
                values[at],
                self.position(at)
            )));
        }
        Ok(values)
    }

    /// Where flat index `at` lies, in words.
    fn position(&self, at: usize) -> String {
        match self.shape() {
            [_] => format!("index {at}"),
            [_, columns] => format!("row {}, column {}", at / columns, at % columns),
            shape => {
                let mut rest = at;
                let mut index = vec![0; shape.len()];
                for (i, n) in shape.iter().enumerate().rev() {
                    index[i] = rest % n;
                    rest /= n;
                }
                format!("index {index:?}")
            }
        }
    }
}

/// A matrix out, `rows × columns` from row-major values.
pub(crate) fn matrix(
    py: Python<'_>,
    rows: usize,
    columns: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, columns), values)
        .map(|a| a.into_pyarray(py))
        .map_err(internal_shape_error)
}

/// A buffer that does not fill the shape asked of it: a bug of the bindings, not of the input.
pub(crate) fn internal_shape_error(e: numpy::ndarray::ShapeError) -> PyErr {
    PyValueError::new_err(format!("internal shape error: {e}"))
}

/// A matrix out from columns (`columns[j][i]` = row `i`, column `j`), in Fortran order: each
/// column is one contiguous copy of the Rust column (no transposition).
pub(crate) fn from_columns<'py>(
    py: Python<'py>,
    rows: usize,
    columns: &[impl AsRef<[f64]>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    fortran(py, rows, columns.len(), concatenate(rows, columns)?)
}

/// The columns one after the other (column-major), each checked to have `rows` values.
pub(crate) fn concatenate(rows: usize, columns: &[impl AsRef<[f64]>]) -> PyResult<Vec<f64>> {
    let mut values = Vec::with_capacity(rows * columns.len());
    for (j, column) in columns.iter().enumerate() {
        let column = column.as_ref();
        if column.len() != rows {
            return Err(PyValueError::new_err(format!(
                "internal shape error: column {j} has {} rows, expected {rows}",
                column.len()
            )));
        }
        values.extend_from_slice(column);
    }
    Ok(values)
}

/// A `rows × columns` matrix in Fortran order that owns `values` (column-major), no copy.
pub(crate) fn fortran(
    py: Python<'_>,
    rows: usize,
    columns: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    Array2::from_shape_vec((columns, rows), values)
        .map(|a| a.reversed_axes().into_pyarray(py))
        .map_err(internal_shape_error)
}

/// A vector out that owns `values`: the buffer is handed to numpy, not copied (the array's
/// `base` is the object that keeps the Rust allocation; `flags.owndata` is false).
pub(crate) fn vector(py: Python<'_>, values: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    values.into_pyarray(py)
}

/// A vector out, copied from a slice.
pub(crate) fn vector_from<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}
