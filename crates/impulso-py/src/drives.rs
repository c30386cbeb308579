//! The excitation drive of a run or a calibration window: EMG envelopes through a channel
//! mapping, or excitation primitives stretched to each stance through an XP→MTU mapping.

use impulso_core::{Stance, TimeSeries};
use impulso_model::{EmgDrive, EmgMapping, ExcitationDrive, OutsideStance, Subject, XpStanceDrive};
use impulso_primitives::{MtuMapping, PrimitiveSet};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{ModelError, Raise};
use crate::nmf::choice;

/// What drives the MTUs.
#[derive(Clone)]
pub(crate) enum Drive {
    /// EMG envelopes (the trial's own when `None`) and their mapping (by name when `None`).
    Emg(Option<TimeSeries>, Option<EmgMapping>),
    /// Primitives, their XP→MTU mapping and what happens outside the stances.
    Xp(PrimitiveSet, MtuMapping, OutsideStance),
}

impl Drive {
    /// From the keyword arguments of `Model.run` and `calibrate`.
    pub(crate) fn from_args(
        emg: Option<&Bound<'_, PyAny>>,
        emg_mapping: Option<&Bound<'_, PyAny>>,
        primitives: Option<PyRef<'_, crate::primitives::Primitives>>,
        mapping: Option<&Bound<'_, PyAny>>,
        outside_stance: &str,
    ) -> PyResult<Self> {
        match (emg, primitives) {
            (Some(_), Some(_)) => Err(PyValueError::new_err("give emg= or primitives=, not both")),
            (emg, None) => {
                if mapping.is_some() {
                    return Err(PyValueError::new_err(
                        "mapping= is the XP→MTU mapping of primitives=; EMG takes emg_mapping=",
                    ));
                }
                let envelopes = emg.map(|e| crate::args::series(e, "emg")).transpose()?;
                let mapping = emg_mapping
                    .map(|m| {
                        let text = crate::args::json(m, "emg_mapping")?;
                        EmgMapping::from_json(&text).raise::<ModelError>()
                    })
                    .transpose()?;
                Ok(Drive::Emg(envelopes, mapping))
            }
            (None, Some(p)) => {
                if emg_mapping.is_some() {
                    return Err(PyValueError::new_err(
                        "emg_mapping= is for emg=; primitives take mapping=",
                    ));
                }
                let outside = choice(
                    "outside_stance",
                    outside_stance,
                    &[("hold", OutsideStance::Hold), ("zero", OutsideStance::Zero)],
                )?;
                Ok(Drive::Xp(
                    p.set.clone(),
                    crate::primitives::mapping(mapping)?,
                    outside,
                ))
            }
        }
    }

    /// The drive of `subject` over a trial with these envelopes (when the drive has none) and
    /// stances.
    pub(crate) fn build(
        &self,
        subject: &Subject,
        trial_emg: Option<&TimeSeries>,
        stances: &[Stance],
        trial: &str,
    ) -> PyResult<Box<dyn ExcitationDrive + Send>> {
        match self {
            Drive::Emg(envelopes, mapping) => {
                let envelopes = envelopes.as_ref().or(trial_emg).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "{trial}: no EMG envelopes: give emg= or primitives="
                    ))
                })?;
                let mapping = match mapping {
                    Some(m) => m.clone(),
                    None => {
                        EmgMapping::by_name(subject, envelopes.names()).raise::<ModelError>()?
                    }
                };
                let drive = EmgDrive::new(subject, envelopes.clone(), &mapping).map_err(|e| {
                    PyErr::new::<ModelError, _>(format!("{trial}: {}", crate::errors::message(&e)))
                })?;
                Ok(Box::new(drive))
            }
            Drive::Xp(set, mapping, outside) => {
                if stances.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "{trial}: primitives need the stances: give stances= or a trial with them"
                    )));
                }
                let drive =
                    XpStanceDrive::new(subject, set.clone(), mapping, stances.to_vec(), *outside)
                        .map_err(|e| {
                        PyErr::new::<ModelError, _>(format!(
                            "{trial}: {}",
                            crate::errors::message(&e)
                        ))
                    })?;
                Ok(Box::new(drive))
            }
        }
    }
}
