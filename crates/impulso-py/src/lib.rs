//! Python bindings of Impulso: the module `impulso._impulso`, re-exported by the pure-Python
//! package `impulso` (`python/impulso/`). Each module binds one stage through its public API;
//! arrays cross as numpy arrays (`arrays`), errors as the exceptions of `errors`, and the GIL
//! is released around every computation.
#![deny(missing_docs)]

mod args;
mod arrays;
mod calibrate;
mod ceinms;
mod drives;
mod errors;
mod geometry;
mod model;
mod nmf;
mod primitives;
mod signal;
mod storage;
mod subject;
mod trial;

use pyo3::prelude::*;

/// The compiled module `impulso._impulso`.
#[pymodule]
fn _impulso(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ImpulsoError", py.get_type::<errors::ImpulsoError>())?;
    m.add("FileError", py.get_type::<errors::FileError>())?;
    m.add("SignalError", py.get_type::<errors::SignalError>())?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add(
        "CalibrationError",
        py.get_type::<errors::CalibrationError>(),
    )?;
    m.add("CeinmsError", py.get_type::<errors::CeinmsError>())?;
    m.add_class::<storage::Storage>()?;
    m.add_function(wrap_pyfunction!(storage::read_storage, m)?)?;
    m.add_function(wrap_pyfunction!(storage::write_storage, m)?)?;
    m.add_function(wrap_pyfunction!(signal::envelope, m)?)?;
    m.add_class::<signal::StreamingEnvelope>()?;
    m.add_class::<nmf::Synergies>()?;
    m.add_function(wrap_pyfunction!(nmf::synergies, m)?)?;
    m.add_class::<primitives::Primitives>()?;
    m.add_function(wrap_pyfunction!(primitives::fit_primitives, m)?)?;
    m.add_class::<geometry::MtuGeometry>()?;
    m.add_function(wrap_pyfunction!(geometry::mtu_geometry, m)?)?;
    m.add_class::<subject::Subject>()?;
    m.add_class::<trial::Trial>()?;
    m.add_function(wrap_pyfunction!(trial::load_trial, m)?)?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::RunOutput>()?;
    m.add_class::<calibrate::CalibrationResult>()?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(ceinms::ceinms_run, m)?)?;
    Ok(())
}
