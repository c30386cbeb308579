//! Time series with named columns and units.
//!
//! A [`TimeSeries`] is a strictly increasing time axis (seconds; uniform or not) and any number of
//! named columns of the same length, stored column by column so that a channel is one contiguous
//! slice. Every value is finite: the constructors reject NaN and infinities, so nothing
//! non-finite travels silently through the pipeline.

use crate::error::{Error, Result, ensure_finite};
use crate::spline::{CubicSpline, EndCondition};

/// The physical unit of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Unit {
    /// No unit, or not known.
    #[default]
    Unknown,
    /// A pure number (normalised EMG, activation, ratios).
    Dimensionless,
    /// Radians (all angles inside Impulso).
    Radian,
    /// Degrees (only as read from files, before conversion).
    Degree,
    /// Metres.
    Metre,
    /// Metres per second.
    MetrePerSecond,
    /// Newtons.
    Newton,
    /// Newton metres.
    NewtonMetre,
    /// Volts (raw EMG).
    Volt,
}

/// Relative tolerance on sample intervals for a series to count as uniformly sampled.
pub const UNIFORM_TOLERANCE: f64 = 1e-6;

/// A time axis with named, equally long columns of finite values.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TimeSeries {
    time: Vec<f64>,
    names: Vec<String>,
    units: Vec<Unit>,
    columns: Vec<Vec<f64>>,
}

fn check_time(time: &[f64]) -> Result<()> {
    ensure_finite("time", time)?;
    for i in 1..time.len() {
        if time[i] <= time[i - 1] {
            return Err(Error::TimeNotIncreasing {
                index: i,
                previous: time[i - 1],
                next: time[i],
            });
        }
    }
    Ok(())
}

impl TimeSeries {
    /// Builds a series from a time axis and columns (column-major). Units are
    /// [`Unit::Unknown`]; set them with [`TimeSeries::with_units`].
    pub fn new(time: Vec<f64>, names: Vec<String>, columns: Vec<Vec<f64>>) -> Result<Self> {
        let units = vec![Unit::Unknown; names.len()];
        Self::with_all(time, names, units, columns)
    }

    /// Builds a series with every field given.
    pub fn with_all(
        time: Vec<f64>,
        names: Vec<String>,
        units: Vec<Unit>,
        columns: Vec<Vec<f64>>,
    ) -> Result<Self> {
        check_time(&time)?;
        if names.len() != columns.len() {
            return Err(Error::LengthMismatch {
                what: "column names".into(),
                expected: columns.len(),
                found: names.len(),
            });
        }
        if units.len() != columns.len() {
            return Err(Error::LengthMismatch {
                what: "column units".into(),
                expected: columns.len(),
                found: units.len(),
            });
        }
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                return Err(Error::DuplicateColumn(name.clone()));
            }
        }
        for (name, column) in names.iter().zip(&columns) {
            if column.len() != time.len() {
                return Err(Error::LengthMismatch {
                    what: format!("column '{name}'"),
                    expected: time.len(),
                    found: column.len(),
                });
            }
            ensure_finite(&format!("column '{name}'"), column)?;
        }
        Ok(TimeSeries {
            time,
            names,
            units,
            columns,
        })
    }

    /// Builds a series from rows (`rows[i][j]` = column `j` at sample `i`).
    pub fn from_rows(time: Vec<f64>, names: Vec<String>, rows: &[Vec<f64>]) -> Result<Self> {
        if rows.len() != time.len() {
            return Err(Error::LengthMismatch {
                what: "rows".into(),
                expected: time.len(),
                found: rows.len(),
            });
        }
        let mut columns = vec![Vec::with_capacity(rows.len()); names.len()];
        for (i, row) in rows.iter().enumerate() {
            if row.len() != names.len() {
                return Err(Error::LengthMismatch {
                    what: format!("row {i}"),
                    expected: names.len(),
                    found: row.len(),
                });
            }
            for (column, &value) in columns.iter_mut().zip(row) {
                column.push(value);
            }
        }
        Self::new(time, names, columns)
    }

    /// A uniformly sampled series starting at `start` with `rate` samples per second.
    pub fn uniform(
        start: f64,
        rate: f64,
        names: Vec<String>,
        columns: Vec<Vec<f64>>,
    ) -> Result<Self> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::invalid("sample rate", rate, "must be positive"));
        }
        let n = columns.first().map_or(0, Vec::len);
        let time = (0..n).map(|i| start + i as f64 / rate).collect();
        Self::new(time, names, columns)
    }

    /// Sets every column's unit.
    pub fn with_units(mut self, unit: Unit) -> Self {
        self.units.iter_mut().for_each(|u| *u = unit);
        self
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Number of columns (not counting time).
    pub fn n_columns(&self) -> usize {
        self.columns.len()
    }

    /// The time axis, seconds.
    pub fn time(&self) -> &[f64] {
        &self.time
    }

    /// Column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Column units, in order.
    pub fn units(&self) -> &[Unit] {
        &self.units
    }

    /// All columns, in order.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }

    /// Index of the column called `name`.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The column called `name`, or an error listing the available names.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.column_index(name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| self.missing(name))
    }

    /// The column at `index`.
    ///
    /// # Panics
    ///
    /// If `index` is not below [`TimeSeries::n_columns`]; [`TimeSeries::column`] looks a
    /// column up by name with an error instead.
    pub fn column_at(&self, index: usize) -> &[f64] {
        &self.columns[index]
    }

    /// The unit of column `index`.
    ///
    /// # Panics
    ///
    /// If `index` is not below [`TimeSeries::n_columns`].
    pub fn unit(&self, index: usize) -> Unit {
        self.units[index]
    }

    /// Sets the unit of column `index`.
    ///
    /// # Panics
    ///
    /// If `index` is not below [`TimeSeries::n_columns`].
    pub fn set_unit(&mut self, index: usize, unit: Unit) {
        self.units[index] = unit;
    }

    fn missing(&self, name: &str) -> Error {
        Error::MissingColumn {
            name: name.to_string(),
            available: self.names.join(", "),
        }
    }

    /// Sample `i` of every column.
    ///
    /// # Panics
    ///
    /// If `i` is not below [`TimeSeries::len`].
    pub fn row(&self, i: usize) -> Vec<f64> {
        self.columns.iter().map(|c| c[i]).collect()
    }

    /// Writes sample `i` of every column into `out` (no allocation).
    ///
    /// # Panics
    ///
    /// If `i` is not below [`TimeSeries::len`].
    pub fn row_into(&self, i: usize, out: &mut [f64]) {
        for (o, c) in out.iter_mut().zip(&self.columns) {
            *o = c[i];
        }
    }

    /// A new series with only the named columns, in the order given.
    pub fn select<S: AsRef<str>>(&self, names: &[S]) -> Result<TimeSeries> {
        let mut out_names = Vec::with_capacity(names.len());
        let mut units = Vec::with_capacity(names.len());
        let mut columns = Vec::with_capacity(names.len());
        for name in names {
            let name = name.as_ref();
            let i = self.column_index(name).ok_or_else(|| self.missing(name))?;
            out_names.push(self.names[i].clone());
            units.push(self.units[i]);
            columns.push(self.columns[i].clone());
        }
        TimeSeries::with_all(self.time.clone(), out_names, units, columns)
    }

    /// Adds a column.
    pub fn push_column(
        &mut self,
        name: impl Into<String>,
        unit: Unit,
        data: Vec<f64>,
    ) -> Result<()> {
        let name = name.into();
        if self.column_index(&name).is_some() {
            return Err(Error::DuplicateColumn(name));
        }
        if data.len() != self.time.len() {
            return Err(Error::LengthMismatch {
                what: format!("column '{name}'"),
                expected: self.time.len(),
                found: data.len(),
            });
        }
        ensure_finite(&format!("column '{name}'"), &data)?;
        self.names.push(name);
        self.units.push(unit);
        self.columns.push(data);
        Ok(())
    }

    /// Renames a column.
    pub fn rename(&mut self, from: &str, to: impl Into<String>) -> Result<()> {
        let to = to.into();
        let i = self.column_index(from).ok_or_else(|| self.missing(from))?;
        if self.names[i] != to && self.column_index(&to).is_some() {
            return Err(Error::DuplicateColumn(to));
        }
        self.names[i] = to;
        Ok(())
    }

    /// Applies `f` to every column, keeping names, units and time; the result is checked for
    /// finiteness like any new series.
    pub fn map_columns(&self, mut f: impl FnMut(&str, &[f64]) -> Vec<f64>) -> Result<TimeSeries> {
        let columns = self
            .names
            .iter()
            .zip(&self.columns)
            .map(|(n, c)| f(n, c))
            .collect();
        TimeSeries::with_all(
            self.time.clone(),
            self.names.clone(),
            self.units.clone(),
            columns,
        )
    }

    /// The sample rate in Hz when the series is uniformly sampled (all intervals equal within
    /// [`UNIFORM_TOLERANCE`] relative), `None` otherwise or with fewer than 2 samples.
    pub fn sample_rate(&self) -> Option<f64> {
        if self.time.len() < 2 {
            return None;
        }
        let n = self.time.len();
        let dt = (self.time[n - 1] - self.time[0]) / (n - 1) as f64;
        let uniform = self
            .time
            .windows(2)
            .all(|w| ((w[1] - w[0]) - dt).abs() <= UNIFORM_TOLERANCE * dt.max(1e-3));
        uniform.then(|| 1.0 / dt)
    }

    /// The first and last time.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.time.first()?, *self.time.last()?))
    }

    /// Samples with `start <= t <= end`.
    pub fn slice_time(&self, start: f64, end: f64) -> TimeSeries {
        let a = self.time.partition_point(|&t| t < start);
        let b = self.time.partition_point(|&t| t <= end);
        self.slice(a, b.max(a))
    }

    /// Samples with index in `start..end`.
    ///
    /// # Panics
    ///
    /// If `start > end` or `end` is beyond [`TimeSeries::len`] ([`TimeSeries::slice_time`]
    /// never panics).
    pub fn slice(&self, start: usize, end: usize) -> TimeSeries {
        TimeSeries {
            time: self.time[start..end].to_vec(),
            names: self.names.clone(),
            units: self.units.clone(),
            columns: self
                .columns
                .iter()
                .map(|c| c[start..end].to_vec())
                .collect(),
        }
    }

    /// Converts every column in degrees to radians (and marks it so).
    pub fn to_radians(&self) -> TimeSeries {
        let mut out = self.clone();
        for (unit, column) in out.units.iter_mut().zip(&mut out.columns) {
            if *unit == Unit::Degree {
                column.iter_mut().for_each(|v| *v = v.to_radians());
                *unit = Unit::Radian;
            }
        }
        out
    }

    /// Interpolates every column at the times `at` with a not-a-knot cubic spline (MATLAB's
    /// `spline`). Every time must lie within the span of the series: no extrapolation.
    pub fn resample_at(&self, at: &[f64]) -> Result<TimeSeries> {
        let (start, end) = self
            .span()
            .ok_or_else(|| Error::Empty("time series".into()))?;
        if self.len() < 2 {
            return Err(Error::TooShort {
                what: "resampling".into(),
                needed: 2,
                got: self.len(),
            });
        }
        check_time(at)?;
        // Allow a rounding-level excursion at either end.
        let slack = 1e-9 * (end - start).abs().max(1.0);
        if let Some(&t) = at.iter().find(|&&t| t < start - slack || t > end + slack) {
            return Err(Error::OutOfSpan {
                time: t,
                start,
                end,
            });
        }
        let columns = self
            .columns
            .iter()
            .map(|c| {
                let s = CubicSpline::new(&self.time, c, EndCondition::NotAKnot)?;
                Ok(at.iter().map(|&t| s.eval(t)).collect())
            })
            .collect::<Result<Vec<Vec<f64>>>>()?;
        TimeSeries::with_all(at.to_vec(), self.names.clone(), self.units.clone(), columns)
    }

    /// Resamples onto a uniform grid of `rate` Hz covering the series' span.
    pub fn resample_uniform(&self, rate: f64) -> Result<TimeSeries> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::invalid("sample rate", rate, "must be positive"));
        }
        let (start, end) = self
            .span()
            .ok_or_else(|| Error::Empty("time series".into()))?;
        let n = ((end - start) * rate + 1e-9).floor() as usize + 1;
        let at: Vec<f64> = (0..n).map(|i| start + i as f64 / rate).collect();
        self.resample_at(&at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn series() -> TimeSeries {
        TimeSeries::uniform(
            0.0,
            100.0,
            vec!["a".into(), "b".into()],
            vec![
                (0..50).map(|i| (i as f64 * 0.1).sin()).collect(),
                (0..50).map(|i| i as f64).collect(),
            ],
        )
        .unwrap()
    }

    #[test]
    fn construction_checks() {
        let s = series();
        assert_eq!(s.len(), 50);
        assert_relative_eq!(s.sample_rate().unwrap(), 100.0, epsilon = 1e-9);
        assert!(matches!(s.column("c"), Err(Error::MissingColumn { .. })));
        let err = TimeSeries::new(vec![0.0, 0.0], vec!["x".into()], vec![vec![1.0, 2.0]]);
        assert!(matches!(
            err,
            Err(Error::TimeNotIncreasing { index: 1, .. })
        ));
        let err = TimeSeries::new(vec![0.0, 1.0], vec!["x".into()], vec![vec![1.0, f64::NAN]]);
        assert!(matches!(err, Err(Error::NonFinite { index: 1, .. })));
        let err = TimeSeries::new(
            vec![0.0],
            vec!["x".into(), "x".into()],
            vec![vec![1.0], vec![2.0]],
        );
        assert!(matches!(err, Err(Error::DuplicateColumn(_))));
    }

    #[test]
    fn select_slice_and_resample() {
        let s = series();
        let b = s.select(&["b"]).unwrap();
        assert_eq!(b.names(), &["b".to_string()]);
        let part = s.slice_time(0.1, 0.2);
        assert_eq!(part.len(), 11);
        let r = s.resample_uniform(250.0).unwrap();
        assert_relative_eq!(r.sample_rate().unwrap(), 250.0, epsilon = 1e-6);
        // A straight line is reproduced exactly.
        for (t, v) in r.time().iter().zip(r.column("b").unwrap()) {
            assert_relative_eq!(*v, t * 100.0, epsilon = 1e-9);
        }
        assert!(matches!(
            s.resample_at(&[0.0, 1.0]),
            Err(Error::OutOfSpan { .. })
        ));
    }

    #[test]
    fn degrees_to_radians() {
        let mut s = series();
        s.set_unit(1, Unit::Degree);
        let r = s.to_radians();
        assert_eq!(r.unit(1), Unit::Radian);
        assert_relative_eq!(r.column("b").unwrap()[10], 10f64.to_radians());
        assert_eq!(r.column("a").unwrap(), s.column("a").unwrap());
    }
}
