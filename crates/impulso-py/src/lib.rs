//! Python bindings of Impulso: the module `impulso._impulso`, re-exported by the pure-Python
//! package `impulso` (`python/impulso/`, with its stubs `_impulso.pyi`, `ceinms` and `cohort`).
//! Each module binds one stage through its public API: `storage` (files ↔ numpy), `signal`
//! (envelopes), `nmf` (synergies), `primitives`, `geometry` (MTU paths of an `.osim`),
//! `subject`, `trial`, `model` (whole trials and `step`), `calibrate`, `ceinms`. Arrays cross as
//! numpy arrays (`arrays`: C-contiguous float64 inputs borrowed in place, outputs one contiguous
//! copy per column), errors as the exceptions of `errors`, and the GIL is released around every
//! computation. Built by maturin (`python/pyproject.toml`) into one abi3 wheel; `docs/python.md`
//! is the user's guide.
//!
//! ## Example (Python)
//!
//! ```python
//! import impulso
//! subject = impulso.Subject.from_osim("fixtures/models/gait2392_thelen2003muscle.osim", curves="ceinms")
//! trial = impulso.load_trial("fixtures/ceinmsrt-lowerlimb/walk45")
//! out = impulso.Model(subject).run(trial, emg_mapping="fixtures/ceinmsrt-lowerlimb/emg_mapping.json")
//! print(out.moments.shape, out.dof_names)        # (5904, 6), the six right-leg DOFs
//! ```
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
