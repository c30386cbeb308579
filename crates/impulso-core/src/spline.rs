//! One-dimensional interpolating cubic splines.
//!
//! One implementation serves every stage that interpolates: time normalisation and resampling
//! (not-a-knot, as MATLAB's `spline` and scipy's `CubicSpline`), the CEINMS force–length–velocity
//! curves (natural) and OpenSim's `SimmSpline` (the Forsythe–Malcolm–Moler end conditions).
//!
//! The spline is stored in piecewise-polynomial form: on `[x_i, x_{i+1}]`,
//! `S(x) = y_i + b_i·t + c_i·t² + d_i·t³` with `t = x − x_i`.
//!
//! ```
//! use impulso_core::spline::{CubicSpline, EndCondition};
//! let x = [0.0, 1.0, 2.0, 3.0];
//! let y = [0.0, 1.0, 8.0, 27.0]; // x³: a not-a-knot spline reproduces any cubic
//! let s = CubicSpline::new(&x, &y, EndCondition::NotAKnot).unwrap();
//! assert!((s.eval(1.5) - 3.375).abs() < 1e-12);
//! assert!((s.derivative(1.5) - 6.75).abs() < 1e-12);
//! ```

use crate::error::{Error, Result, ensure_finite};

/// How the two missing conditions of an interpolating cubic spline are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum EndCondition {
    /// Zero second derivative at both ends.
    Natural,
    /// Continuous third derivative at the second and the last-but-one knot (MATLAB `spline`,
    /// scipy `CubicSpline` default). Reproduces cubics exactly.
    NotAKnot,
    /// Forsythe, Malcolm & Moler (1977): the third derivative at each end equals that of the
    /// cubic through the four end points. OpenSim's `SimmSpline` uses it.
    ForsytheMalcolmMoler,
}

/// What the spline returns outside `[x_0, x_n]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Extrapolation {
    /// Continue the end cubic (scipy's `extrapolate=True`).
    Cubic,
    /// Continue along the tangent at the end knot.
    Linear,
    /// Hold the end value (derivative zero).
    Constant,
}

/// An interpolating cubic spline through `(x_i, y_i)`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    extrapolation: Extrapolation,
}

impl CubicSpline {
    /// Fits the spline. `x` must be strictly increasing, both finite, at least 2 points.
    /// Extrapolation defaults to [`Extrapolation::Cubic`].
    pub fn new(x: &[f64], y: &[f64], end: EndCondition) -> Result<Self> {
        if x.len() != y.len() {
            return Err(Error::LengthMismatch {
                what: "spline ordinates".into(),
                expected: x.len(),
                found: y.len(),
            });
        }
        if x.len() < 2 {
            return Err(Error::TooShort {
                what: "a cubic spline".into(),
                needed: 2,
                got: x.len(),
            });
        }
        ensure_finite("spline abscissae", x)?;
        ensure_finite("spline ordinates", y)?;
        for i in 1..x.len() {
            if x[i] <= x[i - 1] {
                return Err(Error::TimeNotIncreasing {
                    index: i,
                    previous: x[i - 1],
                    next: x[i],
                });
            }
        }
        let (b, c, d) = match end {
            EndCondition::ForsytheMalcolmMoler => fmm_coefficients(x, y),
            EndCondition::Natural | EndCondition::NotAKnot => {
                let m = second_derivatives(x, y, end);
                from_second_derivatives(x, y, &m)
            }
        };
        Ok(CubicSpline {
            x: x.to_vec(),
            y: y.to_vec(),
            b,
            c,
            d,
            extrapolation: Extrapolation::Cubic,
        })
    }

    /// Sets the behaviour outside the knots.
    pub fn with_extrapolation(mut self, extrapolation: Extrapolation) -> Self {
        self.extrapolation = extrapolation;
        self
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// The values at the knots.
    pub fn values(&self) -> &[f64] {
        &self.y
    }

    /// Polynomial coefficients `(b, c, d)` of every interval (the last entry continues the last
    /// interval beyond the final knot).
    pub fn coefficients(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.b, &self.c, &self.d)
    }

    fn interval(&self, x: f64) -> usize {
        let n = self.x.len();
        // Index i with x_i <= x < x_{i+1}, clamped to the first / last interval.
        let i = self.x.partition_point(|&xi| xi <= x);
        i.saturating_sub(1).min(n - 2)
    }

    /// Value at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_with_derivative(x).0
    }

    /// First derivative at `x`.
    pub fn derivative(&self, x: f64) -> f64 {
        self.eval_with_derivative(x).1
    }

    /// Second derivative at `x`.
    pub fn second_derivative(&self, x: f64) -> f64 {
        let n = self.x.len();
        if let Some(edge) = self.outside(x) {
            return match self.extrapolation {
                Extrapolation::Cubic => {
                    let i = if edge == 0 { 0 } else { n - 2 };
                    let t = x - self.x[i];
                    2.0 * self.c[i] + 6.0 * self.d[i] * t
                }
                _ => 0.0,
            };
        }
        let i = self.interval(x);
        let t = x - self.x[i];
        2.0 * self.c[i] + 6.0 * self.d[i] * t
    }

    /// `Some(0)` below the first knot, `Some(n − 1)` above the last, `None` inside.
    fn outside(&self, x: f64) -> Option<usize> {
        let n = self.x.len();
        if x < self.x[0] {
            Some(0)
        } else if x > self.x[n - 1] {
            Some(n - 1)
        } else {
            None
        }
    }

    /// Value and first derivative at `x`.
    pub fn eval_with_derivative(&self, x: f64) -> (f64, f64) {
        if let Some(edge) = self.outside(x) {
            match self.extrapolation {
                Extrapolation::Cubic => {}
                Extrapolation::Linear => {
                    let slope = self.end_slope(edge);
                    return (self.y[edge] + slope * (x - self.x[edge]), slope);
                }
                Extrapolation::Constant => return (self.y[edge], 0.0),
            }
        }
        let i = self.interval(x);
        let t = x - self.x[i];
        let (b, c, d) = (self.b[i], self.c[i], self.d[i]);
        (
            self.y[i] + t * (b + t * (c + t * d)),
            b + t * (2.0 * c + 3.0 * d * t),
        )
    }

    fn end_slope(&self, edge: usize) -> f64 {
        if edge == 0 {
            self.b[0]
        } else {
            let i = self.x.len() - 2;
            let t = self.x[i + 1] - self.x[i];
            self.b[i] + t * (2.0 * self.c[i] + 3.0 * self.d[i] * t)
        }
    }
}

/// Second derivatives at the knots for the natural and not-a-knot conditions (tridiagonal
/// system, solved by the Thomas algorithm).
fn second_derivatives(x: &[f64], y: &[f64], end: EndCondition) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if n == 2 {
        return vec![0.0; 2];
    }
    if n == 3 && end == EndCondition::NotAKnot {
        // One cubic through three points with a continuous third derivative: the parabola.
        let m = 2.0 * (slope[1] - slope[0]) / (h[0] + h[1]);
        return vec![m; 3];
    }
    // Unknowns M_1..M_{n-2}.
    let k = n - 2;
    let mut sub = vec![0.0; k];
    let mut diag = vec![0.0; k];
    let mut sup = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for j in 0..k {
        let i = j + 1;
        sub[j] = h[i - 1];
        diag[j] = 2.0 * (h[i - 1] + h[i]);
        sup[j] = h[i];
        rhs[j] = 6.0 * (slope[i] - slope[i - 1]);
    }
    if end == EndCondition::NotAKnot {
        // M_0 = ((h0 + h1) M_1 − h0 M_2) / h1 substituted into the first row,
        // M_{n−1} = ((h_{n−2} + h_{n−3}) M_{n−2} − h_{n−2} M_{n−3}) / h_{n−3} into the last.
        let (h0, h1) = (h[0], h[1]);
        diag[0] += h0 * (h0 + h1) / h1;
        sup[0] -= h0 * h0 / h1;
        let (ha, hb) = (h[n - 2], h[n - 3]);
        diag[k - 1] += ha * (ha + hb) / hb;
        sub[k - 1] -= ha * ha / hb;
    }
    let inner = thomas(&sub, &diag, &sup, &rhs);
    let mut m = vec![0.0; n];
    m[1..n - 1].copy_from_slice(&inner);
    if end == EndCondition::NotAKnot {
        m[0] = ((h[0] + h[1]) * m[1] - h[0] * m[2]) / h[1];
        m[n - 1] = ((h[n - 2] + h[n - 3]) * m[n - 2] - h[n - 2] * m[n - 3]) / h[n - 3];
    }
    m
}

/// Solves a tridiagonal system (`sub[0]` and `sup[k-1]` unused).
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let k = diag.len();
    let mut c = vec![0.0; k];
    let mut d = vec![0.0; k];
    c[0] = sup[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for i in 1..k {
        let denom = diag[i] - sub[i] * c[i - 1];
        c[i] = sup[i] / denom;
        d[i] = (rhs[i] - sub[i] * d[i - 1]) / denom;
    }
    let mut out = vec![0.0; k];
    out[k - 1] = d[k - 1];
    for i in (0..k - 1).rev() {
        out[i] = d[i] - c[i] * out[i + 1];
    }
    out
}

fn from_second_derivatives(x: &[f64], y: &[f64], m: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 0..n - 1 {
        let h = x[i + 1] - x[i];
        b[i] = (y[i + 1] - y[i]) / h - h * (2.0 * m[i] + m[i + 1]) / 6.0;
        c[i] = m[i] / 2.0;
        d[i] = (m[i + 1] - m[i]) / (6.0 * h);
    }
    let h = x[n - 1] - x[n - 2];
    b[n - 1] = b[n - 2] + h * (2.0 * c[n - 2] + 3.0 * d[n - 2] * h);
    c[n - 1] = m[n - 1] / 2.0;
    d[n - 1] = d[n - 2];
    (b, c, d)
}

/// The Forsythe–Malcolm–Moler `spline` routine (Computer Methods for Mathematical
/// Computations, 1977), as used by OpenSim's `SimmSpline`.
fn fmm_coefficients(x: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    fmm_coefficients_into(x, y, &mut b, &mut c, &mut d);
    (b, c, d)
}

/// The Forsythe–Malcolm–Moler coefficients of the spline through `(x, y)` written into `b`,
/// `c`, `d` (the linear, quadratic and cubic coefficient of each knot's piece; all of
/// `x.len()`), allocating nothing: the routine of [`EndCondition::ForsytheMalcolmMoler`],
/// for callers with their own buffers (e.g. a sliding window). Two points give the chord;
/// three, a spline without the end correction (as the routine and CEINMS do). `x` must be
/// strictly increasing with at least two points, and the slices of one length (unchecked:
/// [`CubicSpline::new`] is the checked form).
pub fn fmm_coefficients_into(x: &[f64], y: &[f64], b: &mut [f64], c: &mut [f64], d: &mut [f64]) {
    let n = x.len();
    b.fill(0.0);
    c.fill(0.0);
    d.fill(0.0);
    if n < 3 {
        let slope = (y[1] - y[0]) / (x[1] - x[0]);
        b[0] = slope;
        b[1] = slope;
        return;
    }
    let last = n - 1;
    // Tridiagonal system: b = diagonal, d = off-diagonal, c = right-hand side.
    d[0] = x[1] - x[0];
    c[1] = (y[1] - y[0]) / d[0];
    for i in 1..last {
        d[i] = x[i + 1] - x[i];
        b[i] = 2.0 * (d[i - 1] + d[i]);
        c[i + 1] = (y[i + 1] - y[i]) / d[i];
        c[i] = c[i + 1] - c[i];
    }
    // End conditions: third derivatives from divided differences.
    b[0] = -d[0];
    b[last] = -d[n - 2];
    c[0] = 0.0;
    c[last] = 0.0;
    if n > 3 {
        c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0]);
        c[last] = c[n - 2] / (x[last] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4]);
        c[0] = c[0] * d[0] * d[0] / (x[3] - x[0]);
        c[last] = -c[last] * d[n - 2] * d[n - 2] / (x[last] - x[n - 4]);
    }
    // Forward elimination.
    for i in 1..n {
        let t = d[i - 1] / b[i - 1];
        b[i] -= t * d[i - 1];
        c[i] -= t * c[i - 1];
    }
    // Back substitution.
    c[last] /= b[last];
    for i in (0..last).rev() {
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
    }
    // Polynomial coefficients.
    b[last] = (y[last] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[last]);
    for i in 0..last {
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
        d[i] = (c[i + 1] - c[i]) / d[i];
        c[i] *= 3.0;
    }
    c[last] *= 3.0;
    d[last] = d[n - 2];
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn knots() -> (Vec<f64>, Vec<f64>) {
        let x = vec![0.0, 0.7, 1.1, 2.0, 3.5, 4.0];
        let y = x.iter().map(|v: &f64| v.sin()).collect();
        (x, y)
    }

    #[test]
    fn interpolates_knots_for_every_end_condition() {
        let (x, y) = knots();
        for end in [
            EndCondition::Natural,
            EndCondition::NotAKnot,
            EndCondition::ForsytheMalcolmMoler,
        ] {
            let s = CubicSpline::new(&x, &y, end).unwrap();
            for (xi, yi) in x.iter().zip(&y) {
                assert_relative_eq!(s.eval(*xi), *yi, epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn natural_has_zero_end_curvature() {
        let (x, y) = knots();
        let s = CubicSpline::new(&x, &y, EndCondition::Natural).unwrap();
        assert!(s.second_derivative(0.0).abs() < 1e-12);
        assert!(s.second_derivative(4.0).abs() < 1e-12);
    }

    #[test]
    fn not_a_knot_and_fmm_reproduce_cubics() {
        let x = [-1.0, 0.0, 0.5, 2.0, 2.5, 4.0];
        let f = |v: f64| 2.0 * v * v * v - v * v + 0.5 * v - 3.0;
        let y: Vec<f64> = x.iter().map(|&v| f(v)).collect();
        for end in [EndCondition::NotAKnot, EndCondition::ForsytheMalcolmMoler] {
            let s = CubicSpline::new(&x, &y, end).unwrap();
            for t in [-0.7, 0.25, 1.3, 3.9] {
                assert_relative_eq!(s.eval(t), f(t), epsilon = 1e-10);
                assert_relative_eq!(
                    s.derivative(t),
                    6.0 * t * t - 2.0 * t + 0.5,
                    epsilon = 1e-10
                );
            }
        }
    }

    #[test]
    fn three_and_two_points() {
        let s =
            CubicSpline::new(&[0.0, 1.0, 3.0], &[0.0, 1.0, 9.0], EndCondition::NotAKnot).unwrap();
        assert_relative_eq!(s.eval(2.0), 4.0, epsilon = 1e-12);
        let s = CubicSpline::new(&[0.0, 2.0], &[1.0, 5.0], EndCondition::Natural).unwrap();
        assert_relative_eq!(s.eval(0.5), 2.0, epsilon = 1e-12);
        assert_relative_eq!(s.eval(3.0), 7.0, epsilon = 1e-12);
    }

    #[test]
    fn extrapolation_policies() {
        let (x, y) = knots();
        let s = CubicSpline::new(&x, &y, EndCondition::Natural)
            .unwrap()
            .with_extrapolation(Extrapolation::Constant);
        assert_eq!(s.eval(-1.0), y[0]);
        assert_eq!(s.derivative(10.0), 0.0);
        let s = s.with_extrapolation(Extrapolation::Linear);
        let slope = s.derivative(4.0);
        assert_relative_eq!(s.eval(5.0), y[5] + slope, epsilon = 1e-12);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(CubicSpline::new(&[0.0, 0.0], &[1.0, 2.0], EndCondition::Natural).is_err());
        assert!(CubicSpline::new(&[0.0, 1.0], &[1.0, f64::NAN], EndCondition::Natural).is_err());
        assert!(CubicSpline::new(&[0.0], &[1.0], EndCondition::Natural).is_err());
        assert!(CubicSpline::new(&[0.0, 1.0], &[1.0], EndCondition::Natural).is_err());
    }
}
