//! Root finding for the elastic equilibrium: Newton from a warm start, bracketed as soon as
//! the iterates straddle the root, and safeguarded by the whole bracket `[lo, hi]` whenever a
//! Newton step misbehaves (Numerical Recipes' `rtsafe` once bracketed: Newton while it stays
//! inside the bracket and shrinks it fast enough, bisection otherwise). The ends of `[lo, hi]`
//! are only evaluated when the local iteration needs them, so a well-started frame costs two
//! or three evaluations; a frame whose ends have the same sign and whose Newton iteration does
//! not converge has no root.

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

/// Solves `f(x) = 0` on `[lo, hi]` from `guess`.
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
    fn very_steep_roots_are_located_to_machine_precision() {
        // Slope 1e12: a residual below 1e-9 is below rounding, yet the root is found.
        let k = 1e12;
        let f = |x: f64| P(x, k * (x - 0.123456789), k);
        let (x, _, ok) = root(solve(f, 0.0, 1.0, 0.2, 1e-9, 100));
        assert!(ok && (x - 0.123456789).abs() < 1e-15, "{x}");
    }
}
