//! Python bindings of Impulso.
#![deny(missing_docs)]

use pyo3::prelude::*;

/// The compiled module `impulso._impulso`.
#[pymodule]
fn _impulso(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
