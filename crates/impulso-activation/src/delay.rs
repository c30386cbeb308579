//! The electromechanical delay `d`: a whole number of samples at the model's rate.

use crate::{ActivationError, Result};

/// How far a whole number of samples may be from `seconds · rate` (in samples).
const WHOLE_SAMPLE_TOLERANCE: f64 = 1e-6;

/// The electromechanical delay, in samples at a given rate (SPEC §6: 10 ms, global).
///
/// The filter runs at the model's sample rate; a delay that is not a whole number of samples
/// at that rate is rejected (resample the excitations, or choose another delay), never rounded
/// silently.
///
/// ```
/// use impulso_activation::ElectromechanicalDelay;
/// let d = ElectromechanicalDelay::from_seconds(0.01, 100.0).unwrap();
/// assert_eq!(d.samples(), 1);
/// assert!(ElectromechanicalDelay::from_seconds(0.015, 100.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElectromechanicalDelay {
    samples: usize,
    rate: f64,
}

impl ElectromechanicalDelay {
    /// The paper's and CEINMS's default delay, 10 ms.
    pub const DEFAULT_SECONDS: f64 = 0.01;

    /// `seconds` (finite, ≥ 0) at `rate` Hz (finite, > 0); `seconds · rate` must be a whole
    /// number within 10⁻⁶ sample.
    pub fn from_seconds(seconds: f64, rate: f64) -> Result<Self> {
        let invalid = |reason: String| ActivationError::InvalidDelay {
            seconds,
            rate,
            reason,
        };
        if !(rate.is_finite() && rate > 0.0) {
            return Err(invalid(
                "the sample rate must be positive and finite".into(),
            ));
        }
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(invalid("the delay must be finite and not negative".into()));
        }
        let exact = seconds * rate;
        let samples = exact.round();
        if (exact - samples).abs() > WHOLE_SAMPLE_TOLERANCE {
            return Err(invalid(format!(
                "it is {exact} samples, not a whole number: resample the excitations to a \
                 rate that makes it one"
            )));
        }
        Ok(ElectromechanicalDelay {
            samples: samples as usize,
            rate,
        })
    }

    /// `samples` at `rate` Hz.
    pub fn from_samples(samples: usize, rate: f64) -> Result<Self> {
        Self::from_seconds(samples as f64 / rate, rate)
    }

    /// The delay in samples.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The sample rate it was defined at, in Hz.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The delay in seconds.
    pub fn seconds(&self) -> f64 {
        self.samples as f64 / self.rate
    }
}

/// A fixed-length delay line for streaming use: [`DelayLine::push`] returns the sample pushed
/// `d` calls earlier, or the initial value while fewer than `d` samples have been pushed.
/// The buffer is allocated once, at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayLine {
    buffer: Vec<f64>,
    next: usize,
    initial: f64,
}

impl DelayLine {
    /// A line of `delay.samples()` samples, pre-filled with `initial` (0 = muscle at rest).
    pub fn new(delay: ElectromechanicalDelay, initial: f64) -> Self {
        DelayLine {
            buffer: vec![initial; delay.samples()],
            next: 0,
            initial,
        }
    }

    /// Pushes `value`, returns the value `d` samples old.
    #[inline]
    pub fn push(&mut self, value: f64) -> f64 {
        if self.buffer.is_empty() {
            return value;
        }
        let old = std::mem::replace(&mut self.buffer[self.next], value);
        self.next = (self.next + 1) % self.buffer.len();
        old
    }

    /// Empties the line back to its initial value.
    pub fn reset(&mut self) {
        self.buffer.fill(self.initial);
        self.next = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_validation() {
        let d = ElectromechanicalDelay::from_seconds(0.01, 2000.0).unwrap();
        assert_eq!(d.samples(), 20);
        assert!((d.seconds() - 0.01).abs() < 1e-15);
        assert_eq!(
            ElectromechanicalDelay::from_samples(3, 100.0)
                .unwrap()
                .samples(),
            3
        );
        for (s, r) in [
            (0.01, 0.0),
            (-0.01, 100.0),
            (f64::NAN, 100.0),
            (0.013, 100.0),
        ] {
            assert!(
                ElectromechanicalDelay::from_seconds(s, r).is_err(),
                "{s} s at {r} Hz"
            );
        }
        let msg = ElectromechanicalDelay::from_seconds(0.015, 100.0)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("1.5 samples"), "{msg}");
    }

    #[test]
    fn delay_line_shifts_by_d() {
        let mut line = DelayLine::new(ElectromechanicalDelay::from_samples(2, 100.0).unwrap(), 0.0);
        let out: Vec<f64> = [1.0, 2.0, 3.0, 4.0].iter().map(|&v| line.push(v)).collect();
        assert_eq!(out, [0.0, 0.0, 1.0, 2.0]);
        line.reset();
        assert_eq!(line.push(9.0), 0.0);
        let mut none = DelayLine::new(ElectromechanicalDelay::from_samples(0, 100.0).unwrap(), 0.0);
        assert_eq!(none.push(5.0), 5.0);
    }
}
