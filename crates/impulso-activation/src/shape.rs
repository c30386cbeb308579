//! The shape non-linearity `a = (e^{A·u} − 1)/(e^{A} − 1)` (Lloyd & Besier 2003, Eq. 2;
//! SPEC §6) and its linear limit `A → 0`.

/// Below this `|A|` the non-linearity is evaluated by its Taylor series in `A`; the truncation
/// error is below `|A|³/24 < 5·10⁻¹⁷`.
pub const TAYLOR_THRESHOLD: f64 = 1e-5;

/// Muscle activation from neural activation `u` with shape factor `A ≤ 0`.
///
/// `a(0) = 0`, `a(1) = 1` exactly, increasing in `u`; `A → 0` gives `a = u`. Computed as
/// `expm1(A·u)/expm1(A)` (no cancellation for small `A`), and for `|A| <` [`TAYLOR_THRESHOLD`]
/// as `u·(1 + A(u − 1)/2 + A²(2u − 1)(u − 1)/12)`, so `A = 0` divides by nothing.
///
/// ```
/// use impulso_activation::shape;
/// assert_eq!(shape(1.0, -0.5), 1.0);
/// assert_eq!(shape(0.3, 0.0), 0.3);
/// assert!(shape(0.3, -2.0) > 0.3); // A < 0 bends the curve above the diagonal
/// ```
#[inline]
pub fn shape(u: f64, shape_factor: f64) -> f64 {
    ExponentialShape::new(shape_factor).eval(u)
}

/// [`shape`] for one shape factor, its denominator `e^A − 1` computed once (the same
/// numbers: one `exp_m1` per sample instead of two).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ExponentialShape {
    a: f64,
    denominator: f64,
}

impl ExponentialShape {
    #[inline]
    pub(crate) fn new(shape_factor: f64) -> Self {
        ExponentialShape {
            a: shape_factor,
            denominator: shape_factor.exp_m1(),
        }
    }

    #[inline]
    pub(crate) fn eval(&self, u: f64) -> f64 {
        let a = self.a;
        if a.abs() < TAYLOR_THRESHOLD {
            u * (1.0 + a * (u - 1.0) / 2.0 + a * a * (2.0 * u - 1.0) * (u - 1.0) / 12.0)
        } else {
            (a * u).exp_m1() / self.denominator
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_points_and_linear_limit() {
        for a in [-2.999, -1.0, -0.5, -1e-3, -2e-5, -1e-5, -9.9e-6, -1e-9, 0.0] {
            assert_eq!(shape(0.0, a), 0.0);
            assert!((shape(1.0, a) - 1.0).abs() <= 1e-15, "A = {a}");
        }
        assert_eq!(shape(0.42, 0.0), 0.42);
    }

    #[test]
    fn taylor_branch_is_continuous_with_the_exact_form() {
        // Both sides of the threshold agree to rounding.
        for u in [0.05, 0.3, 0.7, 0.99] {
            let below = shape(u, -TAYLOR_THRESHOLD * (1.0 - 1e-9));
            let above = shape(u, -TAYLOR_THRESHOLD * (1.0 + 1e-9));
            assert!((below - above).abs() < 1e-14, "u = {u}: {below} vs {above}");
        }
    }

    #[test]
    fn matches_the_closed_form_away_from_zero() {
        // (exp(A u) − 1)/(exp(A) − 1) written directly, as CEINMS does.
        for (u, a) in [(0.25_f64, -0.5_f64), (0.8, -2.5), (0.01, -1.2)] {
            let direct = ((a * u).exp() - 1.0) / (a.exp() - 1.0);
            assert!((shape(u, a) - direct).abs() < 1e-15);
        }
    }
}
