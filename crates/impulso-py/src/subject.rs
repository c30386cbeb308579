//! Subjects (`impulso-model`'s `Subject`, the JSON of `impulso subject`): from an `.osim`,
//! from a CEINMS subject XML, loaded and saved.

use std::path::PathBuf;

use impulso_kinematics::{MtuKinematics, NamedSpline, parse_ceinms_rt};
use impulso_model::{CurveChoice, OsimSubjectOptions, Subject as RustSubject, TendonModel};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{CeinmsError, FileError, ModelError, Raise};
use crate::nmf::choice;

/// A subject: DOFs, MTUs with their parameters, strength groups, delay, tendon model, force
/// curves and MTU kinematics (B-splines). Pickles as its JSON.
#[pyclass(frozen, module = "impulso")]
#[derive(Clone)]
pub(crate) struct Subject {
    pub(crate) inner: RustSubject,
}

/// The tendon model by name.
pub(crate) fn tendon(name: &str) -> PyResult<TendonModel> {
    choice(
        "tendon",
        name,
        &[
            ("rigid", TendonModel::Rigid),
            ("elastic", TendonModel::ElasticEquilibrium),
        ],
    )
}

#[pymethods]
impl Subject {
    /// A subject from an OpenSim model, its MTU kinematics fitted from the exact paths
    /// (`impulso subject new`): gait2392's 6 DOFs and 34 MTUs when the model has them, else
    /// `dofs`/`muscles`; `curves` "model" (the muscle class's own), "ceinms", "thelen2003" or
    /// "millard2012".
    #[staticmethod]
    #[pyo3(signature = (path, *, name = None, dofs = None, muscles = None, curves = "model", tendon = "elastic", delay = 0.01))]
    #[allow(clippy::too_many_arguments)]
    fn from_osim(
        py: Python<'_>,
        path: PathBuf,
        name: Option<String>,
        dofs: Option<Vec<String>>,
        muscles: Option<Vec<String>>,
        curves: &str,
        tendon: &str,
        delay: f64,
    ) -> PyResult<Self> {
        let options = OsimSubjectOptions {
            name,
            dofs: dofs.unwrap_or_default(),
            muscles: muscles.unwrap_or_default(),
            curves: choice(
                "curves",
                curves,
                &[
                    ("model", CurveChoice::Model),
                    ("ceinms", CurveChoice::Ceinms),
                    ("thelen2003", CurveChoice::Thelen2003),
                    ("millard2012", CurveChoice::Millard2012),
                ],
            )?,
            tendon: self::tendon(tendon)?,
            electromechanical_delay: delay,
            ..OsimSubjectOptions::default()
        };
        let model = py.detach(|| crate::geometry::read_osim(&path))?;
        let (inner, _notes) = py
            .detach(|| impulso_model::subject_from_osim(&model, &options, &|_, _| {}))
            .raise_at::<ModelError>(&path)?;
        Ok(Subject { inner })
    }

    /// A subject from a CEINMS (or CEINMS-RT) subject XML (`impulso subject from-ceinms`);
    /// `kinematics` a kinematics JSON file or the CEINMS-RT `*.bin` coefficient files (e.g.
    /// `sorted(Path("SplineCoeff").glob("*.bin"))`), else none (give the geometry per trial).
    #[staticmethod]
    #[pyo3(signature = (path, *, kinematics = None, tendon = "elastic", delay = None))]
    fn from_ceinms(
        py: Python<'_>,
        path: PathBuf,
        kinematics: Option<Vec<PathBuf>>,
        tendon: &str,
        delay: Option<f64>,
    ) -> PyResult<Self> {
        let tendon = self::tendon(tendon)?;
        let ceinms = py
            .detach(|| impulso_ceinms::read_subject(&path))
            .raise::<FileError>()?;
        let mut inner = impulso_ceinms::to_model_subject(&ceinms, tendon)
            .raise_at::<CeinmsError>(&path)?
            .subject;
        if let Some(delay) = delay {
            inner.electromechanical_delay = delay;
        }
        if let Some(files) = kinematics {
            inner.kinematics = Some(py.detach(|| read_kinematics(&files))?);
        }
        inner.validate().raise::<ModelError>()?;
        Ok(Subject { inner })
    }

    /// From the JSON text of a subject file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Subject {
            inner: RustSubject::from_json(text).raise::<ModelError>()?,
        })
    }

    /// Reads a subject file (JSON).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = py
            .detach(|| impulso_io::read_text(&path))
            .raise::<FileError>()?;
        let inner = RustSubject::from_json(&text).raise_at::<ModelError>(&path)?;
        Ok(Subject { inner })
    }

    /// The JSON text.
    fn to_json(&self) -> PyResult<String> {
        self.inner.to_json().raise::<ModelError>()
    }

    /// Writes the subject file atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let text = self.to_json()?;
        py.detach(|| impulso_io::atomic_write(&path, text.as_bytes()))
            .raise::<FileError>()
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The DOFs whose moments are computed.
    #[getter]
    fn dofs(&self) -> Vec<String> {
        self.inner.dofs.clone()
    }

    /// The MTU names, in output order.
    #[getter]
    fn mtus(&self) -> Vec<String> {
        self.inner.mtus.iter().map(|m| m.name.clone()).collect()
    }

    /// "rigid" or "elastic".
    #[getter]
    fn tendon(&self) -> &'static str {
        match self.inner.tendon {
            TendonModel::Rigid => "rigid",
            TendonModel::ElasticEquilibrium => "elastic",
        }
    }

    /// A copy with another tendon model ("rigid" or "elastic").
    fn with_tendon(&self, tendon: &str) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        inner.tendon = self::tendon(tendon)?;
        Ok(Subject { inner })
    }

    /// The electromechanical delay, s.
    #[getter]
    fn electromechanical_delay(&self) -> f64 {
        self.inner.electromechanical_delay
    }

    /// True when the subject has MTU kinematics (B-splines).
    #[getter]
    fn has_kinematics(&self) -> bool {
        self.inner.kinematics.is_some()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let text = slf.get().to_json()?;
        Ok((slf.get_type().getattr("from_json")?, (text,)))
    }

    fn __eq__(&self, other: &Self) -> PyResult<bool> {
        Ok(self.to_json()? == other.to_json()?)
    }

    fn __repr__(&self) -> String {
        format!(
            "Subject({:?}, {} MTUs, {} DOFs, {} tendon)",
            self.inner.name,
            self.inner.mtus.len(),
            self.inner.dofs.len(),
            self.tendon()
        )
    }
}

/// MTU kinematics from one JSON file or from CEINMS-RT coefficient files.
fn read_kinematics(files: &[PathBuf]) -> PyResult<MtuKinematics> {
    if let [one] = files
        && one.extension().is_some_and(|e| e == "json")
    {
        let text = impulso_io::read_text(one).raise::<FileError>()?;
        return MtuKinematics::from_json(&text).raise_at::<FileError>(one);
    }
    if files.is_empty() {
        return Err(PyValueError::new_err("kinematics: no file given"));
    }
    let mut splines: Vec<NamedSpline> = Vec::new();
    for file in files {
        let text = impulso_io::read_text(file).raise::<FileError>()?;
        let parsed =
            parse_ceinms_rt(&text, &file.display().to_string()).raise_at::<FileError>(file)?;
        splines.extend(parsed.splines);
    }
    let source = format!("CEINMS-RT coefficients ({} files)", files.len());
    MtuKinematics::from_named(splines, source).raise::<ModelError>()
}
