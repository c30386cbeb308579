//! Fibre velocity from the fibre-length history: a streaming backward estimate (the slope of
//! the polynomial through the last few lengths, as CEINMS's elastic tendon computes it), and
//! the whole-trial spline derivative CEINMS uses offline.

use impulso_core::spline::{CubicSpline, EndCondition};

use crate::Result;

/// How many past lengths a [`FiberHistory`] keeps.
pub const HISTORY_CAPACITY: usize = 3;

/// The last few accepted fibre lengths of one MTU with their ages (seconds before the current
/// frame), and the differentiation weights for those ages (no heap). With a constant time
/// step the ages repeat exactly from frame to frame and the weights are computed once.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FiberHistory {
    /// Oldest first.
    lengths: [f64; HISTORY_CAPACITY],
    ages: [f64; HISTORY_CAPACITY],
    len: usize,
    cache: Weights,
}

/// Weights of the current point (`slope`) and of the past ones, for given ages and order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Weights {
    ages: [f64; HISTORY_CAPACITY],
    used: usize,
    slope: f64,
    past: [f64; HISTORY_CAPACITY],
}

impl Weights {
    /// Lagrange differentiation at age 0 through the points of age `ages[..m]` and age 0:
    /// `L_j'(0) = (1/(−a_j)) Π_{k≠j} a_k/(a_k − a_j)` for a past point `j`, and the
    /// current point's weight `Σ_j 1/a_j`.
    fn new(ages: &[f64]) -> Self {
        let mut w = Weights {
            used: ages.len(),
            ..Weights::default()
        };
        w.ages[..ages.len()].copy_from_slice(ages);
        for (j, &aj) in ages.iter().enumerate() {
            w.slope += 1.0 / aj;
            let mut weight = -1.0 / aj;
            for (k, &ak) in ages.iter().enumerate() {
                if k != j {
                    weight *= ak / (ak - aj);
                }
            }
            w.past[j] = weight;
        }
        w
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

    /// The current length predicted by the polynomial through the last `min(order, len)`
    /// points (`None` with no point): a warm start for the equilibrium.
    #[inline]
    pub fn extrapolate(&self, order: usize) -> Option<f64> {
        let m = order.min(self.len);
        if m == 0 {
            return None;
        }
        let first = self.len - m;
        let ages = &self.ages[first..self.len];
        let mut total = 0.0;
        for (j, &aj) in ages.iter().enumerate() {
            let mut w = 1.0;
            for (k, &ak) in ages.iter().enumerate() {
                if k != j {
                    w *= ak / (ak - aj);
                }
            }
            total += w * self.lengths[first + j];
        }
        Some(total)
    }

    /// Moves the clock `dt` seconds forward: every point ages by `dt`.
    #[inline]
    pub fn advance(&mut self, dt: f64) {
        for age in &mut self.ages[..self.len] {
            *age += dt;
        }
    }

    /// Records the current frame's length (age 0), dropping the oldest when full.
    #[inline]
    pub fn push(&mut self, length: f64) {
        if self.len == HISTORY_CAPACITY {
            // Element by element: a fixed-size shift the compiler unrolls (no memmove call).
            for i in 1..HISTORY_CAPACITY {
                self.lengths[i - 1] = self.lengths[i];
                self.ages[i - 1] = self.ages[i];
            }
            self.len -= 1;
        }
        self.lengths[self.len] = length;
        self.ages[self.len] = 0.0;
        self.len += 1;
    }

    /// The velocity now of a fibre of (unknown) current length `l`, as a line
    /// `v = slope·l + offset`: the derivative now of the interpolating polynomial through the
    /// last `min(order, len)` points and the current one. With no point it is `v = 0`.
    ///
    /// For uniform steps `Δt` and `order = 3` this is
    /// `v = (11 l − 18 l₋₁ + 9 l₋₂ − 2 l₋₃)/(6 Δt)`, the slope CEINMS's `ElasticTendon_BiSec`
    /// takes from its spline through the last four points.
    #[inline]
    pub fn velocity_line(&mut self, order: usize) -> (f64, f64) {
        let m = order.min(self.len);
        let first = self.len - m;
        let ages = &self.ages[first..self.len];
        if self.cache.used != m || self.cache.ages[..m] != *ages {
            self.cache = Weights::new(ages);
        }
        let offset = (0..m)
            .map(|j| self.cache.past[j] * self.lengths[first + j])
            .sum();
        (self.cache.slope, offset)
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

    /// Feeds `(t, l(t))` frames and returns the velocity line at the last time.
    fn line_at(
        h: &mut FiberHistory,
        times: &[f64],
        l: impl Fn(f64) -> f64,
        now: f64,
        order: usize,
    ) -> (f64, f64) {
        let mut previous = None;
        for &t in times {
            if let Some(p) = previous {
                h.advance(t - p);
            }
            h.push(l(t));
            previous = Some(t);
        }
        h.advance(now - previous.unwrap_or(now));
        h.velocity_line(order)
    }

    #[test]
    fn backward_formulas() {
        let mut h = FiberHistory::new();
        assert_eq!(h.velocity_line(3), (0.0, 0.0));
        let dt = 0.01;
        let l = |t: f64| 0.1 + 0.02 * (3.0 * t).sin();
        let (s, o) = line_at(&mut FiberHistory::new(), &[0.0], l, dt, 3);
        assert!((s * l(dt) + o - (l(dt) - l(0.0)) / dt).abs() < 1e-12);
        let times = [0.0, dt, 2.0 * dt, 3.0 * dt];
        let now = 4.0 * dt;
        let (s, o) = line_at(&mut h, &times, l, now, 3);
        assert_eq!(h.len(), 3);
        let expected =
            (11.0 * l(now) - 18.0 * l(3.0 * dt) + 9.0 * l(2.0 * dt) - 2.0 * l(dt)) / (6.0 * dt);
        assert!((s * l(now) + o - expected).abs() < 1e-10);
        assert!((s - 11.0 / (6.0 * dt)).abs() < 1e-9);
        // Order 1: backward Euler.
        let (s, o) = h.velocity_line(1);
        assert!((s * l(now) + o - (l(now) - l(3.0 * dt)) / dt).abs() < 1e-12);
    }

    #[test]
    fn cubic_is_exact_for_cubics_even_with_uneven_steps() {
        let f = |t: f64| 0.2 + t - 3.0 * t * t + 5.0 * t * t * t;
        let df = |t: f64| 1.0 - 6.0 * t + 15.0 * t * t;
        let now = 0.031;
        let (s, o) = line_at(&mut FiberHistory::new(), &[0.0, 0.013, 0.02], f, now, 3);
        assert!((s * f(now) + o - df(now)).abs() < 1e-9);
    }

    #[test]
    fn weights_are_cached_for_a_constant_step() {
        let mut h = FiberHistory::new();
        for i in 0..10 {
            if i > 0 {
                h.advance(0.01);
            }
            let (s, _) = h.velocity_line(3);
            if i >= 3 {
                assert!((s - 11.0 / 0.06).abs() < 1e-9);
            }
            h.push(0.1 + i as f64 * 1e-3);
        }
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
