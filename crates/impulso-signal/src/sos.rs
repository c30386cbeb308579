//! Second-order sections: a cascade of biquads `H(z) = Π_s (b0 + b1 z⁻¹ + b2 z⁻²) /
//! (1 + a1 z⁻¹ + a2 z⁻²)`, the numerically sound way to run an IIR filter (scipy's `sos`).

use crate::error::{Result, SignalError};

/// One biquad: numerator `b` and denominator `a` (with `a[0] = 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator `b0, b1, b2`.
    pub b: [f64; 3],
    /// Denominator `1, a1, a2`.
    pub a: [f64; 3],
}

impl Section {
    /// The section's gain at 0 Hz, `Σb / Σa`.
    pub fn dc_gain(&self) -> f64 {
        self.b.iter().sum::<f64>() / self.a.iter().sum::<f64>()
    }

    /// Steady-state state of the transposed direct form II for a unit constant input (scipy's
    /// `lfilter_zi` for one section): the solution of `zi = A·zi + B`.
    pub fn unit_step_state(&self) -> [f64; 2] {
        let [b0, b1, b2] = self.b;
        let [_, a1, a2] = self.a;
        let rhs = [b1 - a1 * b0, b2 - a2 * b0];
        let z0 = (rhs[0] + rhs[1]) / (1.0 + a1 + a2);
        [z0, (1.0 + a1) * z0 - rhs[0]]
    }

    /// True when both poles lie strictly inside the unit circle (`|a2| < 1`, `|a1| < 1 + a2`).
    pub fn is_stable(&self) -> bool {
        let [_, a1, a2] = self.a;
        a2.abs() < 1.0 && a1.abs() < 1.0 + a2
    }

    /// True for a first-order section (`b2 = a2 = 0`).
    pub fn is_first_order(&self) -> bool {
        self.b[2] == 0.0 && self.a[2] == 0.0
    }
}

/// A validated cascade of second-order sections: finite coefficients, `a0 = 1`, every section
/// stable.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrderSections {
    sections: Vec<Section>,
}

impl SecondOrderSections {
    /// Validates the sections; a section with `a0 ≠ 1` is divided through by `a0`.
    pub fn new(mut sections: Vec<Section>) -> Result<Self> {
        if sections.is_empty() {
            return Err(SignalError::invalid(
                "second-order sections",
                "[]",
                "need at least one section",
            ));
        }
        for (index, s) in sections.iter_mut().enumerate() {
            let invalid = |reason: &str| SignalError::InvalidSection {
                section: index,
                reason: reason.to_string(),
            };
            if s.b.iter().chain(&s.a).any(|c| !c.is_finite()) {
                return Err(invalid("non-finite coefficient"));
            }
            if s.a[0] == 0.0 {
                return Err(invalid("a0 must not be zero"));
            }
            if s.a[0] != 1.0 {
                let a0 = s.a[0];
                s.b.iter_mut().chain(s.a.iter_mut()).for_each(|c| *c /= a0);
            }
            if !s.is_stable() {
                return Err(invalid(
                    "poles on or outside the unit circle: the filter is unstable (a cut-off \
                     very low for the sample rate can cause this)",
                ));
            }
        }
        Ok(SecondOrderSections { sections })
    }

    /// From rows `[b0, b1, b2, a0, a1, a2]`, as scipy's `sos` array.
    pub fn from_rows(rows: &[[f64; 6]]) -> Result<Self> {
        Self::new(
            rows.iter()
                .map(|r| Section {
                    b: [r[0], r[1], r[2]],
                    a: [r[3], r[4], r[5]],
                })
                .collect(),
        )
    }

    /// Rows `[b0, b1, b2, a0, a1, a2]`, as scipy's `sos` array.
    pub fn rows(&self) -> Vec<[f64; 6]> {
        self.sections
            .iter()
            .map(|s| [s.b[0], s.b[1], s.b[2], s.a[0], s.a[1], s.a[2]])
            .collect()
    }

    /// The sections.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// Number of sections.
    pub fn len(&self) -> usize {
        self.sections.len()
    }

    /// Always false (a cascade has at least one section).
    pub fn is_empty(&self) -> bool {
        self.sections.is_empty()
    }

    /// Gain at 0 Hz.
    pub fn dc_gain(&self) -> f64 {
        self.sections.iter().map(Section::dc_gain).product()
    }

    /// Magnitude of the frequency response at `frequency_hz` for data sampled at
    /// `sample_rate_hz`.
    pub fn gain_at(&self, frequency_hz: f64, sample_rate_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * frequency_hz / sample_rate_hz;
        // Evaluate each polynomial in z⁻¹ = e^{−iw}.
        let eval = |c: &[f64; 3]| {
            let re = c[0] + c[1] * w.cos() + c[2] * (2.0 * w).cos();
            let im = -c[1] * w.sin() - c[2] * (2.0 * w).sin();
            re.hypot(im)
        };
        self.sections
            .iter()
            .map(|s| eval(&s.b) / eval(&s.a))
            .product()
    }

    /// Initial state for a steady-state response to a unit step (scipy's `sosfilt_zi`): multiply
    /// by the first sample to start a filter without a transient.
    pub fn steady_state(&self) -> Vec<[f64; 2]> {
        let mut scale = 1.0;
        self.sections
            .iter()
            .map(|s| {
                let [z0, z1] = s.unit_step_state();
                let state = [scale * z0, scale * z1];
                scale *= s.dc_gain();
                state
            })
            .collect()
    }

    /// Samples of padding at each end that scipy's `sosfiltfilt` uses by default:
    /// `3·(2·n_sections + 1 − min(#{b2 = 0}, #{a2 = 0}))`.
    pub fn default_padding(&self) -> usize {
        let zero_b2 = self.sections.iter().filter(|s| s.b[2] == 0.0).count();
        let zero_a2 = self.sections.iter().filter(|s| s.a[2] == 0.0).count();
        3 * (2 * self.sections.len() + 1 - zero_b2.min(zero_a2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        let ok = SecondOrderSections::from_rows(&[[1.0, 0.0, 0.0, 2.0, 0.5, 0.0]]).unwrap();
        assert_eq!(ok.rows()[0], [0.5, 0.0, 0.0, 1.0, 0.25, 0.0]);
        let unstable = SecondOrderSections::from_rows(&[[1.0, 0.0, 0.0, 1.0, -2.0, 1.0]]);
        assert!(matches!(
            unstable,
            Err(SignalError::InvalidSection { section: 0, .. })
        ));
        assert!(SecondOrderSections::from_rows(&[]).is_err());
        assert!(SecondOrderSections::from_rows(&[[f64::NAN, 0.0, 0.0, 1.0, 0.0, 0.0]]).is_err());
        assert!(SecondOrderSections::from_rows(&[[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]]).is_err());
    }

    #[test]
    fn steady_state_solves_the_fixed_point() {
        let s = Section {
            b: [0.2, 0.3, 0.1],
            a: [1.0, -0.5, 0.2],
        };
        let [z0, z1] = s.unit_step_state();
        // With input 1 and output H(1), the state must reproduce itself.
        let y = s.b[0] + z0;
        assert!((y - s.dc_gain()).abs() < 1e-15);
        assert!((s.b[1] - s.a[1] * y + z1 - z0).abs() < 1e-15);
        assert!((s.b[2] - s.a[2] * y - z1).abs() < 1e-15);
    }
}
