//! CEINMS 0.9's online fibre velocity (`CurveMode::Online`): each frame adds `(t, l_m)` to a
//! window of the last [`ONLINE_WINDOW`] fibre lengths (`CircularVector<double, 15>`), and the
//! velocity is the slope at the newest point of the Forsythe–Malcolm–Moler spline through that
//! window (`Curve::computeCoefficients`, `getFirstDerivative` at the last knot). With one point
//! the slope is 0, with two the chord's, with three the spline has no end correction (CEINMS
//! applies the divided-difference end conditions only from four points on).

use impulso_core::spline::fmm_coefficients_into;

/// How many past fibre lengths the online spline goes through.
pub const ONLINE_WINDOW: usize = 15;

/// The slope at the last knot of CEINMS's spline through `(x, y)` (the last
/// [`ONLINE_WINDOW`] points at most, `x` strictly increasing): the Forsythe–Malcolm–Moler
/// routine of `impulso_core::spline::fmm_coefficients_into` on stack buffers, 0 for one
/// point. Allocates nothing.
pub fn last_knot_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len()).min(ONLINE_WINDOW);
    if n < 2 {
        return 0.0;
    }
    let (x, y) = (&x[x.len() - n..], &y[y.len() - n..]);
    let (mut b, mut c, mut d) = (
        [0.0; ONLINE_WINDOW],
        [0.0; ONLINE_WINDOW],
        [0.0; ONLINE_WINDOW],
    );
    fmm_coefficients_into(x, y, &mut b[..n], &mut c[..n], &mut d[..n]);
    b[n - 1]
}

/// The online velocity at every frame: [`last_knot_slope`] through the frame's fibre length
/// and the ones before it in the window.
pub fn online_spline_velocity(time: &[f64], y: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.extend((0..y.len().min(time.len())).map(|k| {
        let from = (k + 1).saturating_sub(ONLINE_WINDOW);
        last_knot_slope(&time[from..=k], &y[from..=k])
    }));
}

/// The streaming form: the last [`ONLINE_WINDOW`] `(t, l_m)` of one MTU, oldest first.
/// [`OnlineWindow::push`] allocates nothing. The slope is linear in the lengths for given
/// times, so the window keeps its weights and recomputes them only when the spacing of the
/// times changes (never, once full, for times on a fixed grid of exactly representable steps,
/// e.g. frame numbers); a push is then a 15-term dot product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineWindow {
    time: [f64; ONLINE_WINDOW],
    length: [f64; ONLINE_WINDOW],
    len: usize,
    /// The steps between the times the weights were computed for, and how many points.
    weight_steps: [f64; ONLINE_WINDOW],
    weight_len: usize,
    weights: [f64; ONLINE_WINDOW],
}

impl Default for OnlineWindow {
    fn default() -> Self {
        OnlineWindow {
            time: [0.0; ONLINE_WINDOW],
            length: [0.0; ONLINE_WINDOW],
            len: 0,
            weight_steps: [0.0; ONLINE_WINDOW],
            weight_len: 0,
            weights: [0.0; ONLINE_WINDOW],
        }
    }
}

impl OnlineWindow {
    /// An empty window.
    pub fn new() -> Self {
        Self::default()
    }

    /// Empties the window.
    pub fn reset(&mut self) {
        self.len = 0;
    }

    /// Adds the fibre length `length` at `time` and returns the velocity there. A time not
    /// after the newest one replaces nothing (CEINMS's `addPointNoUpdate` refuses it) and
    /// the slope is that of the window as it is.
    pub fn push(&mut self, time: f64, length: f64) -> f64 {
        if self.len == 0 || time > self.time[self.len - 1] {
            if self.len == ONLINE_WINDOW {
                self.time.copy_within(1.., 0);
                self.length.copy_within(1.., 0);
                self.len -= 1;
            }
            self.time[self.len] = time;
            self.length[self.len] = length;
            self.len += 1;
        }
        let n = self.len;
        let same_steps = n == self.weight_len
            && (1..n).all(|i| self.time[i] - self.time[i - 1] == self.weight_steps[i - 1]);
        if !same_steps {
            self.update_weights();
        }
        self.weights[..n]
            .iter()
            .zip(&self.length[..n])
            .fold(0.0, |slope, (w, l)| slope + w * l)
    }

    /// The slope's weight of each point: [`last_knot_slope`] of the unit vectors.
    fn update_weights(&mut self) {
        let n = self.len;
        let mut unit = [0.0; ONLINE_WINDOW];
        for i in 0..n {
            unit[i] = 1.0;
            self.weights[i] = last_knot_slope(&self.time[..n], &unit[..n]);
            unit[i] = 0.0;
        }
        for i in 1..n {
            self.weight_steps[i - 1] = self.time[i] - self.time[i - 1];
        }
        self.weight_len = n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_slides_as_the_batch_form() {
        let t: Vec<f64> = (0..40).map(|i| 0.01 * (i + 1) as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| (5.0 * t).cos()).collect();
        let mut batch = Vec::new();
        online_spline_velocity(&t, &y, &mut batch);
        let mut w = OnlineWindow::new();
        for k in 0..t.len() {
            // The weights' sum and the direct solve round differently.
            let v = w.push(t[k], y[k]);
            assert!(
                (v - batch[k]).abs() <= 1e-10 * (1.0 + batch[k].abs()),
                "frame {k}"
            );
        }
        // On frame numbers the steps are exactly 1 and the weights are computed once full.
        let mut w = OnlineWindow::new();
        for (k, &l) in y.iter().enumerate() {
            w.push(k as f64, l);
        }
        assert_eq!(w.weight_len, ONLINE_WINDOW);
        assert!((w.weights.iter().sum::<f64>()).abs() < 1e-12); // a constant has slope 0
        // Past the first frames the 15-point spline's slope is the derivative to ~1e-5.
        assert!((batch[39] + 5.0 * (5.0 * t[39]).sin()).abs() < 1e-3);
    }

    #[test]
    fn short_windows() {
        assert_eq!(last_knot_slope(&[0.0], &[1.0]), 0.0);
        assert_eq!(last_knot_slope(&[0.0, 0.5], &[1.0, 2.0]), 2.0);
        // Three points, no end correction, solved by hand for y = t² on t = 0, 1, 2: h = 1,
        // right-hand side (0, 2, 0), rows (−1 1 0), (1 4 1), (0 1 −1): σ = 1/3 each, and the
        // slope at t = 2 is the last chord's 3 + h·(σ1 + 2σ2) = 4, the parabola's.
        assert!((last_knot_slope(&[0.0, 1.0, 2.0], &[0.0, 1.0, 4.0]) - 4.0).abs() < 1e-12);
    }
}
