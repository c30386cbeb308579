//! Building V from envelope series: whole recordings, or stances cut out and time-normalised
//! (SPEC §2, §4), concatenated in the order they are added, with a record of where every
//! segment lies in the columns of V.
//!
//! ```
//! use impulso_core::{TimeSeries, events::Stance};
//! use impulso_nmf::segments::MatrixBuilder;
//! let emg = TimeSeries::uniform(0.0, 100.0, vec!["sol".into(), "ta".into()],
//!     vec![vec![0.5; 300], vec![0.25; 300]]).unwrap();
//! let mut builder = MatrixBuilder::new();
//! builder.add_stances("walk.sto", "walk", &emg,
//!     &[Stance { start: 0.2, end: 0.9 }, Stance { start: 1.3, end: 2.0 }], 101).unwrap();
//! let built = builder.build().unwrap();
//! assert_eq!(built.matrix.n_samples(), 202);
//! assert_eq!(built.segments[1].first_sample, 101);
//! ```

use impulso_core::{TimeSeries, events::Stance, normalize::time_normalize};

use crate::error::{NmfError, Result};
use crate::matrix::EnvelopeMatrix;

pub use impulso_core::Segment;

/// V and the segments it is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentedMatrix {
    /// The matrix of envelopes.
    pub matrix: EnvelopeMatrix,
    /// Its segments, in column order.
    pub segments: Vec<Segment>,
    /// Time of every column when V is one whole recording; `None` otherwise.
    pub time: Option<Vec<f64>>,
    /// How many values of the time-normalised stances the cubic spline took below zero (from
    /// non-negative samples) and were set to zero.
    pub clamped: usize,
    /// How many negative input samples were set to zero (only with
    /// [`MatrixBuilder::clip_negative`]).
    pub clipped: usize,
    /// The most negative input sample that was set to zero (0 when none was).
    pub most_negative: f64,
}

impl SegmentedMatrix {
    /// True when every segment is a time-normalised stance of the same number of points, which
    /// is then returned.
    pub fn stance_points(&self) -> Option<usize> {
        let first = self.segments.first()?;
        self.segments
            .iter()
            .all(|s| s.normalised && s.n_samples == first.n_samples)
            .then_some(first.n_samples)
    }
}

/// Collects segments of envelope series into V.
#[derive(Debug, Clone, Default)]
pub struct MatrixBuilder {
    groups: Vec<String>,
    rows: Vec<Vec<f64>>,
    segments: Vec<Segment>,
    time: Vec<f64>,
    clamped: usize,
    clip: bool,
    clipped: usize,
    most_negative: f64,
}

impl MatrixBuilder {
    /// An empty builder: a negative input sample is an error.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets negative input samples to zero instead of refusing them (zero-phase low-pass
    /// filters undershoot a little below zero after a burst); they are counted in
    /// [`SegmentedMatrix::clipped`].
    pub fn clip_negative(mut self, clip: bool) -> Self {
        self.clip = clip;
        self
    }

    /// Appends a whole recording.
    pub fn add_whole(&mut self, source: &str, trial: &str, envelopes: &TimeSeries) -> Result<()> {
        let series = self.check(source, envelopes)?;
        let (start_s, end_s) = series
            .span()
            .ok_or_else(|| NmfError::Empty(format!("{source}: the envelopes")))?;
        self.push(source, trial, start_s, end_s, &series, false);
        self.time.extend_from_slice(series.time());
        Ok(())
    }

    /// Appends each stance of a recording, time-normalised onto `points` samples; returns how
    /// many stances were added.
    pub fn add_stances(
        &mut self,
        source: &str,
        trial: &str,
        envelopes: &TimeSeries,
        stances: &[Stance],
        points: usize,
    ) -> Result<usize> {
        if stances.is_empty() {
            return Err(NmfError::Empty(format!("{source}: the list of stances")));
        }
        let series = self.check(source, envelopes)?;
        for &stance in stances {
            let cycle = time_normalize(&series, stance, points)?;
            let clamped = cycle.map_columns(|_, c| c.iter().map(|v| v.max(0.0)).collect())?;
            self.clamped += cycle
                .columns()
                .iter()
                .flatten()
                .filter(|v| **v < 0.0)
                .count();
            self.push(source, trial, stance.start, stance.end, &clamped, true);
        }
        Ok(stances.len())
    }

    /// The matrix and its segments.
    pub fn build(self) -> Result<SegmentedMatrix> {
        if self.segments.is_empty() {
            return Err(NmfError::Empty("the list of segments".into()));
        }
        let whole_file = self.segments.len() == 1 && !self.segments[0].normalised;
        Ok(SegmentedMatrix {
            matrix: EnvelopeMatrix::from_rows(self.groups, &self.rows)?,
            segments: self.segments,
            time: whole_file.then_some(self.time),
            clamped: self.clamped,
            clipped: self.clipped,
            most_negative: self.most_negative,
        })
    }

    /// Checks the groups against the first source (reordering by name when only the order
    /// differs) and that no value is negative.
    fn check(&mut self, source: &str, envelopes: &TimeSeries) -> Result<TimeSeries> {
        if envelopes.n_columns() == 0 || envelopes.is_empty() {
            return Err(NmfError::Empty(format!("{source}: the envelopes")));
        }
        let series = if self.segments.is_empty() {
            self.groups = envelopes.names().to_vec();
            self.rows = vec![Vec::new(); self.groups.len()];
            envelopes.clone()
        } else {
            let mut a: Vec<&String> = self.groups.iter().collect();
            let mut b: Vec<&String> = envelopes.names().iter().collect();
            a.sort();
            b.sort();
            if a != b {
                return Err(NmfError::ChannelMismatch {
                    source_name: source.into(),
                    expected: self.groups.join(", "),
                    found: envelopes.names().join(", "),
                });
            }
            envelopes.select(&self.groups)?
        };
        let mut negative = 0;
        for (name, column) in series.names().iter().zip(series.columns()) {
            if let Some(row) = column.iter().position(|v| *v < 0.0) {
                if !self.clip {
                    return Err(NmfError::Negative {
                        source_name: source.into(),
                        group: name.clone(),
                        row,
                        time: Some(series.time()[row]),
                        value: column[row],
                    });
                }
                for &v in column.iter().filter(|v| **v < 0.0) {
                    negative += 1;
                    self.most_negative = self.most_negative.min(v);
                }
            }
        }
        if negative == 0 {
            return Ok(series);
        }
        self.clipped += negative;
        Ok(series.map_columns(|_, c| c.iter().map(|v| v.max(0.0)).collect())?)
    }

    fn push(
        &mut self,
        source: &str,
        trial: &str,
        start_s: f64,
        end_s: f64,
        series: &TimeSeries,
        normalised: bool,
    ) {
        let first_sample = self.rows[0].len();
        for (row, column) in self.rows.iter_mut().zip(series.columns()) {
            row.extend_from_slice(column);
        }
        self.segments.push(Segment {
            source: source.into(),
            trial: trial.into(),
            start_s,
            end_s,
            first_sample,
            n_samples: series.len(),
            normalised,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(names: &[&str], values: Vec<Vec<f64>>) -> TimeSeries {
        TimeSeries::uniform(
            0.0,
            10.0,
            names.iter().map(|s| s.to_string()).collect(),
            values,
        )
        .unwrap()
    }

    #[test]
    fn whole_files_concatenate_and_reorder_by_name() {
        let mut b = MatrixBuilder::new();
        b.add_whole(
            "a.sto",
            "a",
            &series(&["x", "y"], vec![vec![1.0, 2.0], vec![3.0, 4.0]]),
        )
        .unwrap();
        b.add_whole(
            "b.sto",
            "b",
            &series(&["y", "x"], vec![vec![30.0], vec![10.0]]),
        )
        .unwrap();
        let built = b.build().unwrap();
        assert_eq!(built.matrix.row(0), vec![1.0, 2.0, 10.0]);
        assert_eq!(built.matrix.row(1), vec![3.0, 4.0, 30.0]);
        assert_eq!(built.segments[1].first_sample, 2);
        assert!(built.time.is_none());
        assert_eq!(built.stance_points(), None);
    }

    #[test]
    fn one_whole_file_keeps_its_time() {
        let mut b = MatrixBuilder::new();
        b.add_whole("a.sto", "a", &series(&["x"], vec![vec![1.0, 2.0, 3.0]]))
            .unwrap();
        let built = b.build().unwrap();
        assert_eq!(built.time.as_deref(), Some(&[0.0, 0.1, 0.2][..]));
        assert_eq!(built.segments[0].end_s, 0.2);
    }

    #[test]
    fn mismatched_channels_and_negative_values_are_located() {
        let mut b = MatrixBuilder::new();
        b.add_whole(
            "a.sto",
            "a",
            &series(&["x", "y"], vec![vec![1.0], vec![1.0]]),
        )
        .unwrap();
        let err = b
            .add_whole(
                "b.sto",
                "b",
                &series(&["x", "z"], vec![vec![1.0], vec![1.0]]),
            )
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("b.sto") && err.contains("x, z") && err.contains("x, y"),
            "{err}"
        );
        let err = b
            .add_whole(
                "c.sto",
                "c",
                &series(&["x", "y"], vec![vec![1.0, 2.0], vec![0.0, -1e-3]]),
            )
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.sto") && err.contains("'y'") && err.contains("data row 2"),
            "{err}"
        );
        assert!(err.contains("t = 0.1 s"), "{err}");
        assert!(MatrixBuilder::new().build().is_err());
        let mut clip = MatrixBuilder::new().clip_negative(true);
        clip.add_whole("c.sto", "c", &series(&["x"], vec![vec![1.0, -0.5, -0.25]]))
            .unwrap();
        let built = clip.build().unwrap();
        assert_eq!(built.matrix.row(0), vec![1.0, 0.0, 0.0]);
        assert_eq!((built.clipped, built.most_negative), (2, -0.5));
    }

    #[test]
    fn spline_overshoot_is_clamped_and_counted() {
        // A step from 0 to 1 makes the not-a-knot spline ring below zero.
        let mut x = vec![0.0; 40];
        for v in &mut x[20..] {
            *v = 1.0;
        }
        let mut b = MatrixBuilder::new();
        let s = series(&["x"], vec![x]);
        b.add_stances(
            "s.sto",
            "s",
            &s,
            &[Stance {
                start: 0.5,
                end: 3.5,
            }],
            101,
        )
        .unwrap();
        let built = b.build().unwrap();
        assert!(built.clamped > 0);
        assert!(built.matrix.row(0).iter().all(|v| *v >= 0.0));
        assert_eq!(built.stance_points(), Some(101));
    }
}
