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

thread_local! {
    static GUARDED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// True while this thread runs `c3dio` inside the guard that turns its panics into errors: a
/// panic hook can then stay quiet (the CLI's does), since the panic is reported as an error
/// naming the file.
pub fn in_guarded_parse() -> bool {
    GUARDED.with(std::cell::Cell::get)
}

/// Reads every analog channel of the C3D file at `path`.
pub fn read_c3d_analog(path: impl AsRef<Path>) -> Result<C3dAnalog> {
    let path = path.as_ref();
    let bytes = crate::input::read_bytes(path)?;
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
    GUARDED.with(|g| g.set(true));
    let caught =
        std::panic::catch_unwind(|| c3dio::C3d::from_bytes(bytes).map_err(|e| describe(&e)));
    GUARDED.with(|g| g.set(false));
    let parsed = caught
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
    // c3dio reads as many frames as the data holds: a file cut short must not pass as a
    // shorter recording.
    let header_frames = usize::from(parsed.points.last_frame)
        .checked_sub(usize::from(parsed.points.first_frame))
        .map_or(0, |n| n + 1);
    let per_frame = usize::from(analog.samples_per_channel_per_frame).max(1);
    let declared = header_frames * per_frame;
    if n_samples < declared {
        return Err(format(format!(
            "truncated: the header declares {header_frames} frames ({declared} analog samples \
             per channel) but the file holds {n_samples} samples per channel"
        )));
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

/// A sentence for each of `c3dio`'s errors (its own `Display` is a debug dump).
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
        E::InvalidHeaderStartBlock => "invalid header start block".into(),
        E::InvalidParameterStartBlock => "invalid parameter start block".into(),
        E::InvalidParameterData | E::InvalidNextParameter | E::InvalidParametersOffset => {
            "the parameter section is malformed".into()
        }
        E::InvalidDataStartBlock => "invalid data start block".into(),
        E::InvalidProcessorType => "unknown processor type (byte 4 of the parameters)".into(),
        E::InvalidDataType => "invalid data type".into(),
        E::InvalidDescription => "invalid parameter description".into(),
        E::InvalidGroupId => "invalid parameter group id".into(),
        E::MissingPointScale => "POINT:SCALE is missing".into(),
        E::FileNotOpen => "the file is not open".into(),
        E::NotEnoughData => "the data section is shorter than the header declares".into(),
        E::TooManyEvents(n) => format!("too many events ({n})"),
        E::InvalidData(_, what) => format!("invalid parameter data ({what})"),
        E::InvalidParameterFormat(what) => format!("invalid parameter format ({what})"),
        E::AnalogOffsetScaleMismatch => {
            "ANALOG:OFFSET and ANALOG:SCALE have different lengths".into()
        }
        E::InsufficientAnalogOffsets => "ANALOG:OFFSET has too few values".into(),
        E::InvalidParameterDimensions(p) => format!("parameter {p} has invalid dimensions"),
        E::InvalidParameterType(p) => format!("parameter {p} has an invalid type"),
        E::InvalidEventLabel(a, b) => format!("invalid event label ({a}, {b})"),
        E::MissingEventTime(i) => format!("event {i} has no time"),
        E::MissingEventLabel(i) => format!("event {i} has no label"),
        E::NoParameterTimeEvents => "no event times in the parameters".into(),
        E::HeaderNotParsed => "the header could not be read".into(),
        E::AnalogBytesPerFrameMismatch => "the analog samples per frame do not fit".into(),
        E::FrameRateMismatch(a, b) => format!("frame rates disagree ({a} vs {b} Hz)"),
        E::ScaleFactorMismatch(a, b) => format!("scale factors disagree ({a} vs {b})"),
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
