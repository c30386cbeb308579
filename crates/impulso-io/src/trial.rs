//! Loading a trial from its files: joint angles (`ik.sto`/`.mot`), inverse-dynamics moments
//! (`id.sto`), EMG envelopes and ground reactions (`.mot`), as OpenSim and CEINMS-RT lay them
//! out in one folder per trial.
//!
//! The loader converts angles to radians as the header says, and refuses angles whose header
//! says radians while the values are plainly degrees (a knee at −60 "rad").

use std::path::{Path, PathBuf};

use impulso_core::{StanceDetector, TimeSeries, Trial, Unit};

use crate::error::{IoError, Result};
use crate::read_series;
use crate::storage::is_translation;

/// Largest plausible magnitude of a joint angle in radians; beyond it the file is in degrees.
pub const MAX_PLAUSIBLE_RADIANS: f64 = 2.0 * std::f64::consts::PI;

/// Where a trial's files are and what to take from them.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialFiles {
    /// Joint angles (required).
    pub angles: PathBuf,
    /// Inverse-dynamics moments.
    pub moments: Option<PathBuf>,
    /// EMG envelopes.
    pub emg: Option<PathBuf>,
    /// Ground reactions.
    pub ground_reaction: Option<PathBuf>,
    /// The DOFs to keep (all columns of the angles file when `None`).
    pub dofs: Option<Vec<String>>,
    /// The EMG channels to keep (all when `None`).
    pub channels: Option<Vec<String>>,
    /// The ground-reaction column giving the vertical force for stance detection.
    pub vertical_force: String,
    /// Suffix of moment columns in the moments file (OpenSim writes `<dof>_moment`).
    pub moment_suffix: String,
}

impl TrialFiles {
    /// The CEINMS-RT layout: `ik.sto`, `id.sto`, `emgFilt.sto` and `XLD.mot` in `dir`, right-leg
    /// vertical force `ground_force_vy`. Files that do not exist are left out.
    pub fn ceinms_rt(dir: impl AsRef<Path>) -> Self {
        let dir = dir.as_ref();
        let existing = |name: &str| Some(dir.join(name)).filter(|p| p.exists());
        TrialFiles {
            angles: dir.join("ik.sto"),
            moments: existing("id.sto"),
            emg: existing("emgFilt.sto"),
            ground_reaction: existing("XLD.mot"),
            dofs: None,
            channels: None,
            vertical_force: "ground_force_vy".into(),
            moment_suffix: "_moment".into(),
        }
    }

    /// Keeps only these DOFs (angles and moments).
    pub fn with_dofs<S: AsRef<str>>(mut self, dofs: &[S]) -> Self {
        self.dofs = Some(dofs.iter().map(|d| d.as_ref().to_string()).collect());
        self
    }
}

/// Loads a trial and detects its stances (when ground reactions are given) with `detector`.
pub fn load_trial(
    name: impl Into<String>,
    files: &TrialFiles,
    detector: &StanceDetector,
) -> Result<Trial> {
    let angles_raw = read_series(&files.angles)?;
    let angles = select(&files.angles, &angles_raw, files.dofs.as_deref())?;
    let angles = angles_in_radians(&files.angles, angles)?;
    let mut trial = Trial::new(name, angles);
    if let Some(path) = &files.moments {
        let raw = read_series(path)?;
        let label = |d: &str| format!("{d}{}", files.moment_suffix);
        // With DOFs chosen, each must have its moment; otherwise every angle that has one (a
        // coupled coordinate such as Rajagopal's knee_angle_r_beta has none: OpenSim writes
        // its generalised force as `_force`, and it is not a DOF).
        let wanted: Vec<String> = trial
            .angles
            .names()
            .iter()
            .filter(|n| !is_translation(n))
            .filter(|n| files.dofs.is_some() || raw.column_index(&label(n)).is_some())
            .cloned()
            .collect();
        if wanted.is_empty() {
            return Err(IoError::data(
                path,
                impulso_core::Error::invalid(
                    "moment columns",
                    "none",
                    format!(
                        "none of the angle columns of {} has a '<dof>{}' column here",
                        files.angles.display(),
                        files.moment_suffix
                    ),
                ),
            ));
        }
        let mut moments = {
            let labels: Vec<String> = wanted.iter().map(|d| label(d)).collect();
            raw.select(&labels).map_err(|e| IoError::data(path, e))?
        };
        for dof in &wanted {
            moments
                .rename(&label(dof), dof.as_str())
                .map_err(|e| IoError::data(path, e))?;
        }
        trial.moments = Some(moments.with_units(Unit::NewtonMetre));
    }
    if let Some(path) = &files.emg {
        let raw = read_series(path)?;
        let emg = select(path, &raw, files.channels.as_deref())?;
        trial.emg = Some(emg.with_units(Unit::Dimensionless));
    }
    if let Some(path) = &files.ground_reaction {
        trial.ground_reaction = Some(read_series(path)?);
        trial
            .detect_stances(&files.vertical_force, detector)
            .map_err(|e| IoError::data(path, e))?;
    }
    trial.check().map_err(|e| IoError::data(&files.angles, e))?;
    Ok(trial)
}

fn select(path: &Path, series: &TimeSeries, names: Option<&[String]>) -> Result<TimeSeries> {
    match names {
        Some(names) => series.select(names).map_err(|e| IoError::data(path, e)),
        None => Ok(series.clone()),
    }
}

/// Converts degree columns to radians and marks rotations as radians; refuses a file whose
/// header says radians while a rotational column holds values beyond ±2π.
pub fn angles_in_radians(path: &Path, series: TimeSeries) -> Result<TimeSeries> {
    check_not_degrees(path, &series, |name| !is_translation(name))?;
    let mut out = series.to_radians();
    for i in 0..out.n_columns() {
        let unit = if is_translation(&out.names()[i]) {
            Unit::Metre
        } else {
            Unit::Radian
        };
        out.set_unit(i, unit);
    }
    Ok(out)
}

/// Refuses `series` when a column `is_rotational` says is an angle, not marked as degrees,
/// holds a value beyond ±2π rad: degrees the header does not declare (`inDegrees=yes`
/// missing), which would otherwise be read as tens of radians.
pub fn check_not_degrees(
    path: &Path,
    series: &TimeSeries,
    is_rotational: impl Fn(&str) -> bool,
) -> Result<()> {
    for (i, name) in series.names().iter().enumerate() {
        if series.unit(i) == Unit::Degree || !is_rotational(name) {
            continue;
        }
        let peak = series
            .column_at(i)
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if peak > MAX_PLAUSIBLE_RADIANS {
            return Err(IoError::data(
                path,
                impulso_core::Error::invalid(
                    format!("angle '{name}'"),
                    peak,
                    "exceeds 2π rad: the values look like degrees but the header does \
                     not say inDegrees=yes",
                ),
            ));
        }
    }
    Ok(())
}
