//! Segmented quintic Bézier curves as OpenSim 4.6 builds and evaluates them
//! (`SegmentedQuinticBezierToolkit`, `SmoothSegmentedFunction`): each segment is a quintic
//! Bézier curve in the plane, `x(u)`, `y(u)` for `u ∈ [0, 1]`; a value at `x` is `y(u)` at the
//! `u` where `x(u) = x` (Newton's method to 100 ε in `x`, as OpenSim); beyond the first and last
//! control points the curve continues as straight lines with the given end slopes.

use crate::{HillError, Result};

/// Six control points of one quintic segment.
pub(crate) type Segment = ([f64; 6], [f64; 6]);

/// OpenSim's `scaleCurviness`: a curviness in `[0, 1]` mapped to `[0.1, 0.9]`.
pub(crate) fn scale_curviness(curviness: f64) -> f64 {
    0.1 + 0.8 * curviness
}

/// The corner between the line through `(x0, y0)` with slope `dydx0` and the line through
/// `(x1, y1)` with slope `dydx1`, rounded by a quintic whose inner control points sit at the
/// fraction `c` (a scaled curviness) of the way to the lines' intersection
/// (`calcQuinticBezierCornerControlPoints`). Fails when the lines do not make a C-shaped
/// corner between the two points.
pub(crate) fn corner(
    curve: &'static str,
    (x0, y0, dydx0): (f64, f64, f64),
    (x1, y1, dydx1): (f64, f64, f64),
    c: f64,
) -> Result<Segment> {
    let root_eps = f64::EPSILON.sqrt();
    let xc = if (dydx0 - dydx1).abs() > root_eps {
        (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    } else {
        (x1 + x0) / 2.0
    };
    let yc = (xc - x1) * dydx1 + y1;
    let a = (xc - x0).powi(2) + (yc - y0).powi(2);
    let b = (xc - x1).powi(2) + (yc - y1).powi(2);
    let d = (x1 - x0).powi(2) + (y1 - y0).powi(2);
    if !(d > a && d > b) {
        return Err(HillError::InvalidCurve {
            curve,
            reason: format!(
                "the corner between ({x0}, {y0}) and ({x1}, {y1}) is not C-shaped (its lines \
                 meet outside the span): check the curve's parameters"
            ),
        });
    }
    let x0m = x0 + c * (xc - x0);
    let y0m = y0 + c * (yc - y0);
    let x1m = x1 + c * (xc - x1);
    let y1m = y1 + c * (yc - y1);
    Ok(([x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]))
}

/// Binomial coefficients of degree 5.
const B5: [f64; 6] = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
/// Binomial coefficients of degree 4.
const B4: [f64; 5] = [1.0, 4.0, 6.0, 4.0, 1.0];

/// `p(u)` of one quintic coordinate.
#[inline]
fn value(p: &[f64; 6], u: f64) -> f64 {
    let v = 1.0 - u;
    let mut s = 0.0;
    for (k, pk) in p.iter().enumerate() {
        s += B5[k] * v.powi(5 - k as i32) * u.powi(k as i32) * pk;
    }
    s
}

/// `dp/du` of one quintic coordinate.
#[inline]
fn derivative(p: &[f64; 6], u: f64) -> f64 {
    let v = 1.0 - u;
    let mut s = 0.0;
    for k in 0..5 {
        s += B4[k] * v.powi(4 - k as i32) * u.powi(k as i32) * (p[k + 1] - p[k]);
    }
    5.0 * s
}

/// OpenSim's tolerance on `x(u) − x`: 100 ε.
const U_TOLERANCE: f64 = 100.0 * f64::EPSILON;

/// A curve of quintic segments with linear extensions.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BezierCurve {
    segments: Vec<Segment>,
    /// First and last abscissa, value and slope (the linear extensions).
    start: (f64, f64, f64),
    end: (f64, f64, f64),
}

impl BezierCurve {
    /// The segments (consecutive: each starts where the last ended) and the end slopes of the
    /// linear extensions.
    pub(crate) fn new(segments: Vec<Segment>, start_slope: f64, end_slope: f64) -> Self {
        let (fx, fy) = segments[0];
        let (lx, ly) = segments[segments.len() - 1];
        BezierCurve {
            start: (fx[0], fy[0], start_slope),
            end: (lx[5], ly[5], end_slope),
            segments,
        }
    }

    /// The value and slope at `x`.
    pub(crate) fn eval(&self, x: f64) -> (f64, f64) {
        let (x0, y0, s0) = self.start;
        let (x1, y1, s1) = self.end;
        if x < x0 {
            return (y0 + s0 * (x - x0), s0);
        }
        if x > x1 {
            return (y1 + s1 * (x - x1), s1);
        }
        let n = self.segments.len();
        let (px, py) = self
            .segments
            .iter()
            .find(|(px, _)| x >= px[0] && x < px[5])
            .unwrap_or(&self.segments[n - 1]);
        let u = solve_u(px, x);
        (value(py, u), derivative(py, u) / derivative(px, u))
    }
}

/// The `u` in `[0, 1]` where `x(u) = x`: Newton's method from the chord's guess, kept inside a
/// bracket that shrinks with every iterate (bisection when a step leaves it), to OpenSim's
/// tolerance or until the bracket cannot shrink.
fn solve_u(px: &[f64; 6], x: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let span = px[5] - px[0];
    let mut u = if span > 0.0 {
        ((x - px[0]) / span).clamp(0.0, 1.0)
    } else {
        0.5
    };
    for _ in 0..100 {
        let f = value(px, u) - x;
        if f.abs() <= U_TOLERANCE {
            break;
        }
        // x(u) increases with u.
        if f < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let df = derivative(px, u);
        let next = u - f / df;
        u = if df > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= f64::EPSILON {
            break;
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_passes_through_its_ends_with_their_slopes() {
        let seg = corner("test", (0.0, 0.0, 0.0), (1.0, 1.0, 3.0), 0.5).unwrap();
        let c = BezierCurve::new(vec![seg], 0.0, 3.0);
        let (y, s) = c.eval(0.0);
        assert!(y.abs() < 1e-15 && s.abs() < 1e-12);
        let (y, s) = c.eval(1.0);
        assert!((y - 1.0).abs() < 1e-15 && (s - 3.0).abs() < 1e-9);
        // Linear beyond the ends.
        assert_eq!(c.eval(2.0), (4.0, 3.0));
        assert_eq!(c.eval(-1.0), (0.0, 0.0));
        // Slope against a central difference inside.
        let h = 1e-6;
        for x in [0.1, 0.4, 0.77] {
            let fd = (c.eval(x + h).0 - c.eval(x - h).0) / (2.0 * h);
            assert!((c.eval(x).1 - fd).abs() < 1e-6, "{x}");
        }
    }

    #[test]
    fn lines_that_do_not_make_a_corner_are_refused() {
        // Both slopes steeper than the chord on the same side: no C-shaped corner.
        assert!(corner("test", (0.0, 0.0, 5.0), (1.0, 1.0, 5.0), 0.5).is_err());
    }
}
