//! A spline laid out for fast evaluation: up to [`MAX_POINTS`] knots in a fixed array padded
//! with +∞ for a branchless binary search, and each interval's four polynomial coefficients
//! side by side. Built from an `impulso_core` spline (same coefficients, same arithmetic, same
//! results), it holds the end values outside the knots, as CEINMS's curves do.

use impulso_core::spline::CubicSpline;

/// The most points a spline curve may have (CEINMS's have at most 17).
pub const MAX_POINTS: usize = 64;

/// A cubic spline packed for evaluation, constant beyond its end knots.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PackedSpline {
    /// Knots, padded with +∞.
    knots: [f64; MAX_POINTS],
    /// `[y_i, b_i, c_i, d_i]` of interval `i` (`S = y + b t + c t² + d t³`, `t = x − x_i`).
    segments: Box<[[f64; 4]; MAX_POINTS]>,
    /// Half the power of two at or above the number of knots: the first search step.
    first_step: usize,
    last_segment: usize,
    first: (f64, f64),
    last: (f64, f64),
}

impl PackedSpline {
    /// Packs `spline`; `None` when it has more than [`MAX_POINTS`] knots.
    pub(crate) fn new(spline: &CubicSpline) -> Option<Self> {
        let x = spline.knots();
        let y = spline.values();
        let (b, c, d) = spline.coefficients();
        let n = x.len();
        if n > MAX_POINTS {
            return None;
        }
        let mut knots = [f64::INFINITY; MAX_POINTS];
        knots[..n].copy_from_slice(x);
        let mut segments = Box::new([[0.0; 4]; MAX_POINTS]);
        for i in 0..n - 1 {
            segments[i] = [y[i], b[i], c[i], d[i]];
        }
        Some(PackedSpline {
            knots,
            segments,
            first_step: n.next_power_of_two() / 2,
            last_segment: n - 2,
            first: (x[0], y[0]),
            last: (x[n - 1], y[n - 1]),
        })
    }

    /// Value and slope at `x` (slope 0 outside the knots).
    #[inline(always)]
    pub(crate) fn eval(&self, x: f64) -> (f64, f64) {
        let mut hint = 0;
        self.eval_hinted(x, &mut hint)
    }

    /// [`PackedSpline::eval`], trying the interval `hint` first (the last one used: a hit
    /// costs two comparisons instead of a search) and updating it.
    #[inline(always)]
    pub(crate) fn eval_hinted(&self, x: f64, hint: &mut u8) -> (f64, f64) {
        if x < self.first.0 {
            return (self.first.1, 0.0);
        }
        if x > self.last.0 {
            return (self.last.1, 0.0);
        }
        let mut i = usize::from(*hint) & (MAX_POINTS - 1);
        if !(self.knots[i] <= x
            && x < self.knots[(i + 1) & (MAX_POINTS - 1)]
            && i <= self.last_segment)
        {
            i = self.search(x);
            *hint = i as u8;
        }
        let [y, b, c, d] = self.segments[i];
        let t = x - self.knots[i];
        (
            y + t * (b + t * (c + t * d)),
            b + t * (2.0 * c + 3.0 * d * t),
        )
    }

    /// The interval of `x` in `[first, last]`: the largest `i ≤ n − 2` with `knots[i] ≤ x`
    /// (the masks keep every index provably in bounds).
    #[inline(always)]
    fn search(&self, x: f64) -> usize {
        let mut base = 0;
        let mut half = self.first_step;
        while half > 0 {
            let probe = (base + half) & (MAX_POINTS - 1);
            if self.knots[probe] <= x {
                base = probe;
            }
            half >>= 1;
        }
        base.min(self.last_segment) & (MAX_POINTS - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impulso_core::spline::{EndCondition, Extrapolation};

    #[test]
    fn identical_to_the_core_spline() {
        let x = [-5.0, 0.0, 0.401, 0.402, 0.7, 1.0, 1.3, 2.0, 5.0];
        let y = [0.0, 0.0, 0.0, 0.1, 0.8, 1.0, 0.6, 0.0, 0.0];
        let core = CubicSpline::new(&x, &y, EndCondition::ForsytheMalcolmMoler)
            .unwrap()
            .with_extrapolation(Extrapolation::Constant);
        let packed = PackedSpline::new(&core).unwrap();
        for i in 0..=2000 {
            let t = -6.0 + 12.0 * i as f64 / 2000.0;
            assert_eq!(packed.eval(t), core.eval_with_derivative(t), "x = {t}");
        }
        for &t in &x {
            assert_eq!(packed.eval(t), core.eval_with_derivative(t), "knot {t}");
        }
        // A stale hint is corrected, a good one reused.
        let mut hint = 7;
        for i in 0..=400 {
            let t = -6.0 + 12.0 * i as f64 / 400.0;
            assert_eq!(
                packed.eval_hinted(t, &mut hint),
                core.eval_with_derivative(t)
            );
        }
        let two = CubicSpline::new(&[0.0, 1.0], &[1.0, 3.0], EndCondition::Natural).unwrap();
        assert_eq!(PackedSpline::new(&two).unwrap().eval(0.5), (2.0, 2.0));
        let x: Vec<f64> = (0..MAX_POINTS).map(|i| i as f64).collect();
        let full = CubicSpline::new(&x, &x, EndCondition::Natural).unwrap();
        let packed = PackedSpline::new(&full).unwrap();
        assert_eq!(packed.eval(62.5), full.eval_with_derivative(62.5));
        let x: Vec<f64> = (0..=MAX_POINTS).map(|i| i as f64).collect();
        assert!(
            PackedSpline::new(&CubicSpline::new(&x, &x, EndCondition::Natural).unwrap()).is_none()
        );
    }
}
