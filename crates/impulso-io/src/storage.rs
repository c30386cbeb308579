//! OpenSim storage files: `.sto` and `.mot`.
//!
//! Two header styles are read and written:
//!
//! * **version 1** (OpenSim 3/4): a name line, then `version=1`, `nRows=…`, `nColumns=…`,
//!   `inDegrees=yes|no`, any other lines, and `endheader`;
//! * **legacy** (SIMM, CEINMS): a name line, then `datacolumns N`, `datarows N` (also written
//!   `key=value`), and `endheader`.
//!
//! After the header come the column labels (the first must be `time`) and one row per sample,
//! separated by tabs or spaces. `nColumns` counts the time column, as OpenSim writes it.
//!
//! When the header says `inDegrees=yes`, every column except translations (`*_tx`, `*_ty`,
//! `*_tz`) is marked [`Unit::Degree`]; [`Storage::series_in_radians`] converts them.
//!
//! ```
//! use impulso_io::storage::{parse_storage, format_storage, WriteOptions};
//! let text = "Coordinates\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\n\
//!             time\tknee_angle_r\n0\t-10\n0.01\t-12.5\n";
//! let sto = parse_storage(text, "ik.mot".as_ref()).unwrap();
//! let knee = sto.series_in_radians();
//! assert!((knee.column("knee_angle_r").unwrap()[1] + 12.5f64.to_radians()).abs() < 1e-15);
//! // Writing and reading again gives the same file.
//! let again = parse_storage(&format_storage(&sto, &WriteOptions::default()), "x.mot".as_ref()).unwrap();
//! assert_eq!(again, sto);
//! ```

use std::path::Path;

use impulso_core::{TimeSeries, Unit};

use crate::error::{IoError, Result};
use crate::text::{
    format_number, format_significant, parse_error, parse_number, whitespace_fields,
};

/// Which header style a file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeaderStyle {
    /// OpenSim's `version=1` header with `nRows`, `nColumns`, `inDegrees`.
    #[default]
    Version1,
    /// The older `datacolumns` / `datarows` header (SIMM, CEINMS outputs).
    Legacy,
}

/// The header of a storage file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Header {
    /// The first line (e.g. `Coordinates`); empty when the file has none.
    pub name: String,
    /// The `version=` value, when present.
    pub version: Option<String>,
    /// The `inDegrees=` flag, when present.
    pub in_degrees: Option<bool>,
    /// Every other header line, verbatim and in order.
    pub extra: Vec<String>,
    /// The style the file was written in.
    pub style: HeaderStyle,
}

/// A storage file: its header and its data.
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    /// The header.
    pub header: Header,
    /// The data; the time column is the series' time axis.
    pub series: TimeSeries,
}

/// True for columns that are translations (never converted from degrees).
pub fn is_translation(label: &str) -> bool {
    ["_tx", "_ty", "_tz"].iter().any(|s| label.ends_with(s))
}

impl Storage {
    /// A version-1 storage named `name`; `inDegrees` follows the units of the series.
    pub fn new(name: impl Into<String>, series: TimeSeries) -> Self {
        let in_degrees = series.units().contains(&Unit::Degree);
        Storage {
            header: Header {
                name: name.into(),
                version: Some("1".into()),
                in_degrees: Some(in_degrees),
                extra: Vec::new(),
                style: HeaderStyle::Version1,
            },
            series,
        }
    }

    /// True when the header says the angles are in degrees.
    pub fn in_degrees(&self) -> bool {
        self.header.in_degrees.unwrap_or(false)
    }

    /// The data with every degree column converted to radians.
    pub fn series_in_radians(&self) -> TimeSeries {
        self.series.to_radians()
    }
}

/// Reads a `.sto` or `.mot` file.
pub fn read_storage(path: impl AsRef<Path>) -> Result<Storage> {
    let path = path.as_ref();
    let text = crate::input::read_text(path)?;
    parse_storage(&text, path)
}

enum HeaderKey {
    Version,
    Rows,
    Columns,
    InDegrees,
}

/// Recognises a header line of a known key, written `key=value` or `key value`; the flag says
/// whether it is a legacy key (`datarows`, `datacolumns`).
fn header_key(line: &str) -> Option<(HeaderKey, &str, bool)> {
    let trimmed = line.trim();
    let (key, value) = match trimmed.split_once('=') {
        Some((k, v)) => (k.trim(), v.trim()),
        None => {
            let (k, v) = trimmed.split_once(char::is_whitespace)?;
            (k, v.trim())
        }
    };
    let parsed = match key {
        "version" => HeaderKey::Version,
        "nRows" | "datarows" => HeaderKey::Rows,
        "nColumns" | "datacolumns" => HeaderKey::Columns,
        "inDegrees" => HeaderKey::InDegrees,
        _ => return None,
    };
    Some((parsed, value, key.starts_with("data")))
}

/// Parses the text of a storage file; `path` is used in error messages only.
pub fn parse_storage(text: &str, path: &Path) -> Result<Storage> {
    let lines: Vec<&str> = text.lines().collect();
    let mut header = Header::default();
    let mut declared_rows: Option<(usize, usize)> = None; // (value, line)
    let mut declared_columns: Option<(usize, usize)> = None;
    let mut legacy = false;
    let mut end = None;
    for (i, raw) in lines.iter().enumerate() {
        let line_no = i + 1;
        let line = raw.trim_end();
        if line.trim() == "endheader" {
            end = Some(i);
            break;
        }
        if let Some((key, value, is_legacy)) = header_key(line) {
            legacy |= is_legacy;
            let count = |what: &str| {
                value.parse::<usize>().map_err(|_| {
                    parse_error(
                        path,
                        line_no,
                        1,
                        format!("{what} must be a whole number, found '{value}'"),
                    )
                })
            };
            match key {
                HeaderKey::Version => header.version = Some(value.to_string()),
                HeaderKey::Rows => declared_rows = Some((count("the row count")?, line_no)),
                HeaderKey::Columns => {
                    declared_columns = Some((count("the column count")?, line_no));
                }
                HeaderKey::InDegrees => {
                    header.in_degrees = Some(match value {
                        "yes" | "Yes" | "YES" | "true" => true,
                        "no" | "No" | "NO" | "false" => false,
                        other => {
                            return Err(parse_error(
                                path,
                                line_no,
                                1,
                                format!("inDegrees must be 'yes' or 'no', found '{other}'"),
                            ));
                        }
                    });
                }
            }
        } else if i == 0 {
            header.name = line.to_string();
        } else {
            header.extra.push(line.to_string());
        }
    }
    let Some(end) = end else {
        let hint = lines
            .iter()
            .position(|l| l.trim_start().to_ascii_lowercase().starts_with("time"))
            .map(|i| format!(" (the column labels seem to start at line {})", i + 1))
            .unwrap_or_default();
        return Err(parse_error(
            path,
            lines.len().max(1),
            1,
            format!("no 'endheader' line: not an OpenSim storage file{hint}"),
        ));
    };
    header.style = if legacy && header.version.is_none() {
        HeaderStyle::Legacy
    } else {
        HeaderStyle::Version1
    };

    // Column labels: the first non-blank line after the header.
    let mut i = end + 1;
    while i < lines.len() && lines[i].trim().is_empty() {
        i += 1;
    }
    if i >= lines.len() {
        return Err(parse_error(
            path,
            lines.len().max(1),
            1,
            "no column labels after 'endheader'".into(),
        ));
    }
    let label_line = i + 1;
    let label_fields = whitespace_fields(lines[i]);
    let labels: Vec<&str> = label_fields.iter().map(|f| f.text).collect();
    if !labels[0].eq_ignore_ascii_case("time") {
        return Err(parse_error(
            path,
            label_line,
            label_fields[0].column,
            format!("the first column must be 'time', found '{}'", labels[0]),
        ));
    }
    for (k, field) in label_fields.iter().enumerate() {
        if labels[..k].contains(&field.text) {
            return Err(parse_error(
                path,
                label_line,
                field.column,
                format!("duplicate column label '{}'", field.text),
            ));
        }
    }
    if let Some((n, at)) = declared_columns
        && n != labels.len()
    {
        return Err(parse_error(
            path,
            at,
            1,
            format!(
                "the header declares {n} columns (time included) but line {label_line} has {} labels",
                labels.len()
            ),
        ));
    }

    // Data rows.
    let n_columns = labels.len();
    let mut time = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); n_columns - 1];
    for (k, raw) in lines.iter().enumerate().skip(i + 1) {
        let line_no = k + 1;
        let fields = whitespace_fields(raw);
        if fields.is_empty() {
            continue;
        }
        if fields.len() != n_columns {
            let column = fields
                .get(n_columns)
                .map_or(raw.trim_end().chars().count() + 1, |f| f.column);
            return Err(parse_error(
                path,
                line_no,
                column,
                format!(
                    "ragged row: {} values where the labels give {n_columns}",
                    fields.len()
                ),
            ));
        }
        let t = parse_number(path, line_no, fields[0], "time")?;
        if let Some(&previous) = time.last()
            && t <= previous
        {
            return Err(parse_error(
                path,
                line_no,
                fields[0].column,
                format!("time is not increasing: {t} s follows {previous} s"),
            ));
        }
        time.push(t);
        for (c, field) in fields[1..].iter().enumerate() {
            columns[c].push(parse_number(path, line_no, *field, labels[c + 1])?);
        }
    }
    if time.is_empty() {
        return Err(parse_error(
            path,
            label_line,
            1,
            "no data rows after the column labels".into(),
        ));
    }
    if let Some((n, at)) = declared_rows
        && n != time.len()
    {
        return Err(parse_error(
            path,
            at,
            1,
            format!(
                "the header declares {n} rows but the file has {} data rows",
                time.len()
            ),
        ));
    }
    let names: Vec<String> = labels[1..].iter().map(|s| s.to_string()).collect();
    let units = names
        .iter()
        .map(|n| match header.in_degrees {
            Some(true) if !is_translation(n) => Unit::Degree,
            Some(true) => Unit::Metre,
            _ => Unit::Unknown,
        })
        .collect();
    let series =
        TimeSeries::with_all(time, names, units, columns).map_err(|e| IoError::data(path, e))?;
    Ok(Storage { header, series })
}

/// How numbers are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// The shortest text that reads back as the same number (exact round trip).
    #[default]
    RoundTrip,
    /// This many significant digits (as C's `%g`; CEINMS writes 6).
    Significant(usize),
}

/// Options of [`format_storage`] and [`write_storage`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WriteOptions {
    /// How numbers are written.
    pub precision: Precision,
}

/// The text of a storage file, in the header style of `storage.header.style`.
pub fn format_storage(storage: &Storage, options: &WriteOptions) -> String {
    use std::fmt::Write as _;
    let series = &storage.series;
    let h = &storage.header;
    let mut out = String::new();
    // `write!` into a String cannot fail.
    let _ = writeln!(out, "{}", h.name);
    match h.style {
        HeaderStyle::Version1 => {
            let _ = writeln!(out, "version={}", h.version.as_deref().unwrap_or("1"));
            let _ = writeln!(out, "nRows={}", series.len());
            let _ = writeln!(out, "nColumns={}", series.n_columns() + 1);
            let _ = writeln!(
                out,
                "inDegrees={}",
                if h.in_degrees.unwrap_or(false) {
                    "yes"
                } else {
                    "no"
                }
            );
        }
        HeaderStyle::Legacy => {
            let _ = writeln!(out, "datacolumns {}", series.n_columns() + 1);
            let _ = writeln!(out, "datarows {}", series.len());
            if let Some(v) = &h.version {
                let _ = writeln!(out, "version={v}");
            }
            if let Some(d) = h.in_degrees {
                let _ = writeln!(out, "inDegrees={}", if d { "yes" } else { "no" });
            }
        }
    }
    for line in &h.extra {
        let _ = writeln!(out, "{line}");
    }
    out.push_str("endheader\ntime");
    for name in series.names() {
        out.push('\t');
        out.push_str(name);
    }
    out.push('\n');
    let number = |v: f64| match options.precision {
        Precision::RoundTrip => format_number(v),
        Precision::Significant(d) => format_significant(v, d),
    };
    for (i, t) in series.time().iter().enumerate() {
        out.push_str(&number(*t));
        for column in series.columns() {
            out.push('\t');
            out.push_str(&number(column[i]));
        }
        out.push('\n');
    }
    out
}

/// Writes a storage file atomically (see [`crate::atomic_write`]).
pub fn write_storage(
    path: impl AsRef<Path>,
    storage: &Storage,
    options: &WriteOptions,
) -> Result<()> {
    crate::atomic_write(path.as_ref(), format_storage(storage, options).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Storage> {
        parse_storage(text, Path::new("t.sto"))
    }

    fn message(err: IoError) -> (usize, usize, String) {
        match err {
            IoError::Parse {
                line,
                column,
                message,
                ..
            } => (line, column, message),
            other => panic!("not a parse error: {other}"),
        }
    }

    #[test]
    fn legacy_header_like_ceinms() {
        let sto = parse(
            "CEINMS output\ndatacolumns 3\ndatarows 2\nendheader\n\
             time\thip_flexion_r\tknee_angle_r\t\n0.01\t8.04988\t-2.5573\t\n0.02\t8.6\t-3.5\t\n",
        )
        .unwrap();
        assert_eq!(sto.header.style, HeaderStyle::Legacy);
        assert_eq!(sto.series.len(), 2);
        assert_eq!(sto.series.column("knee_angle_r").unwrap(), &[-2.5573, -3.5]);
        let text = format_storage(&sto, &WriteOptions::default());
        assert!(text.starts_with("CEINMS output\ndatacolumns 3\ndatarows 2\nendheader\n"));
        assert_eq!(parse(&text).unwrap(), sto);
    }

    #[test]
    fn header_without_version_and_with_blank_line() {
        let sto = parse(
            "Normalized EMG Linear Envelopes\nnRows=1\nnColumns=2\n\nendheader\ntime\t  soleus_r\t\n0\t  0.07\t\n",
        )
        .unwrap();
        assert_eq!(sto.series.names(), &["soleus_r".to_string()]);
        assert_eq!(sto.header.extra, vec![String::new()]);
    }

    #[test]
    fn translations_stay_in_metres() {
        let sto = parse(
            "ik\nversion=1\ninDegrees=yes\nendheader\ntime pelvis_tx hip_flexion_r\n0 0.5 30\n",
        )
        .unwrap();
        let rad = sto.series_in_radians();
        assert_eq!(rad.column("pelvis_tx").unwrap(), &[0.5]);
        assert!((rad.column("hip_flexion_r").unwrap()[0] - 30f64.to_radians()).abs() < 1e-15);
        assert_eq!(rad.unit(0), Unit::Metre);
        assert_eq!(rad.unit(1), Unit::Radian);
    }

    #[test]
    fn errors_name_line_and_column() {
        let (line, column, msg) =
            message(parse("x\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\n").unwrap_err());
        assert_eq!((line, column), (5, 6));
        assert!(msg.contains("ragged row"), "{msg}");

        let (line, column, msg) =
            message(parse("x\nendheader\ntime\ta\n0\t1\n0.1\tabc\n").unwrap_err());
        assert_eq!((line, column), (5, 5));
        assert!(msg.contains("'abc' in column 'a' is not a number"), "{msg}");

        let (line, _, msg) = message(parse("x\nnRows=2\ntime\ta\n0\t1\n").unwrap_err());
        assert_eq!(line, 4);
        assert!(msg.contains("endheader") && msg.contains("line 3"), "{msg}");

        let (line, column, msg) =
            message(parse("x\nendheader\ntime\ta\ta\n0\t1\t2\n").unwrap_err());
        assert_eq!((line, column), (3, 8));
        assert!(msg.contains("duplicate"), "{msg}");

        let (line, _, msg) = message(parse("x\nendheader\ntime\ta\n0\t1\n0\t2\n").unwrap_err());
        assert_eq!(line, 5);
        assert!(msg.contains("not increasing"), "{msg}");

        let (line, _, msg) =
            message(parse("x\nnRows=3\nendheader\ntime\ta\n0\t1\n1\t2\n").unwrap_err());
        assert_eq!(line, 2);
        assert!(msg.contains("declares 3 rows"), "{msg}");

        let (_, _, msg) = message(parse("x\nendheader\ntime\ta\n0\tnan\n").unwrap_err());
        assert!(msg.contains("non-finite"), "{msg}");

        let (_, _, msg) = message(parse("x\nendheader\nt\ta\n0\t1\n").unwrap_err());
        assert!(msg.contains("first column must be 'time'"), "{msg}");

        let (_, _, msg) = message(parse("x\nendheader\ntime\ta\n").unwrap_err());
        assert!(msg.contains("no data rows"), "{msg}");
    }
}
