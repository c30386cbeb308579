//! CEINMS 0.9's online fibre velocity (`CurveMode::Online`): each frame adds `(t, l_m)` to a
//! window of the last [`ONLINE_WINDOW`] fibre lengths (`CircularVector<double, 15>`), and the
//! velocity is the slope at the newest point of the Forsythe–Malcolm–Moler spline through that
//! window (`Curve::computeCoefficients`, `getFirstDerivative` at the last knot). With one point
//! the slope is 0, with two the chord's, with three the spline has no end correction (CEINMS
//! applies the divided-difference end conditions only from four points on).

/// How many past fibre lengths the online spline goes through.
pub const ONLINE_WINDOW: usize = 15;

/// The slope at the last knot of CEINMS's spline through `(x, y)` (at most [`ONLINE_WINDOW`]
/// points, `x` strictly increasing). Allocates nothing.
pub fn last_knot_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len()).min(ONLINE_WINDOW);
    if n < 2 {
        return 0.0;
    }
    let (x, y) = (&x[x.len() - n..], &y[y.len() - n..]);
    let last = n - 1;
    if n == 2 {
        return (y[1] - y[0]) / (x[1] - x[0]);
    }
    // Symmetric tridiagonal system in σ (a third of the quadratic coefficients):
    // diagonal `diag`, off-diagonal `h`, right-hand side `rhs`.
    let mut h = [0.0; ONLINE_WINDOW];
    let mut diag = [0.0; ONLINE_WINDOW];
    let mut rhs = [0.0; ONLINE_WINDOW];
    h[0] = x[1] - x[0];
    rhs[1] = (y[1] - y[0]) / h[0];
    for i in 1..last {
        h[i] = x[i + 1] - x[i];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        rhs[i + 1] = (y[i + 1] - y[i]) / h[i];
        rhs[i] = rhs[i + 1] - rhs[i];
    }
    // The last chord's slope, before `rhs[last]` becomes the end condition.
    let last_chord = rhs[last];
    diag[0] = -h[0];
    diag[last] = -h[last - 1];
    rhs[0] = 0.0;
    rhs[last] = 0.0;
    if n > 3 {
        // Third derivatives at the ends from divided differences.
        let start = rhs[2] / (x[3] - x[1]) - rhs[1] / (x[2] - x[0]);
        let end = rhs[last - 1] / (x[last] - x[n - 3]) - rhs[n - 3] / (x[last - 1] - x[n - 4]);
        rhs[0] = start * h[0] * h[0] / (x[3] - x[0]);
        rhs[last] = -end * h[last - 1] * h[last - 1] / (x[last] - x[n - 4]);
    }
    for i in 1..n {
        let t = h[i - 1] / diag[i - 1];
        diag[i] -= t * h[i - 1];
        rhs[i] -= t * rhs[i - 1];
    }
    let mut sigma = [0.0; ONLINE_WINDOW];
    sigma[last] = rhs[last] / diag[last];
    for i in (0..last).rev() {
        sigma[i] = (rhs[i] - h[i] * sigma[i + 1]) / diag[i];
    }
    last_chord + h[last - 1] * (sigma[last - 1] + 2.0 * sigma[last])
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
/// [`OnlineWindow::push`] allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineWindow {
    time: [f64; ONLINE_WINDOW],
    length: [f64; ONLINE_WINDOW],
    len: usize,
}

impl Default for OnlineWindow {
    fn default() -> Self {
        OnlineWindow {
            time: [0.0; ONLINE_WINDOW],
            length: [0.0; ONLINE_WINDOW],
            len: 0,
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
        last_knot_slope(&self.time[..self.len], &self.length[..self.len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use impulso_core::spline::{CubicSpline, EndCondition};

    #[test]
    fn matches_the_whole_spline_at_its_last_knot() {
        // From four points on, the window's spline is the Forsythe–Malcolm–Moler spline.
        let x: Vec<f64> = (0..15)
            .map(|i| 0.01 * i as f64 + 0.003 * (i % 3) as f64)
            .collect();
        let y: Vec<f64> = x.iter().map(|t| (7.0 * t).sin() + t * t).collect();
        for n in 4..=15 {
            let s = CubicSpline::new(&x[..n], &y[..n], EndCondition::ForsytheMalcolmMoler).unwrap();
            let (b, _, _) = s.coefficients();
            let ours = last_knot_slope(&x[..n], &y[..n]);
            assert!(
                (ours - b[n - 1]).abs() < 1e-10,
                "n = {n}: {ours} vs {}",
                b[n - 1]
            );
        }
    }

    #[test]
    fn the_window_slides_as_the_batch_form() {
        let t: Vec<f64> = (0..40).map(|i| 0.01 * (i + 1) as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| (5.0 * t).cos()).collect();
        let mut batch = Vec::new();
        online_spline_velocity(&t, &y, &mut batch);
        let mut w = OnlineWindow::new();
        for k in 0..t.len() {
            assert_eq!(w.push(t[k], y[k]), batch[k], "frame {k}");
        }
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
