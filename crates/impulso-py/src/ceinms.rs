//! CEINMS 0.9 setups run with Impulso (`impulso-ceinms`, as `impulso ceinms run`).

use std::path::PathBuf;

use impulso_ceinms::{
    CeinmsModel, CeinmsTrial, read_excitation_generator, read_execution, read_input_data,
    read_run_setup, read_subject,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{CeinmsError, FileError, Raise};
use crate::storage::Storage;

/// Runs a CEINMS 0.9 execution setup (`ceinmsSetup.xml`: subject, input data, excitation
/// generator, execution) open loop and returns CEINMS's outputs as a dict of `Storage` by file
/// stem ("Activations", "FiberLenghts" (CEINMS's spelling), "NormFiberLengths",
/// "FiberVelocities", "NormFiberVelocities", "PennationAngles", "MuscleForces", "Torques").
/// With `output`, also writes them there as CEINMS does (the folder is created). The GIL is
/// released during the run.
#[pyfunction]
#[pyo3(signature = (setup, *, output = None))]
pub(crate) fn ceinms_run<'py>(
    py: Python<'py>,
    setup: PathBuf,
    output: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let run = py.detach(|| -> PyResult<_> {
        let s = read_run_setup(&setup).raise::<CeinmsError>()?;
        let subject = read_subject(&s.subject).raise::<CeinmsError>()?;
        let generator =
            read_excitation_generator(&s.excitation_generator).raise::<CeinmsError>()?;
        let execution = read_execution(&s.execution).raise::<CeinmsError>()?;
        let input = read_input_data(&s.input_data).raise::<CeinmsError>()?;
        let trial = CeinmsTrial::load(&input, &subject, &generator).raise::<CeinmsError>()?;
        let model = CeinmsModel::new(&subject, &execution).raise::<CeinmsError>()?;
        let prepared = model.prepare(&trial).raise::<CeinmsError>()?;
        let run = model.run(&prepared).raise::<CeinmsError>()?;
        if let Some(dir) = &output {
            std::fs::create_dir_all(dir)
                .map_err(|e| PyErr::new::<FileError, _>(format!("{}: {e}", dir.display())))?;
            run.write(dir).raise::<FileError>()?;
        }
        Ok(run)
    })?;
    let out = PyDict::new(py);
    for file in run.output_files() {
        if let Some(series) = run.output(file) {
            let stem = file.file_stem();
            out.set_item(
                stem,
                Storage::from_series(py, stem.into(), series, false, Vec::new())?,
            )?;
        }
    }
    Ok(out)
}
