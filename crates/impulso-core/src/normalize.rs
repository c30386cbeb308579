//! Time normalisation: a segment of a time series onto `n` points from 0 to 100 % (SPEC §2).
//!
//! Each column is interpolated with a not-a-knot cubic spline (MATLAB's `spline`, scipy's
//! `CubicSpline` default) through the samples around the segment, so the result does not depend
//! on how far the recording extends beyond it.
//!
//! ```
//! use impulso_core::{TimeSeries, events::Stance, normalize::time_normalize};
//! let s = TimeSeries::uniform(0.0, 100.0, vec!["x".into()],
//!     vec![(0..200).map(|i| i as f64 / 100.0).collect()]).unwrap();
//! let cycle = time_normalize(&s, Stance { start: 0.5, end: 1.5 }, 101).unwrap();
//! assert_eq!(cycle.len(), 101);
//! assert!((cycle.column("x").unwrap()[50] - 1.0).abs() < 1e-12);
//! assert_eq!(cycle.time()[100], 100.0);
//! ```

use crate::error::{Error, Result};
use crate::events::Stance;
use crate::series::TimeSeries;

/// Points of the paper's time normalisation (0, 1, …, 100 %).
pub const STANCE_POINTS: usize = 101;

/// Samples kept on either side of the segment for the spline.
const MARGIN: usize = 3;

/// The segment `[stance.start, stance.end]` of `series`, interpolated onto `n_points` equally
/// spaced instants. The time axis of the result holds the percentage of the segment (0–100).
pub fn time_normalize(series: &TimeSeries, stance: Stance, n_points: usize) -> Result<TimeSeries> {
    if n_points < 2 {
        return Err(Error::invalid("n_points", n_points, "must be at least 2"));
    }
    if stance.end.partial_cmp(&stance.start) != Some(std::cmp::Ordering::Greater) {
        return Err(Error::invalid(
            "stance",
            format!("[{}, {}]", stance.start, stance.end),
            "end must come after start",
        ));
    }
    let time = series.time();
    let (first, last) = series
        .span()
        .ok_or_else(|| Error::Empty("time series".into()))?;
    for t in [stance.start, stance.end] {
        if t < first - 1e-9 || t > last + 1e-9 {
            return Err(Error::OutOfSpan {
                time: t,
                start: first,
                end: last,
            });
        }
    }
    let a = time
        .partition_point(|&t| t < stance.start)
        .saturating_sub(MARGIN);
    let b = (time.partition_point(|&t| t <= stance.end) + MARGIN).min(time.len());
    let window = series.slice(a, b);
    let at: Vec<f64> = (0..n_points)
        .map(|i| stance.time_at(100.0 * i as f64 / (n_points - 1) as f64))
        .map(|t| t.clamp(first, last))
        .collect();
    let resampled = window.resample_at(&at)?;
    let percent = (0..n_points)
        .map(|i| 100.0 * i as f64 / (n_points - 1) as f64)
        .collect();
    TimeSeries::with_all(
        percent,
        resampled.names().to_vec(),
        resampled.units().to_vec(),
        resampled.columns().to_vec(),
    )
}

/// Normalises every stance of `series` and returns one series per stance.
pub fn normalize_stances(
    series: &TimeSeries,
    stances: &[Stance],
    n_points: usize,
) -> Result<Vec<TimeSeries>> {
    stances
        .iter()
        .map(|&s| time_normalize(series, s, n_points))
        .collect()
}
