//! The function being minimised, and what the optimiser tells it about its moves.

/// A function to minimise over a box, told which coordinate each move changed.
///
/// The annealer keeps a *current point* and tries moves that change one coordinate of it. An
/// objective that caches work per coordinate (calibration re-simulates only the MTU whose
/// parameter moved) can follow that point through the three calls:
///
/// * [`Objective::evaluate`]`(x, Some(i))`: `x` equals the current point except, perhaps, in
///   coordinate `i`. `evaluate(x, None)` promises nothing about `x`.
/// * [`Objective::accepted`]`(x, changed)`: the point of the last `evaluate` call (equal to
///   `x`, with the same `changed`) is now the current point.
/// * [`Objective::restarted`]`(x)`: the current point was set to `x` without evaluating it
///   (the annealer goes back to the best point at each new temperature, and tells the
///   objective where it stands at the start of every [`crate::Annealer::run`], which is how
///   a resumed run rebuilds the objective's caches).
///
/// The value must be a function of `x` alone (no dependence on the order of calls, e.g. no
/// running sums updated incrementally): a run stopped and resumed from its saved state then
/// continues bit for bit as if it had not been stopped. NaN and infinities are errors
/// ([`crate::AnnealError::NonFiniteObjective`]); express infeasibility as a finite penalty.
pub trait Objective {
    /// The value at `x`; see the trait documentation for `changed`.
    fn evaluate(&mut self, x: &[f64], changed: Option<usize>) -> f64;

    /// The point last evaluated became the current point. Does nothing by default.
    fn accepted(&mut self, x: &[f64], changed: Option<usize>) {
        let _ = (x, changed);
    }

    /// The current point is now `x`, not evaluated. Does nothing by default.
    fn restarted(&mut self, x: &[f64]) {
        let _ = x;
    }
}

impl<T: Objective + ?Sized> Objective for &mut T {
    fn evaluate(&mut self, x: &[f64], changed: Option<usize>) -> f64 {
        (**self).evaluate(x, changed)
    }
    fn accepted(&mut self, x: &[f64], changed: Option<usize>) {
        (**self).accepted(x, changed)
    }
    fn restarted(&mut self, x: &[f64]) {
        (**self).restarted(x)
    }
}

/// An [`Objective`] made from a closure of `x` that needs no hint.
///
/// ```
/// use impulso_anneal::{FnObjective, Objective};
/// let mut sphere = FnObjective(|x: &[f64]| x.iter().map(|v| v * v).sum::<f64>());
/// assert_eq!(sphere.evaluate(&[3.0, 4.0], None), 25.0);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct FnObjective<F>(pub F);

impl<F: FnMut(&[f64]) -> f64> Objective for FnObjective<F> {
    fn evaluate(&mut self, x: &[f64], _changed: Option<usize>) -> f64 {
        (self.0)(x)
    }
}
