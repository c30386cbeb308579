//! The analog channels of a C3D file (where raw EMG usually is), read through the `c3dio` crate
//! and handed over as Impulso types: labels, sample rate and a [`TimeSeries`] with one column per
//! channel, in volts when the file says `V`, `mV` or `uV`/`µV`.
//!
//! C3D stores analog samples `raw` with per-channel `ANALOG:OFFSET` and `ANALOG:SCALE` and a
//! global `ANALOG:GEN_SCALE`: value = (raw − offset) · scale · gen_scale (as `c3dio` applies it).
//! Time starts at 0 s at the first analog sample.

use std::path::Path;

use impulso_core::{TimeSeries, Unit};

use crate::error::{IoError, Result};

/// The analog channels of a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dAnalog {
    /// Channel labels as the file gives them (trimmed; `analog<N>` for an empty label).
    pub labels: Vec<String>,
    /// Units as the file gives them (`ANALOG:UNITS`, trimmed; empty when absent).
    pub units: Vec<String>,
    /// Analog sample rate, Hz.
    pub rate_hz: f64,
    /// The samples, one column per channel (labels as column names), converted to volts for
    /// channels in V, mV or µV.
    pub series: TimeSeries,
}

/// Reads every analog channel of the C3D file at `path`.
pub fn read_c3d_analog(path: impl AsRef<Path>) -> Result<C3dAnalog> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
    parse_c3d_analog(&bytes, path)
}

/// Reads the analog channels named in `channels` (in that order) of the C3D file at `path`.
pub fn read_c3d_channels<S: AsRef<str>>(
    path: impl AsRef<Path>,
    channels: &[S],
) -> Result<C3dAnalog> {
    let path = path.as_ref();
    let all = read_c3d_analog(path)?;
    let series = all
        .series
        .select(channels)
        .map_err(|e| IoError::data(path, e))?;
    let index = |name: &str| all.labels.iter().position(|l| l == name).unwrap_or(0);
    Ok(C3dAnalog {
        labels: series.names().to_vec(),
        units: series
            .names()
            .iter()
            .map(|n| all.units.get(index(n)).cloned().unwrap_or_default())
            .collect(),
        rate_hz: all.rate_hz,
        series,
    })
}

/// Parses the analog channels of C3D file contents (`path` is for messages only).
pub fn parse_c3d_analog(bytes: &[u8], path: &Path) -> Result<C3dAnalog> {
    let format = |message: String| IoError::Format {
        path: path.to_path_buf(),
        message,
    };
    // c3dio indexes into the data without checking every length: a truncated file can make
    // it panic, which must not bring the program down.
    let parsed =
        std::panic::catch_unwind(|| c3dio::C3d::from_bytes(bytes).map_err(|e| describe(&e)))
            .map_err(|_| {
                format("malformed C3D file (the parser gave up; is the file truncated?)".into())
            })?
            .map_err(|e| format(format!("not a valid C3D file: {e}")))?;
    let analog = &parsed.analog;
    let n_channels = analog.cols();
    let n_samples = analog.rows();
    if n_channels == 0 || n_samples == 0 {
        return Err(format("the file has no analog channels".into()));
    }
    let rate_hz = f64::from(analog.rate);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(format(format!(
            "invalid analog rate {rate_hz} Hz (ANALOG:RATE)"
        )));
    }
    let labels: Vec<String> = (0..n_channels)
        .map(|i| match analog.labels.get(i).map(|l| l.trim()) {
            Some(l) if !l.is_empty() => l.to_string(),
            _ => format!("analog{}", i + 1),
        })
        .collect();
    let units: Vec<String> = (0..n_channels)
        .map(|i| {
            analog
                .units
                .get(i)
                .map(|u| u.trim().to_string())
                .unwrap_or_default()
        })
        .collect();
    let mut columns = Vec::with_capacity(n_channels);
    let mut column_units = Vec::with_capacity(n_channels);
    for (i, unit) in units.iter().enumerate() {
        let (factor, unit) = match unit.as_str() {
            "V" => (1.0, Unit::Volt),
            "mV" => (1e-3, Unit::Volt),
            "uV" | "µV" => (1e-6, Unit::Volt),
            _ => (1.0, Unit::Unknown),
        };
        columns.push(analog.iter_col(i).map(|v| v * factor).collect::<Vec<f64>>());
        column_units.push(unit);
    }
    let time = (0..n_samples).map(|i| i as f64 / rate_hz).collect();
    let series = TimeSeries::with_all(time, labels.clone(), column_units, columns)
        .map_err(|e| IoError::data(path, e))?;
    Ok(C3dAnalog {
        labels,
        units,
        rate_hz,
        series,
    })
}

fn describe(error: &c3dio::C3dParseError) -> String {
    use c3dio::C3dParseError as E;
    match error {
        E::ReadError(e) => format!("read error: {e}"),
        E::InsufficientBlocks(what) => format!("file too short ({what})"),
        E::MissingGroup(g) | E::GroupNotFound(g) => format!("parameter group {g} is missing"),
        E::MissingParameter(p) | E::RequiredParameterNotFound(p) => {
            format!("parameter {p} is missing")
        }
        E::ParameterNotFound(g, p) => format!("parameter {g}:{p} is missing"),
        E::NumFramesMismatch(a, b) => format!("frame count mismatch ({a} vs {b})"),
        other => format!("{other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_is_a_clear_error() {
        let err = parse_c3d_analog(&[0u8; 100], Path::new("x.c3d")).unwrap_err();
        assert!(err.to_string().starts_with("x.c3d: "), "{err}");
        let err = parse_c3d_analog(b"not a c3d file at all", Path::new("y.c3d")).unwrap_err();
        assert!(matches!(err, IoError::Format { .. }), "{err}");
    }
}
