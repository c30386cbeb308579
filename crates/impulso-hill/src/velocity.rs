//! Fibre velocity from the fibre-length history: a streaming backward estimate (the slope of
//! the polynomial through the last few lengths, as CEINMS's elastic tendon computes it), and
//! the whole-trial spline derivative CEINMS uses offline.

use impulso_core::spline::{CubicSpline, EndCondition};

use crate::Result;

/// How many past lengths a [`FiberHistory`] keeps.
pub const HISTORY_CAPACITY: usize = 3;

/// The last few accepted `(time, fibre length)` pairs of one MTU (no heap).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiberHistory {
    times: [f64; HISTORY_CAPACITY],
    lengths: [f64; HISTORY_CAPACITY],
    len: usize,
}

impl Default for FiberHistory {
    fn default() -> Self {
        FiberHistory {
            times: [0.0; HISTORY_CAPACITY],
            lengths: [0.0; HISTORY_CAPACITY],
            len: 0,
        }
    }
}

impl FiberHistory {
    /// An empty history.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets every point.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Number of points held (at most [`HISTORY_CAPACITY`]).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no point is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The most recent length, if any.
    pub fn latest(&self) -> Option<f64> {
        (self.len > 0).then(|| self.lengths[self.len - 1])
    }

    /// Appends a point, dropping the oldest when full. Times must increase.
    pub fn push(&mut self, time: f64, length: f64) {
        if self.len == HISTORY_CAPACITY {
            self.times.copy_within(1.., 0);
            self.lengths.copy_within(1.., 0);
            self.len -= 1;
        }
        self.times[self.len] = time;
        self.lengths[self.len] = length;
        self.len += 1;
    }

    /// The velocity at time `now` of a fibre of (unknown) length `l`, as a line
    /// `v = slope·l + offset`: the derivative at `now` of the interpolating polynomial through
    /// the last `min(order, len)` points and `(now, l)`. With no point it is `v = 0`.
    ///
    /// For uniform steps `Δt` and `order = 3` this is
    /// `v = (11 l − 18 l₋₁ + 9 l₋₂ − 2 l₋₃)/(6 Δt)`, the slope CEINMS's `ElasticTendon_BiSec`
    /// takes from its spline through the last four points.
    pub fn velocity_line(&self, now: f64, order: usize) -> (f64, f64) {
        let m = order.min(self.len);
        let first = self.len - m;
        let x = |j: usize| self.times[first + j] - now;
        let mut slope = 0.0;
        let mut offset = 0.0;
        for j in 0..m {
            let xj = x(j);
            slope -= 1.0 / xj;
            // Lagrange basis L_j'(0) = (1/x_j) Π_{k≠j} (0 − x_k)/(x_j − x_k).
            let mut w = 1.0 / xj;
            for k in (0..m).filter(|&k| k != j) {
                w *= -x(k) / (xj - x(k));
            }
            offset += w * self.lengths[first + j];
        }
        (slope, offset)
    }
}

/// Fibre velocity at every sample of a whole trial: the derivative of the
/// Forsythe–Malcolm–Moler cubic spline through all `(time, length)` pairs, at each sample —
/// what CEINMS 0.9 does offline (`MTU::updateFibreVelocity_OFFLINE` on the trace built by
/// `initOfflineCurve`). Needs at least 2 samples and strictly increasing time.
pub fn trial_spline_velocity(time: &[f64], fiber_length: &[f64]) -> Result<Vec<f64>> {
    let spline = CubicSpline::new(time, fiber_length, EndCondition::ForsytheMalcolmMoler)?;
    Ok(time.iter().map(|&t| spline.derivative(t)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backward_formulas() {
        let mut h = FiberHistory::new();
        assert_eq!(h.velocity_line(0.0, 3), (0.0, 0.0));
        let dt = 0.01;
        let l = |t: f64| 0.1 + 0.02 * (3.0 * t).sin();
        h.push(0.0, l(0.0));
        let (s, o) = h.velocity_line(dt, 3);
        assert!((s * l(dt) + o - (l(dt) - l(0.0)) / dt).abs() < 1e-12);
        h.push(dt, l(dt));
        h.push(2.0 * dt, l(2.0 * dt));
        h.push(3.0 * dt, l(3.0 * dt)); // drops t = 0
        assert_eq!(h.len(), 3);
        let now = 4.0 * dt;
        let (s, o) = h.velocity_line(now, 3);
        let expected =
            (11.0 * l(now) - 18.0 * l(3.0 * dt) + 9.0 * l(2.0 * dt) - 2.0 * l(dt)) / (6.0 * dt);
        assert!((s * l(now) + o - expected).abs() < 1e-10);
        assert!((s - 11.0 / (6.0 * dt)).abs() < 1e-9);
        // Order 1: backward Euler.
        let (s, o) = h.velocity_line(now, 1);
        assert!((s * l(now) + o - (l(now) - l(3.0 * dt)) / dt).abs() < 1e-12);
    }

    #[test]
    fn cubic_is_exact_for_cubics_even_with_uneven_steps() {
        let f = |t: f64| 0.2 + t - 3.0 * t * t + 5.0 * t * t * t;
        let df = |t: f64| 1.0 - 6.0 * t + 15.0 * t * t;
        let mut h = FiberHistory::new();
        for t in [0.0, 0.013, 0.02] {
            h.push(t, f(t));
        }
        let now = 0.031;
        let (s, o) = h.velocity_line(now, 3);
        assert!((s * f(now) + o - df(now)).abs() < 1e-9);
    }

    #[test]
    fn trial_spline_is_exact_for_cubics() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 * 0.01).collect();
        let l: Vec<f64> = t.iter().map(|&t| 0.1 + t * t * t).collect();
        let v = trial_spline_velocity(&t, &l).unwrap();
        for (t, v) in t.iter().zip(v) {
            assert!((v - 3.0 * t * t).abs() < 1e-10);
        }
        assert!(trial_spline_velocity(&[0.0], &[1.0]).is_err());
    }
}
