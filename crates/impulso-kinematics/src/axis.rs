//! One dimension of a spline: a uniform grid over a joint angle and its cubic B-spline basis.
//!
//! An [`Axis`] spans `[lower, upper]` (radians) with `n` intervals of width `h = (upper −
//! lower)/n`, so `n + 1` nodes `lower + j·h` and `n + 3` basis functions `B_k`, `k = 0..n + 2`,
//! with the unnormalised uniform cubic B-spline of CEINMS-RT (SPEC §8):
//!
//! ```text
//! B(t) = 4 − 6t² + 3|t|³   for |t| < 1,   (2 − |t|)³   for 1 ≤ |t| < 2,   0 beyond,
//! B_k(q) = B((q − lower)/h − (k − 1)).
//! ```
//!
//! At any `q` exactly four of them are non-zero: in the cell `l = ⌊(q − lower)/h⌋` (the last
//! cell includes `upper`), with `t = (q − lower)/h − l ∈ [0, 1]` and `s = 1 − t`,
//! `B_l = s³`, `B_{l+1} = 4 − 6t² + 3t³`, `B_{l+2} = 4 − 6s² + 3s³`, `B_{l+3} = t³`
//! (they sum to 6). [`Axis::basis`] returns these four values and their derivatives with
//! respect to `q`, and clamps `q` into the axis, saying so.

use crate::error::{KinematicsError, Result};

/// The largest number of intervals accepted on one axis.
pub const MAX_INTERVALS: usize = 1000;

/// A uniform grid on one joint angle (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "AxisFields", into = "AxisFields")
)]
pub struct Axis {
    lower: f64,
    upper: f64,
    intervals: usize,
    inv_step: f64,
}

/// The serialised fields of an [`Axis`] (validated on reading).
#[cfg(feature = "serde")]
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
struct AxisFields {
    lower: f64,
    upper: f64,
    intervals: usize,
}

#[cfg(feature = "serde")]
impl TryFrom<AxisFields> for Axis {
    type Error = KinematicsError;
    fn try_from(f: AxisFields) -> Result<Self> {
        Axis::new(f.lower, f.upper, f.intervals)
    }
}

#[cfg(feature = "serde")]
impl From<Axis> for AxisFields {
    fn from(a: Axis) -> Self {
        AxisFields {
            lower: a.lower,
            upper: a.upper,
            intervals: a.intervals,
        }
    }
}

/// Where a coordinate was relative to its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Clamp {
    /// Inside `[lower, upper]`: evaluated as given.
    Inside,
    /// Below `lower`: evaluated at `lower`.
    Below,
    /// Above `upper`: evaluated at `upper`.
    Above,
}

/// The four non-zero basis functions of an axis at one coordinate value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Basis {
    /// Index of the first non-zero function (the cell `l`); the others are `l + 1 ..= l + 3`.
    pub first: usize,
    /// `B_{l+j}(q)`, `j = 0..4`.
    pub value: [f64; 4],
    /// `dB_{l+j}/dq` (per radian).
    pub slope: [f64; 4],
    /// Whether `q` was clamped into the axis.
    pub clamp: Clamp,
}

impl Axis {
    /// An axis over `[lower, upper]` radians with `intervals` uniform intervals. Both bounds
    /// finite, `lower < upper`, `1 ≤ intervals ≤ MAX_INTERVALS`.
    pub fn new(lower: f64, upper: f64, intervals: usize) -> Result<Self> {
        if !lower.is_finite() || !upper.is_finite() || lower >= upper {
            return Err(KinematicsError::invalid(
                "axis bounds",
                format!("[{lower}, {upper}]"),
                "need finite bounds with lower < upper (radians)",
            ));
        }
        if !(1..=MAX_INTERVALS).contains(&intervals) {
            return Err(KinematicsError::invalid(
                "axis intervals",
                intervals,
                format!("valid range 1..={MAX_INTERVALS}"),
            ));
        }
        Ok(Axis {
            lower,
            upper,
            intervals,
            inv_step: intervals as f64 / (upper - lower),
        })
    }

    /// Lower bound, radians.
    pub fn lower(&self) -> f64 {
        self.lower
    }

    /// Upper bound, radians.
    pub fn upper(&self) -> f64 {
        self.upper
    }

    /// Number of intervals `n`.
    pub fn intervals(&self) -> usize {
        self.intervals
    }

    /// Node spacing `h`, radians.
    pub fn step(&self) -> f64 {
        (self.upper - self.lower) / self.intervals as f64
    }

    /// Number of basis functions (coefficients along this axis), `n + 3`.
    pub fn n_coefficients(&self) -> usize {
        self.intervals + 3
    }

    /// Number of nodes, `n + 1`.
    pub fn n_nodes(&self) -> usize {
        self.intervals + 1
    }

    /// Node `j` (`0 ≤ j ≤ n`): `lower + j·h`; node `n` is exactly `upper`.
    pub fn node(&self, j: usize) -> f64 {
        if j >= self.intervals {
            self.upper
        } else {
            self.lower + j as f64 * self.step()
        }
    }

    /// The nodes, in order.
    pub fn nodes(&self) -> Vec<f64> {
        (0..=self.intervals).map(|j| self.node(j)).collect()
    }

    /// `q` clamped into `[lower, upper]`, and whether it had to be.
    pub fn clamp(&self, q: f64) -> (f64, Clamp) {
        if q < self.lower {
            (self.lower, Clamp::Below)
        } else if q > self.upper {
            (self.upper, Clamp::Above)
        } else {
            (q, Clamp::Inside)
        }
    }

    /// The four non-zero basis functions at `q` (clamped into the axis) and their slopes.
    /// `q` must be finite (the callers check poses first).
    #[inline]
    pub fn basis(&self, q: f64) -> Basis {
        let (x, clamp) = self.clamp(q);
        let u = (x - self.lower) * self.inv_step;
        // `u` is in [0, n]; the last cell [n − 1, n] includes u = n.
        // `as` truncates, which is the floor of a non-negative `u` (below 2³²: at most
        // `MAX_INTERVALS`; `u32` converts in fewer instructions than `usize`).
        let first = (u as u32 as usize).min(self.intervals - 1);
        let t = u - first as f64;
        let s = 1.0 - t;
        let (t2, s2) = (t * t, s * s);
        let value = [
            s2 * s,
            4.0 - 6.0 * t2 + 3.0 * t2 * t,
            4.0 - 6.0 * s2 + 3.0 * s2 * s,
            t2 * t,
        ];
        let k = self.inv_step;
        let slope = [
            -3.0 * s2 * k,
            (-12.0 * t + 9.0 * t2) * k,
            (12.0 * s - 9.0 * s2) * k,
            3.0 * t2 * k,
        ];
        Basis {
            first,
            value,
            slope,
            clamp,
        }
    }
}

/// The unnormalised cubic B-spline `B(t)` of SPEC §8 (for tests and documentation; the
/// evaluation uses the per-cell polynomials of [`Axis::basis`]).
pub fn cubic_bspline(t: f64) -> f64 {
    let a = t.abs();
    if a < 1.0 {
        4.0 - 6.0 * a * a + 3.0 * a * a * a
    } else if a < 2.0 {
        (2.0 - a).powi(3)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_matches_the_spec_formula_and_sums_to_six() {
        let axis = Axis::new(-1.2, 0.7, 7).unwrap();
        let h = axis.step();
        for i in 0..=200 {
            let q = -1.2 + 1.9 * i as f64 / 200.0;
            let b = axis.basis(q);
            assert_eq!(b.clamp, Clamp::Inside);
            assert!((b.value.iter().sum::<f64>() - 6.0).abs() < 1e-12);
            assert!(b.slope.iter().sum::<f64>().abs() < 1e-10);
            for k in 0..axis.n_coefficients() {
                let expected = cubic_bspline((q + 1.2) / h - (k as f64 - 1.0));
                let got = if (b.first..b.first + 4).contains(&k) {
                    b.value[k - b.first]
                } else {
                    0.0
                };
                assert!(
                    (got - expected).abs() < 1e-12,
                    "q {q} k {k}: {got} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn slopes_are_derivatives() {
        let axis = Axis::new(0.0, 2.0, 5).unwrap();
        let e = 1e-6;
        for q in [0.1, 0.43, 0.77, 1.234, 1.9] {
            let (lo, hi, mid) = (axis.basis(q - e), axis.basis(q + e), axis.basis(q));
            assert_eq!(lo.first, hi.first);
            for j in 0..4 {
                let fd = (hi.value[j] - lo.value[j]) / (2.0 * e);
                assert!((fd - mid.slope[j]).abs() < 1e-6, "{fd} {}", mid.slope[j]);
            }
        }
    }

    #[test]
    fn clamps_and_says_so() {
        let axis = Axis::new(-1.0, 1.0, 4).unwrap();
        assert_eq!(axis.basis(-3.0).clamp, Clamp::Below);
        assert_eq!(axis.basis(1.5).clamp, Clamp::Above);
        assert_eq!(axis.basis(1.5).value, axis.basis(1.0).value);
        assert_eq!(axis.basis(1.0).first, 3);
        assert_eq!(axis.node(4), 1.0);
    }

    #[test]
    fn invalid_axes_are_rejected() {
        assert!(Axis::new(1.0, 1.0, 3).is_err());
        assert!(Axis::new(0.0, f64::NAN, 3).is_err());
        assert!(Axis::new(0.0, 1.0, 0).is_err());
        let err = Axis::new(0.0, 1.0, 5000).unwrap_err().to_string();
        assert!(err.contains("intervals"), "{err}");
    }
}
