//! Manal & Buchanan's (2003) piecewise non-linearity: logarithmic below a node, linear above
//! it, as CEINMS 0.9 builds it (`PiecewiseActivation::updateActivationParameters`).
//!
//! With shape factor `A ∈ (0, 0.12]` the node is `(x₀, y₀) = (0.3085 − A cos 45°,
//! 0.3085 + A cos 45°)` (CEINMS writes `cos 45°` as `0.7071`). Above `x₀` the activation is the
//! line through the node and `(1, 1)`, `a = m·u + c`; below, `a = α·ln(β·u + 1)`, with `β`
//! chosen so that the curve passes through the node (`β = (e^{y₀/α} − 1)/x₀`) and `α` so that
//! its slope there is `m`. `α` is found as CEINMS finds it — Newton's method from `α = 0.05`,
//! stopping at the first iterate that moves less than `10⁻⁴` and keeping the iterate *before*
//! that step — so that the curve is CEINMS's to the last digit, not only to `10⁻⁴`.

use crate::{ActivationError, Result};

/// The range of the piecewise shape factor `A`: `(0, 0.12]` (Manal & Buchanan 2003). Outside
/// it the node leaves the unit square's diagonal band and CEINMS's Newton solve diverges
/// (with `A = −0.5` it never converges and CEINMS 0.9 outputs zero activation below `x₀`).
pub const PIECEWISE_SHAPE_FACTOR_RANGE: (f64, f64) = (0.0, 0.12);

/// `cos 45°` as CEINMS writes it, four digits (not `FRAC_1_SQRT_2`: the node is CEINMS's).
#[allow(clippy::approx_constant)]
const COS_45: f64 = 0.7071;
/// The node's offset along the diagonal.
const NODE: f64 = 0.3085;
/// CEINMS's Newton start, step tolerance and iteration limit.
const NEWTON_START: f64 = 0.05;
const NEWTON_TOLERANCE: f64 = 1e-4;
const NEWTON_ITERATIONS: usize = 1000;

/// The coefficients of one piecewise curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiecewiseShape {
    /// Abscissa of the node `x₀`.
    pub x0: f64,
    /// Slope of the linear part `m`.
    pub slope: f64,
    /// Intercept of the linear part `c`.
    pub intercept: f64,
    /// `α` of the logarithmic part.
    pub log_scale: f64,
    /// `β` of the logarithmic part.
    pub log_rate: f64,
}

impl PiecewiseShape {
    /// The curve of shape factor `shape_factor` for `mtu` (named in the error): `A` must be in
    /// [`PIECEWISE_SHAPE_FACTOR_RANGE`], and the Newton solve for `α` must converge.
    pub fn new(mtu: &str, shape_factor: f64) -> Result<Self> {
        let (lo, hi) = PIECEWISE_SHAPE_FACTOR_RANGE;
        if !(shape_factor > lo && shape_factor <= hi) {
            return Err(ActivationError::InvalidParameter {
                mtu: mtu.to_string(),
                field: "shape_factor",
                value: shape_factor,
                range: "(0, 0.12] (piecewise activation)",
            });
        }
        let x0 = NODE - COS_45 * shape_factor;
        let y0 = NODE + COS_45 * shape_factor;
        let slope = (1.0 - y0) / (1.0 - x0);
        let intercept = y0 - slope * x0;
        let mut alpha = NEWTON_START;
        for _ in 0..NEWTON_ITERATIONS {
            let e = (y0 / alpha).exp();
            let beta = (e - 1.0) / x0;
            // Slope mismatch at the node and its derivative in α.
            let f = slope - alpha * beta / (beta * x0 + 1.0);
            let df = (-1.0 + (1.0 + y0 / alpha) / e) / x0;
            let next = alpha - f / df;
            if !next.is_finite() {
                break;
            }
            if (next - alpha).abs() < NEWTON_TOLERANCE {
                return Ok(PiecewiseShape {
                    x0,
                    slope,
                    intercept,
                    log_scale: alpha,
                    log_rate: beta,
                });
            }
            alpha = next;
        }
        Err(ActivationError::InvalidParameter {
            mtu: mtu.to_string(),
            field: "shape_factor",
            value: shape_factor,
            range: "(0, 0.12] with a convergent node solve (piecewise activation)",
        })
    }

    /// The activation at neural activation `u` (CEINMS's `updateActivation`).
    #[inline]
    pub fn eval(&self, u: f64) -> f64 {
        if u < self.x0 {
            let arg = self.log_rate * u + 1.0;
            if arg > 0.0 {
                self.log_scale * arg.ln()
            } else {
                0.0
            }
        } else {
            self.slope * u + self.intercept
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_in_value_and_slope_at_the_node() {
        for a in [1e-3, 0.01, 0.05, 0.1, 0.12] {
            let s = PiecewiseShape::new("m", a).unwrap();
            let below = s.eval(s.x0 * (1.0 - 1e-12));
            let above = s.eval(s.x0);
            assert!((below - above).abs() < 1e-9, "A = {a}: {below} vs {above}");
            // Slope of the log part at x0: αβ/(βx0 + 1), matched to Newton's tolerance.
            let log_slope = s.log_scale * s.log_rate / (s.log_rate * s.x0 + 1.0);
            assert!((log_slope - s.slope).abs() < 1e-3, "A = {a}");
            assert!((s.eval(1.0) - 1.0).abs() < 1e-12 && s.eval(0.0) == 0.0);
        }
    }

    #[test]
    fn out_of_range_shape_factors_are_refused_by_name() {
        for a in [-0.5, 0.0, 0.13, f64::NAN] {
            let err = PiecewiseShape::new("soleus_r", a).unwrap_err().to_string();
            assert!(
                err.contains("soleus_r") && err.contains("shape_factor"),
                "{err}"
            );
        }
    }
}
