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

/// Solves `f(x) = 0` on `[lo, hi]` from `guess`: [`Newton`] driven by one function.
#[inline(always)]
pub(crate) fn solve<E: Residual>(
    mut f: impl FnMut(f64) -> E,
    lo: f64,
    hi: f64,
    guess: f64,
    tol: f64,
    max_iter: u32,
) -> Solve<E> {
    let (mut newton, mut x) = Newton::start(lo, hi, guess, tol, max_iter);
    loop {
        match newton.next(f(x)) {
            Step::Evaluate(next) => x = next,
            Step::Done(outcome) => return outcome,
        }
    }
}

/// What [`Newton::next`] asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Step<E> {
    /// Evaluate the function here and pass the evaluation to [`Newton::next`].
    Evaluate(f64),
    /// The solve is over.
    Done(Solve<E>),
}

/// Where a [`Newton`] solve is: which point the evaluation it is given belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase<E> {
    /// The starting point.
    Start,
    /// The next iterate.
    Iterate,
    /// The lower end of the bracket.
    Lower,
    /// The upper end, the lower one's evaluation kept.
    Upper(E),
    /// The best point again, to return its full evaluation.
    Best { iterations: u32, converged: bool },
}

/// The solver of [`solve`] as a state machine: it asks for one evaluation at a time
/// ([`Step::Evaluate`]) and is given it ([`Newton::next`]), so several solves can run in
/// lockstep, their evaluations computed together (MTUs in lanes), each stopping on its own,
/// with exactly the steps and the result of [`solve`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Newton<E> {
    lo: f64,
    hi: f64,
    tol: f64,
    max_iter: u32,
    phase: Phase<E>,
    /// The last evaluation of an iterate.
    e: Option<E>,
    /// The best point seen, as (x, value, slope); its full evaluation is `e` unless a later
    /// iterate was worse (then it is evaluated again at the end, which is rare).
    best: (f64, f64, f64),
    /// Points where f < 0 and f > 0, once known.
    neg: Option<f64>,
    pos: Option<f64>,
    step_before: f64,
    step: f64,
    iteration: u32,
}

impl<E: Residual> Newton<E> {
    /// A solve of `f(x) = 0` on `[lo, hi]` from `guess`, and the first point to evaluate.
    #[inline(always)]
    pub(crate) fn start(lo: f64, hi: f64, guess: f64, tol: f64, max_iter: u32) -> (Self, f64) {
        let newton = Newton {
            lo,
            hi,
            tol,
            max_iter,
            phase: Phase::Start,
            e: None,
            best: (0.0, 0.0, 0.0),
            neg: None,
            pos: None,
            step_before: hi - lo,
            step: hi - lo,
            iteration: 0,
        };
        (newton, guess.clamp(lo, hi))
    }

    /// Takes the evaluation of the point last asked for and says what comes next.
    #[inline(always)]
    pub(crate) fn next(&mut self, evaluation: E) -> Step<E> {
        match self.phase {
            Phase::Start => {
                self.best = (evaluation.x(), evaluation.value(), evaluation.slope());
                self.e = Some(evaluation);
                self.iterate(evaluation)
            }
            Phase::Iterate => {
                self.e = Some(evaluation);
                self.iteration += 1;
                self.iterate(evaluation)
            }
            Phase::Lower => {
                self.phase = Phase::Upper(evaluation);
                Step::Evaluate(self.hi)
            }
            Phase::Upper(lower) => self.ends(lower, evaluation),
            Phase::Best {
                iterations,
                converged,
            } => Step::Done(Solve::Root {
                best: evaluation,
                iterations,
                converged,
            }),
        }
    }

    /// The best evaluation: `e` if it is the best point, else the best point evaluated again.
    #[inline(always)]
    fn finish(&mut self, e: E, iterations: u32, converged: bool) -> Step<E> {
        if e.x() == self.best.0 {
            Step::Done(Solve::Root {
                best: e,
                iterations,
                converged,
            })
        } else {
            self.phase = Phase::Best {
                iterations,
                converged,
            };
            Step::Evaluate(self.best.0)
        }
    }

    /// One iteration from the evaluation `e` of the current iterate.
    #[inline(always)]
    fn iterate(&mut self, e: E) -> Step<E> {
        let (tol, iteration) = (self.tol, self.iteration);
        if iteration >= self.max_iter {
            if e.value().abs() < self.best.1.abs() {
                self.best = (e.x(), e.value(), e.slope());
            }
            let converged = self.best.1.abs() <= tol;
            return self.finish(e, self.max_iter, converged);
        }
        let (x, g, dg) = (e.x(), e.value(), e.slope());
        if g.abs() <= self.best.1.abs() {
            self.best = (x, g, dg);
        }
        if g.abs() <= tol {
            return Step::Done(Solve::Root {
                best: e,
                iterations: iteration,
                converged: true,
            });
        }
        if g < 0.0 {
            self.neg = Some(x);
        } else {
            self.pos = Some(x);
        }
        let ulp = f64::EPSILON * x.abs();
        let newton = x - g / dg;
        if newton.is_finite() && (newton - x).abs() <= 4.0 * ulp {
            // Newton has stagnated at machine precision.
            let converged = self.best.1.abs() <= tol.max(8.0 * ulp * self.best.2.abs());
            return self.finish(e, iteration, converged);
        }
        let next = match (self.neg, self.pos) {
            (Some(a), Some(b)) => {
                let inside = (newton - a) * (newton - b) < 0.0;
                if dg != 0.0 && inside && (2.0 * g).abs() <= (self.step_before * dg).abs() {
                    self.step_before = self.step;
                    self.step = g / dg;
                    newton
                } else {
                    self.step_before = self.step;
                    self.step = 0.5 * (b - a);
                    a + self.step
                }
            }
            _ if newton.is_finite()
                && (self.lo..=self.hi).contains(&newton)
                && iteration < ONE_SIDED_STEPS =>
            {
                newton
            }
            _ => {
                // Newton left the bracket, stalled or is taking too long from one side: the
                // ends decide whether there is a root at all (evaluated once; afterwards both
                // signs are known and this arm is not reached again).
                self.phase = Phase::Lower;
                return Step::Evaluate(self.lo);
            }
        };
        self.towards(e, next)
    }

    /// The ends of the bracket, evaluated: no root, a root at an end, or bisection.
    #[inline(always)]
    fn ends(&mut self, lower: E, upper: E) -> Step<E> {
        let tol = self.tol;
        if (lower.value() > 0.0) == (upper.value() > 0.0)
            && lower.value() != 0.0
            && upper.value() != 0.0
        {
            return Step::Done(Solve::NoSignChange { lower, upper });
        }
        for end in [lower, upper] {
            if end.value().abs() <= tol {
                return Step::Done(Solve::Root {
                    best: end,
                    iterations: self.iteration + 1,
                    converged: true,
                });
            }
            // Keep the tightest known point of each sign.
            let slot = if end.value() < 0.0 {
                &mut self.neg
            } else {
                &mut self.pos
            };
            if slot.is_none() {
                *slot = Some(end.x());
            }
        }
        let (a, b) = (self.neg.unwrap_or(self.lo), self.pos.unwrap_or(self.hi));
        self.step_before = (b - a).abs();
        self.step = self.step_before;
        let e = self.e.unwrap_or(lower);
        self.towards(e, 0.5 * (a + b))
    }

    /// Asks for `next`, unless the bracket is already at machine precision.
    #[inline(always)]
    fn towards(&mut self, e: E, next: f64) -> Step<E> {
        if let (Some(a), Some(b)) = (self.neg, self.pos) {
            let width = (b - a).abs();
            if width <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
                let at_precision =
                    self.best.1.abs() <= self.tol.max(8.0 * width * self.best.2.abs());
                return self.finish(e, self.iteration + 1, at_precision);
            }
        }
        self.phase = Phase::Iterate;
        Step::Evaluate(next)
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
