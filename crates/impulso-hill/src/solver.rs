//! A bracketed, safeguarded Newton iteration (Numerical Recipes' `rtsafe`): Newton steps
//! while they stay inside the bracket and shrink it fast enough, bisection otherwise. It never
//! leaves the bracket, so it cannot diverge, and converges quadratically near a simple root.

/// A root found inside a bracket.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Root {
    pub x: f64,
    pub residual: f64,
    pub iterations: u32,
    pub converged: bool,
}

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Solve {
    Root(Root),
    /// The function has the same (non-zero) sign at both ends.
    NoSignChange {
        at_lower: f64,
    },
}

/// Solves `f(x) = 0` on `[lo, hi]` starting from `guess`; `f` returns the value and slope.
/// Stops when `|f| ≤ tol`; when the bracket has shrunk to rounding (converged if the residual
/// is what a few units in the last place of `x` make of the slope, i.e. the root is located
/// to machine precision; not converged at a jump); or after `max_iter` iterations (then the
/// best iterate is returned with `converged = false`).
pub(crate) fn solve(
    mut f: impl FnMut(f64) -> (f64, f64),
    lo: f64,
    hi: f64,
    guess: f64,
    tol: f64,
    max_iter: u32,
) -> Solve {
    let (f_lo, _) = f(lo);
    if f_lo.abs() <= tol {
        return root(lo, f_lo, 0, true);
    }
    let (f_hi, _) = f(hi);
    if f_hi.abs() <= tol {
        return root(hi, f_hi, 0, true);
    }
    if (f_lo > 0.0) == (f_hi > 0.0) {
        return Solve::NoSignChange { at_lower: f_lo };
    }
    // x_neg has f < 0, x_pos has f > 0.
    let (mut x_neg, mut x_pos) = if f_lo < 0.0 { (lo, hi) } else { (hi, lo) };
    let mut x = guess.clamp(lo, hi);
    let mut step_before = hi - lo;
    let mut step = step_before;
    let (mut g, mut dg) = f(x);
    let mut best = (x, g, dg);
    for iteration in 1..=max_iter {
        if g.abs() <= best.1.abs() {
            best = (x, g, dg);
        }
        if g.abs() <= tol {
            return root(x, g, iteration - 1, true);
        }
        if g < 0.0 {
            x_neg = x;
        } else {
            x_pos = x;
        }
        let newton = x - g / dg;
        let inside = (newton - x_neg) * (newton - x_pos) < 0.0;
        if dg != 0.0 && inside && (2.0 * g).abs() <= (step_before * dg).abs() {
            step_before = step;
            step = g / dg;
            x = newton;
        } else {
            step_before = step;
            step = 0.5 * (x_pos - x_neg);
            x = x_neg + step;
        }
        let ulp = f64::EPSILON * x_neg.abs().max(x_pos.abs());
        if (x_pos - x_neg).abs() <= 4.0 * ulp {
            let at_precision = best.1.abs() <= tol.max(8.0 * ulp * best.2.abs());
            return root(best.0, best.1, iteration, at_precision);
        }
        (g, dg) = f(x);
    }
    if g.abs() < best.1.abs() {
        best = (x, g, dg);
    }
    root(best.0, best.1, max_iter, best.1.abs() <= tol)
}

fn root(x: f64, residual: f64, iterations: u32, converged: bool) -> Solve {
    Solve::Root(Root {
        x,
        residual,
        iterations,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_and_reports_no_sign_change() {
        let f = |x: f64| (x * x * x - 2.0, 3.0 * x * x);
        match solve(f, 0.0, 3.0, 0.1, 1e-14, 100) {
            Solve::Root(r) => {
                assert!((r.x - 2f64.cbrt()).abs() < 1e-14 && r.converged, "{r:?}");
                assert!(r.iterations < 15);
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            solve(f, 2.0, 3.0, 2.5, 1e-12, 50),
            Solve::NoSignChange { .. }
        ));
        // A kink (non-smooth) and a zero slope: bisection takes over.
        let g = |x: f64| (if x < 1.0 { -1.0 } else { x - 1.0 + 1e-3 }, 0.0);
        match solve(g, 0.0, 2.0, 0.5, 1e-9, 200) {
            Solve::Root(r) => assert!((r.x - 1.0).abs() < 1e-12, "{r:?}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn gives_up_gracefully() {
        // A discontinuity: no exact root, the bracket collapses onto the jump.
        let h = |x: f64| (if x < 0.3 { -1.0 } else { 1.0 }, 0.0);
        match solve(h, 0.0, 1.0, 0.9, 1e-12, 500) {
            Solve::Root(r) => {
                assert!(!r.converged);
                assert!((r.x - 0.3).abs() < 1e-12);
                assert_eq!(r.residual.abs(), 1.0);
            }
            other => panic!("{other:?}"),
        }
    }
}
