//! Winter's residual analysis: choosing a low-pass cut-off for markers or forces (Winter,
//! *Biomechanics and Motor Control of Human Movement*, 4th ed. 2009, §3.4.4.3).
//!
//! For each trial cut-off `f_c` the signal `X` is low-passed (zero lag) to `X̂` and the residual
//!
//! ```text
//! R(f_c) = √( (1/N) Σᵢ (Xᵢ − X̂ᵢ(f_c))² )
//! ```
//!
//! is recorded. Above the signal's bandwidth, `R` falls on a straight line whose value at
//! `f_c = 0` estimates the rms of the (white) noise, `a`. A straight line is fitted by least
//! squares to the residuals of that *noise region*, and the chosen cut-off is the lowest `f_c`
//! at which the residual curve comes down to `a`: there, the signal distortion let through
//! equals the noise let through. (Linear interpolation between the scanned cut-offs.)

use crate::butterworth::{Butterworth, check_order};
use crate::error::{Result, SignalError, ensure_finite};
use crate::filter::sosfiltfilt;

/// The settings of a residual analysis. [`ResidualSettings::for_rate`] gives sensible
/// defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualSettings {
    /// Order of the low-pass (Winter uses 2, applied forward and backward).
    pub order: usize,
    /// Lowest cut-off scanned, Hz.
    pub min_hz: f64,
    /// Highest cut-off scanned, Hz (below Nyquist).
    pub max_hz: f64,
    /// Spacing of the scanned cut-offs, Hz.
    pub step_hz: f64,
    /// Cut-offs from here to `max_hz` form the noise region fitted by the line.
    pub noise_from_hz: f64,
}

impl ResidualSettings {
    /// Defaults for data sampled at `sample_rate_hz`: order 2, cut-offs from `f_s/200` to
    /// `f_s/4` in steps of `f_s/200`, noise region the upper half of that range (`f_s/8` to
    /// `f_s/4`). At 100 Hz: 0.5–25 Hz in 0.5-Hz steps, noise region 12.5–25 Hz.
    pub fn for_rate(sample_rate_hz: f64) -> Self {
        let step = sample_rate_hz / 200.0;
        ResidualSettings {
            order: 2,
            min_hz: step,
            max_hz: sample_rate_hz / 4.0,
            step_hz: step,
            noise_from_hz: sample_rate_hz / 8.0,
        }
    }

    fn check(&self, sample_rate_hz: f64) -> Result<Vec<f64>> {
        check_order("residual-analysis filter order", self.order)?;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SignalError::invalid(
                    name,
                    v,
                    "must be a positive frequency in Hz",
                ))
            }
        };
        positive("lowest cut-off", self.min_hz)?;
        positive("cut-off step", self.step_hz)?;
        crate::butterworth::check_cutoff("highest cut-off", self.max_hz, sample_rate_hz)?;
        if self.min_hz >= self.max_hz {
            return Err(SignalError::invalid(
                "lowest cut-off",
                self.min_hz,
                format!("must be below the highest cut-off {} Hz", self.max_hz),
            ));
        }
        if !(self.noise_from_hz > self.min_hz && self.noise_from_hz < self.max_hz) {
            return Err(SignalError::invalid(
                "start of the noise region",
                self.noise_from_hz,
                format!("must lie between {} and {} Hz", self.min_hz, self.max_hz),
            ));
        }
        let n = ((self.max_hz - self.min_hz) / self.step_hz + 1e-9).floor() as usize + 1;
        if n > 100_000 {
            return Err(SignalError::invalid(
                "cut-off step",
                self.step_hz,
                "scans more than 100 000 cut-offs",
            ));
        }
        Ok((0..n)
            .map(|i| self.min_hz + i as f64 * self.step_hz)
            .collect())
    }
}

/// The straight line fitted to the noise region, `R ≈ intercept + slope·f_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseLine {
    /// Residual extrapolated to 0 Hz: the estimated rms of the noise.
    pub intercept: f64,
    /// Slope, residual units per Hz.
    pub slope: f64,
    /// First cut-off of the fitted region, Hz.
    pub from_hz: f64,
    /// Last cut-off of the fitted region, Hz.
    pub to_hz: f64,
}

/// The result of a residual analysis: the curve, the line and the chosen cut-off.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualAnalysis {
    /// Scanned cut-offs, Hz.
    pub cutoffs_hz: Vec<f64>,
    /// Residual at each cut-off (units of the signal).
    pub residuals: Vec<f64>,
    /// The line fitted to the noise region.
    pub noise: NoiseLine,
    /// The chosen cut-off, Hz.
    pub cutoff_hz: f64,
}

/// Winter's residual analysis of `signal` sampled at `sample_rate_hz`.
pub fn residual_analysis(
    signal: &[f64],
    sample_rate_hz: f64,
    settings: &ResidualSettings,
) -> Result<ResidualAnalysis> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SignalError::invalid(
            "sample rate",
            sample_rate_hz,
            "must be positive",
        ));
    }
    let cutoffs_hz = settings.check(sample_rate_hz)?;
    ensure_finite(signal)?;
    let residuals = cutoffs_hz
        .iter()
        .map(|&fc| {
            let sos = Butterworth::low_pass(settings.order, fc, sample_rate_hz)?.into_sections();
            let smooth = sosfiltfilt(&sos, signal)?;
            let sse: f64 = signal
                .iter()
                .zip(&smooth)
                .map(|(x, y)| (x - y).powi(2))
                .sum();
            Ok((sse / signal.len() as f64).sqrt())
        })
        .collect::<Result<Vec<f64>>>()?;

    let region: Vec<usize> = (0..cutoffs_hz.len())
        .filter(|&i| cutoffs_hz[i] >= settings.noise_from_hz)
        .collect();
    if region.len() < 2 {
        return Err(SignalError::Residual(
            "fewer than two cut-offs in the noise region: widen it or use a finer step".into(),
        ));
    }
    let (intercept, slope) = fit_line(region.iter().map(|&i| (cutoffs_hz[i], residuals[i])));
    let noise = NoiseLine {
        intercept,
        slope,
        from_hz: cutoffs_hz[region[0]],
        to_hz: cutoffs_hz[region[region.len() - 1]],
    };
    let cutoff_hz = crossing(&cutoffs_hz, &residuals, intercept).ok_or_else(|| {
        SignalError::Residual(format!(
            "the residual never comes down to the noise level {intercept:.6} within \
             {}–{} Hz: scan higher cut-offs or check that the noise region is really noise",
            settings.min_hz, settings.max_hz
        ))
    })?;
    Ok(ResidualAnalysis {
        cutoffs_hz,
        residuals,
        noise,
        cutoff_hz,
    })
}

/// Least-squares line through the points: `(intercept, slope)`.
fn fit_line(points: impl Iterator<Item = (f64, f64)> + Clone) -> (f64, f64) {
    let n = points.clone().count() as f64;
    let (sx, sy) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let (sxy, sxx) = points.fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    let slope = sxy / sxx;
    (my - slope * mx, slope)
}

/// The lowest `x` where the curve comes down to `level` (linear interpolation).
fn crossing(x: &[f64], y: &[f64], level: f64) -> Option<f64> {
    if y[0] <= level {
        return Some(x[0]);
    }
    (1..x.len()).find(|&i| y[i] <= level).map(|i| {
        let (x0, x1, y0, y1) = (x[i - 1], x[i], y[i - 1], y[i]);
        x0 + (y0 - level) / (y0 - y1) * (x1 - x0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_crossing() {
        let (a, b) = fit_line([(1.0, 3.0), (2.0, 5.0), (3.0, 7.0)].into_iter());
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12);
        assert_eq!(crossing(&[0.0, 1.0, 2.0], &[4.0, 2.0, 0.0], 1.0), Some(1.5));
        assert_eq!(crossing(&[0.0, 1.0], &[4.0, 2.0], 1.0), None);
    }

    #[test]
    fn settings_are_validated() {
        let mut s = ResidualSettings::for_rate(100.0);
        assert!(s.check(100.0).is_ok());
        s.max_hz = 50.0;
        assert!(matches!(
            s.check(100.0),
            Err(SignalError::AboveNyquist { .. })
        ));
        let mut s = ResidualSettings::for_rate(100.0);
        s.noise_from_hz = 40.0;
        assert!(s.check(100.0).is_err());
    }
}
