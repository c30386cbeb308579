//! Plain CSV: tables of text cells (reference data with names and numbers) and time series
//! whose first column is time.
//!
//! ```
//! use impulso_io::csv::parse_table;
//! let table = parse_table("team_name,lopt\nsol,0.05\ngasmed,0.06\n", "p.csv".as_ref()).unwrap();
//! assert_eq!(table.text_column("team_name").unwrap(), vec!["sol", "gasmed"]);
//! assert_eq!(table.column("lopt").unwrap(), vec![0.05, 0.06]);
//! ```

use std::path::{Path, PathBuf};

use impulso_core::TimeSeries;

use crate::error::{IoError, Result};
use crate::text::{format_number, parse_error};

/// A CSV table: a header row and rows of text cells, with where each row came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    path: PathBuf,
    headers: Vec<String>,
    rows: Vec<Vec<String>>,
    lines: Vec<usize>,
}

impl Table {
    /// Column names.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The rows, as text.
    pub fn rows(&self) -> &[Vec<String>] {
        &self.rows
    }

    /// Index of a column.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.headers.iter().position(|h| h == name).ok_or_else(|| {
            parse_error(
                &self.path,
                1,
                1,
                format!("no column '{name}' (columns: {})", self.headers.join(", ")),
            )
        })
    }

    /// A text column.
    pub fn text_column(&self, name: &str) -> Result<Vec<&str>> {
        let c = self.index(name)?;
        Ok(self.rows.iter().map(|r| r[c].as_str()).collect())
    }

    /// A numeric column; a cell that is not a finite number is an error naming its line and
    /// column.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.index(name)?;
        self.rows
            .iter()
            .zip(&self.lines)
            .map(|(row, &line)| {
                let cell = row[c].trim();
                match cell.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(parse_error(
                        &self.path,
                        line,
                        c + 1,
                        format!("'{cell}' in column '{name}' is not a finite number"),
                    )),
                }
            })
            .collect()
    }

    /// The 1-based line of data row `row`.
    pub fn line_of(&self, row: usize) -> usize {
        self.lines[row]
    }
}

/// Reads a CSV table.
pub fn read_table(path: impl AsRef<Path>) -> Result<Table> {
    let path = path.as_ref();
    let text = crate::input::read_text(path)?;
    parse_table(&text, path)
}

/// Parses CSV text; `path` is used in error messages only. Lines that start with `#` are
/// comments (reference files carry their provenance that way) and are skipped.
pub fn parse_table(text: &str, path: &Path) -> Result<Table> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let located = |e: ::csv::Error| {
        let (line, message) = match e.kind() {
            ::csv::ErrorKind::UnequalLengths {
                pos,
                expected_len,
                len,
            } => (
                pos.as_ref().map_or(0, |p| p.line() as usize),
                format!("ragged row: {len} fields where the header has {expected_len}"),
            ),
            _ => (e.position().map_or(0, |p| p.line() as usize), e.to_string()),
        };
        parse_error(path, line, 1, message)
    };
    let headers: Vec<String> = reader
        .headers()
        .map_err(located)?
        .iter()
        .map(str::to_string)
        .collect();
    let header_line = text
        .lines()
        .position(|l| !l.starts_with('#'))
        .map_or(1, |k| k + 1);
    if headers.is_empty() || headers.iter().all(String::is_empty) {
        return Err(parse_error(path, header_line, 1, "no header row".into()));
    }
    for (k, h) in headers.iter().enumerate() {
        if headers[..k].contains(h) {
            return Err(parse_error(
                path,
                header_line,
                k + 1,
                format!("duplicate column '{h}'"),
            ));
        }
    }
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(located)?;
        lines.push(record.position().map_or(0, |p| p.line() as usize));
        rows.push(record.iter().map(str::to_string).collect());
    }
    Ok(Table {
        path: path.to_path_buf(),
        headers,
        rows,
        lines,
    })
}

/// Reads a CSV file whose first column is time (seconds) and every other column a number.
pub fn read_csv_series(path: impl AsRef<Path>) -> Result<TimeSeries> {
    let path = path.as_ref();
    let table = read_table(path)?;
    if table.is_empty() {
        return Err(parse_error(path, 2, 1, "no data rows".into()));
    }
    let time = table.column(&table.headers()[0])?;
    if let Some(k) = (1..time.len()).find(|&k| time[k] <= time[k - 1]) {
        return Err(parse_error(
            path,
            table.line_of(k),
            1,
            format!(
                "time is not increasing: {} s follows {} s",
                time[k],
                time[k - 1]
            ),
        ));
    }
    let names: Vec<String> = table.headers()[1..].to_vec();
    let columns = names
        .iter()
        .map(|n| table.column(n))
        .collect::<Result<Vec<_>>>()?;
    TimeSeries::new(time, names, columns).map_err(|e| IoError::data(path, e))
}

/// The CSV text of a series (`time` first, numbers written to round-trip exactly).
pub fn format_csv_series(series: &TimeSeries) -> String {
    let mut out = String::from("time");
    for name in series.names() {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for (i, t) in series.time().iter().enumerate() {
        out.push_str(&format_number(*t));
        for column in series.columns() {
            out.push(',');
            out.push_str(&format_number(column[i]));
        }
        out.push('\n');
    }
    out
}

/// Writes a series as CSV, atomically.
pub fn write_csv_series(path: impl AsRef<Path>, series: &TimeSeries) -> Result<()> {
    crate::atomic_write(path.as_ref(), format_csv_series(series).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn located_errors() {
        let p = Path::new("r.csv");
        let t = parse_table("a,b\n1,2\n3,x\n", p).unwrap();
        let err = t.column("b").unwrap_err().to_string();
        assert!(err.starts_with("r.csv:3:2:"), "{err}");
        let err = parse_table("a,b\n1,2\n3\n", p).unwrap_err().to_string();
        assert!(err.contains("r.csv:3:") && err.contains("ragged"), "{err}");
        let err = parse_table("a,a\n1,2\n", p).unwrap_err().to_string();
        assert!(err.contains("duplicate"), "{err}");
    }

    #[test]
    fn comment_lines_are_skipped_and_lines_still_counted() {
        let p = Path::new("c.csv");
        let t = parse_table("# provenance, with commas\na,b\n1,2\n3,x\n", p).unwrap();
        assert_eq!(t.headers(), ["a", "b"]);
        assert_eq!(t.column("a").unwrap(), vec![1.0, 3.0]);
        let err = t.column("b").unwrap_err().to_string();
        assert!(err.starts_with("c.csv:4:2:"), "{err}");
        let err = parse_table("# x\na,a\n1,2\n", p).unwrap_err().to_string();
        assert!(err.starts_with("c.csv:2:2:"), "{err}");
    }

    #[test]
    fn series_round_trip() {
        let s = TimeSeries::new(
            vec![0.0, 0.1, 0.2],
            vec!["x".into()],
            vec![vec![1.0 / 3.0, 1e-9, -2.5]],
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.csv");
        write_csv_series(&path, &s).unwrap();
        assert_eq!(read_csv_series(&path).unwrap(), s);
    }
}
