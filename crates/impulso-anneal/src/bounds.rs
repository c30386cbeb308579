//! The box a search is confined to.

use serde::{Deserialize, Serialize};

use crate::error::{AnnealError, Result};

/// Lower and upper bounds of every coordinate, `lower[i] < upper[i]`, both finite.
///
/// ```
/// use impulso_anneal::Bounds;
/// let b = Bounds::new(vec![0.0, -1.0], vec![1.0, 1.0]).unwrap();
/// assert_eq!(b.len(), 2);
/// assert!(b.contains(&[0.5, 0.0]));
/// assert!(Bounds::new(vec![1.0], vec![0.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawBounds")]
pub struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

#[derive(Deserialize)]
struct RawBounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl TryFrom<RawBounds> for Bounds {
    type Error = AnnealError;
    fn try_from(raw: RawBounds) -> Result<Self> {
        Bounds::new(raw.lower, raw.upper)
    }
}

impl Bounds {
    /// Checked bounds: as many lower as upper bounds, at least one coordinate, every pair finite
    /// with `lower < upper` (a coordinate that cannot move belongs outside the problem).
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self> {
        if lower.len() != upper.len() {
            return Err(AnnealError::DimensionMismatch {
                what: "upper bounds",
                expected: lower.len(),
                found: upper.len(),
            });
        }
        if lower.is_empty() {
            return Err(AnnealError::setting(
                "bounds",
                "[]",
                "at least one coordinate is needed",
            ));
        }
        for (coordinate, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            let reason = if !(lo.is_finite() && hi.is_finite()) {
                Some("both bounds must be finite")
            } else if lo >= hi {
                Some("the lower bound must be below the upper bound")
            } else if !(hi - lo).is_finite() {
                Some("the range overflows")
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(AnnealError::InvalidBounds {
                    coordinate,
                    lower: lo,
                    upper: hi,
                    reason,
                });
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Always false: bounds have at least one coordinate.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// `upper[i] − lower[i]`.
    pub fn range(&self, i: usize) -> f64 {
        self.upper[i] - self.lower[i]
    }

    /// True when every coordinate of `x` is within its bounds (inclusive).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.len()
            && x.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(v, (lo, hi))| (lo..=hi).contains(&v))
    }

    /// Checks that `x` is a point of the box, with an error naming the first offending
    /// coordinate.
    pub fn check_point(&self, x: &[f64]) -> Result<()> {
        if x.len() != self.len() {
            return Err(AnnealError::DimensionMismatch {
                what: "starting point",
                expected: self.len(),
                found: x.len(),
            });
        }
        for (coordinate, &value) in x.iter().enumerate() {
            let (lower, upper) = (self.lower[coordinate], self.upper[coordinate]);
            if !(lower..=upper).contains(&value) {
                return Err(AnnealError::StartOutOfBounds {
                    coordinate,
                    value,
                    lower,
                    upper,
                });
            }
        }
        Ok(())
    }

    /// `x` moved onto the box, coordinate by coordinate.
    pub fn clamp_into(&self, x: &mut [f64]) {
        for ((v, lo), hi) in x.iter_mut().zip(&self.lower).zip(&self.upper) {
            *v = v.clamp(*lo, *hi);
        }
    }
}
