//! Root finding for the elastic equilibrium: Newton from a warm start, bracketed as soon as
//! the iterates straddle the root, and safeguarded by the whole bracket `[lo, hi]` whenever a
//! Newton step misbehaves (Numerical Recipes' `rtsafe` once bracketed: Newton while it stays
//! inside the bracket and shrinks it fast enough, bisection otherwise). The ends of `[lo, hi]`
//! are only evaluated when the local iteration needs them, so a well-started frame costs two
//! or three evaluations; a frame whose ends have the same sign and whose Newton iteration does
//! not converge has no root. [`brent`] is CEINMS's root finder, for runs that must take its
//! steps.

/// One evaluation of the function whose root is sought.
pub(crate) trait Residual: Copy {
    /// Where it was evaluated.
    fn x(&self) -> f64;
    /// The value.
    fn value(&self) -> f64;
    /// The slope.
    fn slope(&self) -> f64;
}

/// The outcome of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Solve<E> {
    /// The best evaluation found; `converged` when its value is within the tolerance, or when
    /// the root is located to machine precision (the tolerance being finer than rounding
    /// allows there).
    Root {
        best: E,
        iterations: u32,
        converged: bool,
    },
    /// The function has the same (non-zero) sign at both ends: no bracketed root.
    NoSignChange { lower: E, upper: E },
}

/// Newton steps taken from one side before the ends of the bracket are evaluated.
const ONE_SIDED_STEPS: u32 = 8;

/// [`solve`] as a function of its own. Inlined into a streaming step, the solve saves about a
/// tenth of the step's time; inlined into a one-off solve with the Thelen2003 curves (whose
/// evaluations call `exp`), it costs about as much, so those call this.
#[inline(never)]
pub(crate) fn solve_outlined<E: Residual>(
    f: impl FnMut(f64) -> E,
    lo: f64,
    hi: f64,
    guess: f64,
    tol: f64,
    max_iter: u32,
) -> Solve<E> {
    solve(f, lo, hi, guess, tol, max_iter)
}

/// Solves `f(x) = 0` on `[lo, hi]` from `guess`.
#[inline(always)]
pub(crate) fn solve<E: Residual>(
    mut f: impl FnMut(f64) -> E,
    lo: f64,
    hi: f64,
    guess: f64,
    tol: f64,
    max_iter: u32,
) -> Solve<E> {
    let mut e = f(guess.clamp(lo, hi));
    // The best point seen, as (x, value, slope); its full evaluation is `e` unless a later
    // iterate was worse (then it is evaluated again at the end, which is rare).
    let mut best = (e.x(), e.value(), e.slope());
    let finish = |f: &mut dyn FnMut(f64) -> E, e: E, best: (f64, f64, f64)| {
        if e.x() == best.0 { e } else { f(best.0) }
    };
    // Points where f < 0 and f > 0, once known.
    let mut neg: Option<f64> = None;
    let mut pos: Option<f64> = None;
    let mut step_before = hi - lo;
    let mut step = step_before;
    for iteration in 0..max_iter {
        let (x, g, dg) = (e.x(), e.value(), e.slope());
        if g.abs() <= best.1.abs() {
            best = (x, g, dg);
        }
        if g.abs() <= tol {
            return Solve::Root {
                best: e,
                iterations: iteration,
                converged: true,
            };
        }
        if g < 0.0 {
            neg = Some(x);
        } else {
            pos = Some(x);
        }
        let ulp = f64::EPSILON * x.abs();
        let newton = x - g / dg;
        if newton.is_finite() && (newton - x).abs() <= 4.0 * ulp {
            // Newton has stagnated at machine precision.
            return Solve::Root {
                best: finish(&mut f, e, best),
                iterations: iteration,
                converged: best.1.abs() <= tol.max(8.0 * ulp * best.2.abs()),
            };
        }
        let next = match (neg, pos) {
            (Some(a), Some(b)) => {
                let inside = (newton - a) * (newton - b) < 0.0;
                if dg != 0.0 && inside && (2.0 * g).abs() <= (step_before * dg).abs() {
                    step_before = step;
                    step = g / dg;
                    newton
                } else {
                    step_before = step;
                    step = 0.5 * (b - a);
                    a + step
                }
            }
            _ if newton.is_finite()
                && (lo..=hi).contains(&newton)
                && iteration < ONE_SIDED_STEPS =>
            {
                newton
            }
            _ => {
                // Newton left the bracket, stalled or is taking too long from one side: the
                // ends decide whether there is a root at all (evaluated once; afterwards both
                // signs are known and this arm is not reached again).
                let lower = f(lo);
                let upper = f(hi);
                if (lower.value() > 0.0) == (upper.value() > 0.0)
                    && lower.value() != 0.0
                    && upper.value() != 0.0
                {
                    return Solve::NoSignChange { lower, upper };
                }
                for end in [lower, upper] {
                    if end.value().abs() <= tol {
                        return Solve::Root {
                            best: end,
                            iterations: iteration + 1,
                            converged: true,
                        };
                    }
                    // Keep the tightest known point of each sign.
                    let slot = if end.value() < 0.0 {
                        &mut neg
                    } else {
                        &mut pos
                    };
                    if slot.is_none() {
                        *slot = Some(end.x());
                    }
                }
                let (a, b) = (neg.unwrap_or(lo), pos.unwrap_or(hi));
                step_before = (b - a).abs();
                step = step_before;
                0.5 * (a + b)
            }
        };
        if let (Some(a), Some(b)) = (neg, pos) {
            let width = (b - a).abs();
            if width <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
                let at_precision = best.1.abs() <= tol.max(8.0 * width * best.2.abs());
                return Solve::Root {
                    best: finish(&mut f, e, best),
                    iterations: iteration + 1,
                    converged: at_precision,
                };
            }
        }
        e = f(next);
    }
    if e.value().abs() < best.1.abs() {
        best = (e.x(), e.value(), e.slope());
    }
    Solve::Root {
        best: finish(&mut f, e, best),
        iterations: max_iter,
        converged: best.1.abs() <= tol,
    }
}

/// The outcome of [`brent`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Bracketed {
    /// The root is bracketed to the tolerance (or hit exactly).
    Root { x: f64, iterations: u32 },
    /// Same sign at both ends.
    NoSignChange,
    /// The iteration limit was reached; the last iterate.
    IterationLimit { x: f64 },
}

/// Brent's method (van Wijngaarden–Dekker–Brent; Brent 1973, ch. 4, in the form of Numerical
/// Recipes' `zbrent`, which CEINMS 0.9's `wdbSolve` uses): inverse quadratic interpolation or
/// secant steps while they behave, bisection otherwise, on `[x1, x2]` with `f(x1)` evaluated
/// first. Stops when the bracket is below `tol` (plus rounding) around the best point. With
/// the same function, bracket and tolerance it takes CEINMS's steps and stops where it stops.
pub(crate) fn brent(
    mut f: impl FnMut(f64) -> f64,
    x1: f64,
    x2: f64,
    tol: f64,
    max_iter: u32,
) -> Bracketed {
    let (mut a, mut b) = (x1, x2);
    let (mut fa, mut fb) = (f(a), f(b));
    if (fa > 0.0 && fb > 0.0) || (fa < 0.0 && fb < 0.0) {
        return Bracketed::NoSignChange;
    }
    let same_sign = |u: f64, v: f64| (u > 0.0 && v > 0.0) || (u < 0.0 && v < 0.0);
    // `c` is the point opposite `b`; `d` the last step, `e` the one before.
    let (mut c, mut fc) = (b, fb);
    let (mut d, mut e) = (b - a, b - a);
    for iteration in 0..max_iter {
        if same_sign(fb, fc) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Bracketed::Root {
                x: b,
                iterations: iteration,
            };
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * xm * s, 1.0 - s)
            } else {
                let (qa, r) = (fa / fc, fb / fc);
                (
                    s * (2.0 * xm * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let interpolation_ok = 2.0 * p < (3.0 * xm * q - (tol1 * q).abs()).min((e * q).abs());
            if interpolation_ok {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        // A step of at least tol1 towards c; CEINMS's sign(tol1, xm) is 0 for xm = 0 (only
        // reached when converged anyway).
        let nudge = if xm > 0.0 {
            tol1
        } else if xm < 0.0 {
            -tol1
        } else {
            0.0
        };
        b += if d.abs() > tol1 { d } else { nudge };
        fb = f(b);
    }
    Bracketed::IterationLimit { x: b }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    struct P(f64, f64, f64);

    impl Residual for P {
        fn x(&self) -> f64 {
            self.0
        }
        fn value(&self) -> f64 {
            self.1
        }
        fn slope(&self) -> f64 {
            self.2
        }
    }

    fn root(s: Solve<P>) -> (f64, u32, bool) {
        match s {
            Solve::Root {
                best,
                iterations,
                converged,
            } => (best.0, iterations, converged),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn newton_from_a_warm_start_and_from_far() {
        let f = |x: f64| P(x, x * x * x - 2.0, 3.0 * x * x);
        let (x, it, ok) = root(solve(f, 0.0, 3.0, 1.26, 1e-14, 100));
        assert!(ok && (x - 2f64.cbrt()).abs() < 1e-14 && it <= 3, "{x} {it}");
        // From a poor start where Newton overshoots out of the bracket.
        let (x, _, ok) = root(solve(f, 0.0, 3.0, 0.01, 1e-14, 100));
        assert!(ok && (x - 2f64.cbrt()).abs() < 1e-14);
        assert!(matches!(
            solve(f, 2.0, 3.0, 2.5, 1e-12, 50),
            Solve::NoSignChange { .. }
        ));
    }

    #[test]
    fn kinks_and_flat_pieces_fall_back_to_bisection() {
        // A useless slope: bisection only.
        let g = |x: f64| P(x, x - 1.0, 0.0);
        let (x, _, ok) = root(solve(g, 0.0, 2.0, 0.3, 1e-9, 200));
        assert!(ok && (x - 1.0).abs() <= 1e-9, "{x}");
        // A kink at the root.
        let k = |x: f64| {
            if x < 1.0 {
                P(x, 2.0 * (x - 1.0), 2.0)
            } else {
                P(x, 0.5 * (x - 1.0), 0.5)
            }
        };
        let (x, it, ok) = root(solve(k, 0.0, 3.0, 2.5, 1e-12, 200));
        assert!(ok && (x - 1.0).abs() <= 1e-12 && it < 10, "{x} {it}");
        // A jump: no exact root, the bracket collapses onto it, not converged.
        let h = |x: f64| P(x, if x < 0.3 { -1.0 } else { 1.0 }, 0.0);
        let (x, _, ok) = root(solve(h, 0.0, 1.0, 0.9, 1e-12, 500));
        assert!(!ok && (x - 0.3).abs() < 1e-12);
    }

    #[test]
    fn brent_brackets_to_the_tolerance() {
        let f = |x: f64| x * x * x - 2.0;
        match brent(f, 0.0, 3.0, 1e-6, 100) {
            Bracketed::Root { x, iterations } => {
                assert!(
                    (x - 2f64.cbrt()).abs() < 1e-6 && iterations < 20,
                    "{x} {iterations}"
                );
            }
            other => panic!("{other:?}"),
        }
        match brent(f, 0.0, 3.0, 1e-14, 100) {
            Bracketed::Root { x, .. } => assert!((x - 2f64.cbrt()).abs() < 1e-14),
            other => panic!("{other:?}"),
        }
        assert_eq!(brent(f, 2.0, 3.0, 1e-6, 100), Bracketed::NoSignChange);
        assert!(matches!(
            brent(f, 0.0, 3.0, 1e-14, 2),
            Bracketed::IterationLimit { .. }
        ));
    }

    #[test]
    fn very_steep_roots_are_located_to_machine_precision() {
        // Slope 1e12: a residual below 1e-9 is below rounding, yet the root is found.
        let k = 1e12;
        let f = |x: f64| P(x, k * (x - 0.123456789), k);
        let (x, _, ok) = root(solve(f, 0.0, 1.0, 0.2, 1e-9, 100));
        assert!(ok && (x - 0.123456789).abs() < 1e-15, "{x}");
    }
}
