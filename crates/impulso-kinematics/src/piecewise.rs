//! Splines in pieces, split at the angles where a path changes (conditional path points).
//!
//! A `ConditionalPathPoint` joins or leaves a path when its coordinate crosses the ends of its
//! range (OpenSim widens the range by 1e-5 rad). Unless the point lies on the straight line of
//! its neighbours, the length *jumps* there (gait2392: 0.36 mm for med_gas_r at knee −45°) and
//! the moment arm jumps too. A smooth spline through such a step rings over about one interval
//! on each side: half the step in length, and a spurious slope of about step/h in moment arm
//! (1–2 mm with 15° intervals). So a spline may be split at such angles: the box of the MTU is
//! cut along a DOF at *break* angles into pieces, each piece is a smooth [`TensorSpline`] of its
//! own (fitted to samples taken on its side of the break), and evaluation picks the piece that
//! contains the pose: the jump is then reproduced where OpenSim has it, and nowhere else.
//!
//! Pieces tile the box as a grid: `counts[i]` pieces along axis `i`, stored with axis 0
//! fastest, neighbours sharing their bound exactly. A pose on a break belongs to the piece
//! above it.

use crate::axis::Axis;
use crate::error::{KinematicsError, Result, ensure_finite};
use crate::tensor::{MAX_DIMS, TensorSpline};

/// A spline made of tensor-product pieces that tile its box (one piece: no break).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "PiecewiseFields", into = "PiecewiseFields")
)]
pub struct PiecewiseSpline {
    counts: Vec<usize>,
    pieces: Vec<TensorSpline>,
    breaks: Vec<Vec<f64>>,
}

#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
struct PiecewiseFields {
    counts: Vec<usize>,
    pieces: Vec<TensorSpline>,
}

#[cfg(feature = "serde")]
impl TryFrom<PiecewiseFields> for PiecewiseSpline {
    type Error = KinematicsError;
    fn try_from(f: PiecewiseFields) -> Result<Self> {
        PiecewiseSpline::new(f.counts, f.pieces)
    }
}

#[cfg(feature = "serde")]
impl From<PiecewiseSpline> for PiecewiseFields {
    fn from(s: PiecewiseSpline) -> Self {
        PiecewiseFields {
            counts: s.counts,
            pieces: s.pieces,
        }
    }
}

impl From<TensorSpline> for PiecewiseSpline {
    fn from(spline: TensorSpline) -> Self {
        PiecewiseSpline {
            counts: vec![1; spline.dims()],
            breaks: vec![Vec::new(); spline.dims()],
            pieces: vec![spline],
        }
    }
}

/// Index along each axis of piece `flat` (axis 0 fastest).
pub(crate) fn piece_position(counts: &[usize], flat: usize) -> [usize; MAX_DIMS] {
    let mut at = [0; MAX_DIMS];
    let mut rest = flat;
    for (i, &c) in counts.iter().enumerate() {
        at[i] = rest % c;
        rest /= c;
    }
    at
}

/// One sub-interval of a split axis: its axis and whether its lower and upper bounds are
/// breaks (rather than bounds of the whole axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SubAxis {
    pub axis: Axis,
    pub lower_is_break: bool,
    pub upper_is_break: bool,
}

/// Splits `axis` at the `cuts` strictly inside it (others ignored) into sub-axes whose interval
/// counts are in proportion to their widths, at least `min_intervals` each; no cut: the axis.
pub(crate) fn split_axis(axis: Axis, cuts: &[f64], min_intervals: usize) -> Result<Vec<SubAxis>> {
    let (lo, hi) = (axis.lower(), axis.upper());
    let mut inner: Vec<f64> = cuts
        .iter()
        .copied()
        .filter(|&b| b > lo + 1e-6 && b < hi - 1e-6)
        .collect();
    inner.sort_by(f64::total_cmp);
    inner.dedup();
    if inner.is_empty() {
        return Ok(vec![SubAxis {
            axis,
            lower_is_break: false,
            upper_is_break: false,
        }]);
    }
    let mut bounds = vec![lo];
    bounds.extend(inner);
    bounds.push(hi);
    (0..bounds.len() - 1)
        .map(|k| {
            let (a, b) = (bounds[k], bounds[k + 1]);
            let share = (axis.intervals() as f64 * (b - a) / (hi - lo)).ceil() as usize;
            Ok(SubAxis {
                axis: Axis::new(a, b, share.max(min_intervals))?,
                lower_is_break: k > 0,
                upper_is_break: k + 2 < bounds.len(),
            })
        })
        .collect()
}

/// The pieces of a tiling from the sub-axes of each axis: the counts per axis and, per piece
/// (axis 0 fastest), its sub-axis along each axis.
pub(crate) fn tile(per_axis: &[Vec<SubAxis>]) -> (Vec<usize>, Vec<Vec<SubAxis>>) {
    let counts: Vec<usize> = per_axis.iter().map(Vec::len).collect();
    let pieces = (0..counts.iter().product())
        .map(|flat| {
            let at = piece_position(&counts, flat);
            per_axis
                .iter()
                .enumerate()
                .map(|(i, subs)| subs[at[i]])
                .collect()
        })
        .collect();
    (counts, pieces)
}

/// Index of the piece containing `q` given the breaks of each axis and the counts: a pose on a
/// break belongs to the piece above it.
pub(crate) fn locate(breaks: &[Vec<f64>], counts: &[usize], q: &[f64]) -> usize {
    let mut flat = 0;
    let mut stride = 1;
    for (i, b) in breaks.iter().enumerate() {
        flat += stride * b.iter().filter(|&&x| q[i] >= x).count();
        stride *= counts[i];
    }
    flat
}

impl PiecewiseSpline {
    /// Pieces tiling a box: `counts[i] ≥ 1` along axis `i`, `Π counts` pieces with axis 0
    /// fastest; all pieces have the same DOFs, and along each axis the pieces in one slab share
    /// their bounds, each slab starting exactly where the previous one ends.
    pub fn new(counts: Vec<usize>, pieces: Vec<TensorSpline>) -> Result<Self> {
        let dims = counts.len();
        let invalid = |reason: String| {
            KinematicsError::invalid("spline pieces", format!("counts {counts:?}"), reason)
        };
        if counts.contains(&0) || counts.iter().product::<usize>() != pieces.len() {
            return Err(invalid(format!(
                "{} pieces do not tile a grid of that shape",
                pieces.len()
            )));
        }
        if pieces.iter().any(|p| p.dims() != dims) {
            return Err(invalid(format!("every piece must have {dims} axes")));
        }
        let mut breaks = vec![Vec::new(); dims];
        for (i, axis_breaks) in breaks.iter_mut().enumerate() {
            // Bounds of slab k along axis i, from the first piece of the slab.
            let mut bounds = vec![(f64::NAN, f64::NAN); counts[i]];
            for (flat, p) in pieces.iter().enumerate() {
                let k = piece_position(&counts, flat)[i];
                let b = (p.axes()[i].lower(), p.axes()[i].upper());
                if bounds[k].0.is_nan() {
                    bounds[k] = b;
                } else if bounds[k] != b {
                    return Err(invalid(format!(
                        "pieces of slab {k} along axis {i} have different bounds"
                    )));
                }
            }
            for k in 1..counts[i] {
                if bounds[k].0 != bounds[k - 1].1 {
                    return Err(invalid(format!(
                        "slab {k} along axis {i} does not start where slab {} ends",
                        k - 1
                    )));
                }
                axis_breaks.push(bounds[k].0);
            }
        }
        Ok(PiecewiseSpline {
            counts,
            pieces,
            breaks,
        })
    }

    /// Number of axes.
    pub fn dims(&self) -> usize {
        self.counts.len()
    }

    /// Pieces along each axis.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// The pieces (axis 0 fastest).
    pub fn pieces(&self) -> &[TensorSpline] {
        &self.pieces
    }

    /// The break angles along axis `i` (increasing; empty when the axis is not split).
    ///
    /// # Panics
    ///
    /// If `i` is not below the number of axes.
    pub fn breaks(&self, i: usize) -> &[f64] {
        &self.breaks[i]
    }

    /// Lower bound of the whole box along axis `i`.
    ///
    /// # Panics
    ///
    /// If `i` is not below the number of axes.
    pub fn lower(&self, i: usize) -> f64 {
        self.pieces[0].axes()[i].lower()
    }

    /// Upper bound of the whole box along axis `i`.
    ///
    /// # Panics
    ///
    /// If `i` is not below the number of axes.
    pub fn upper(&self, i: usize) -> f64 {
        self.pieces[self.pieces.len() - 1].axes()[i].upper()
    }

    /// Total number of coefficients.
    pub fn n_coefficients(&self) -> usize {
        self.pieces.iter().map(|p| p.coefficients().len()).sum()
    }

    /// Value at `q` (clamped into the box) and its gradient into `gradient[..dims]`; the flag is
    /// true when some angle was clamped.
    pub fn evaluate(&self, q: &[f64], gradient: &mut [f64]) -> Result<(f64, bool)> {
        let dims = self.dims();
        if q.len() < dims {
            return Err(KinematicsError::LengthMismatch {
                what: "angles".into(),
                expected: dims,
                found: q.len(),
            });
        }
        let mut inside = [0.0; MAX_DIMS];
        let mut clamped = false;
        for i in 0..dims {
            ensure_finite(q[i], || format!("angle of axis {i}"))?;
            let (lo, hi) = (self.lower(i), self.upper(i));
            inside[i] = q[i].clamp(lo, hi);
            clamped |= q[i] < lo || q[i] > hi;
        }
        let piece = &self.pieces[locate(&self.breaks, &self.counts, &inside[..dims])];
        let (v, _) = piece.evaluate(&inside[..dims], gradient)?;
        Ok((v, clamped))
    }
}
