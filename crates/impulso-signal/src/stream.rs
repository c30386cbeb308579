//! Real-time filtering: one sample in, one sample out, no allocation after construction.
//!
//! [`StreamingFilter`] runs the same kernel as [`crate::sosfilt`], so a stream of samples gives
//! exactly (bit for bit) the batch result. [`StreamingEnvelope`] chains a causal band-pass,
//! full-wave rectification and a causal low-pass for on-line EMG envelopes (zero lag is not
//! possible in real time: use the batch [`crate::Envelope`] offline).

use crate::error::{Result, SignalError};
use crate::kernel::{self, State};
use crate::sos::SecondOrderSections;

/// A causal filter that is fed one sample at a time.
#[derive(Debug, Clone)]
pub struct StreamingFilter {
    sos: SecondOrderSections,
    steady: Vec<[f64; 2]>,
    state: Vec<State<1>>,
    primed: bool,
}

impl StreamingFilter {
    /// A filter at rest (zero state), as `scipy.signal.sosfilt` without `zi`.
    pub fn new(sos: SecondOrderSections) -> Self {
        let state = vec![[[0.0]; 2]; sos.len()];
        StreamingFilter {
            steady: sos.steady_state(),
            sos,
            state,
            primed: true,
        }
    }

    /// A filter that starts in the steady state of its first sample (`zi = sosfilt_zi·x₀`), so
    /// that an offset at the start of the stream causes no transient.
    pub fn starting_steady(sos: SecondOrderSections) -> Self {
        let mut filter = Self::new(sos);
        filter.primed = false;
        filter
    }

    /// Sets the state (one `[z0, z1]` per section, scipy's `zi`).
    pub fn set_state(&mut self, state: &[[f64; 2]]) -> Result<()> {
        if state.len() != self.sos.len() {
            return Err(SignalError::InitialConditions {
                expected: 2 * self.sos.len(),
                found: 2 * state.len(),
            });
        }
        if state.iter().flatten().any(|v| !v.is_finite()) {
            return Err(SignalError::invalid(
                "initial conditions",
                "non-finite",
                "must be finite",
            ));
        }
        for (s, z) in self.state.iter_mut().zip(state) {
            *s = [[z[0]], [z[1]]];
        }
        self.primed = true;
        Ok(())
    }

    /// The current state (scipy's `zf`).
    pub fn state(&self) -> Vec<[f64; 2]> {
        self.state.iter().map(|s| [s[0][0], s[1][0]]).collect()
    }

    /// Back to rest (zero state, or waiting for a first sample for [`Self::starting_steady`]).
    pub fn reset(&mut self, steady_start: bool) {
        self.state.iter_mut().for_each(|s| *s = [[0.0]; 2]);
        self.primed = !steady_start;
    }

    /// The sections.
    pub fn sections(&self) -> &SecondOrderSections {
        &self.sos
    }

    /// Filters one sample. A non-finite sample is rejected and leaves the state unchanged.
    #[inline]
    pub fn push(&mut self, x: f64) -> Result<f64> {
        if !x.is_finite() {
            return Err(SignalError::NonFinite { index: 0, value: x });
        }
        if !self.primed {
            for (s, zi) in self.state.iter_mut().zip(&self.steady) {
                *s = [[zi[0] * x], [zi[1] * x]];
            }
            self.primed = true;
        }
        let [y] = kernel::step(self.sos.sections(), &mut self.state, [x]);
        if y.is_finite() {
            Ok(y)
        } else {
            Err(SignalError::Overflow { index: 0 })
        }
    }

    /// Filters a block in place (same result as pushing each sample). On a non-finite sample
    /// the block is filtered up to it and the error gives its index in the block.
    pub fn process(&mut self, block: &mut [f64]) -> Result<()> {
        for (index, v) in block.iter_mut().enumerate() {
            *v = self.push(*v).map_err(|e| match e {
                SignalError::NonFinite { value, .. } => SignalError::NonFinite { index, value },
                SignalError::Overflow { .. } => SignalError::Overflow { index },
                other => other,
            })?;
        }
        Ok(())
    }
}

/// An on-line EMG envelope: causal band-pass, full-wave rectification, causal low-pass.
#[derive(Debug, Clone)]
pub struct StreamingEnvelope {
    band_pass: Option<StreamingFilter>,
    low_pass: StreamingFilter,
}

impl StreamingEnvelope {
    /// From the two filters' sections (`band_pass` may be absent for pre-filtered EMG). The
    /// band-pass starts at rest (it removes the offset); the low-pass starts at rest too.
    pub fn new(band_pass: Option<SecondOrderSections>, low_pass: SecondOrderSections) -> Self {
        StreamingEnvelope {
            band_pass: band_pass.map(StreamingFilter::new),
            low_pass: StreamingFilter::new(low_pass),
        }
    }

    /// One raw EMG sample in, one envelope sample out.
    #[inline]
    pub fn push(&mut self, x: f64) -> Result<f64> {
        let filtered = match &mut self.band_pass {
            Some(f) => f.push(x)?,
            None => x,
        };
        self.low_pass.push(filtered.abs())
    }

    /// Back to rest.
    pub fn reset(&mut self) {
        if let Some(f) = &mut self.band_pass {
            f.reset(false);
        }
        self.low_pass.reset(false);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Butterworth, sosfilt, sosfilt_with_state};

    fn signal() -> Vec<f64> {
        (0..3000)
            .map(|i| 0.3 + (i as f64 * 0.05).sin() + 0.2 * (i as f64 * 1.3).cos())
            .collect()
    }

    #[test]
    fn streaming_equals_batch_bit_for_bit() {
        let sos = Butterworth::band_pass(4, 30.0, 450.0, 2000.0)
            .unwrap()
            .into_sections();
        let x = signal();
        let batch = sosfilt(&sos, &x).unwrap();
        let mut stream = StreamingFilter::new(sos.clone());
        let pushed: Vec<f64> = x.iter().map(|&v| stream.push(v).unwrap()).collect();
        assert_eq!(pushed, batch);

        // Steady start equals batch filtering with zi = sosfilt_zi · x0.
        let mut zi: Vec<[f64; 2]> = sos
            .steady_state()
            .iter()
            .map(|z| [z[0] * x[0], z[1] * x[0]])
            .collect();
        let batch = sosfilt_with_state(&sos, &x, &mut zi).unwrap();
        let mut stream = StreamingFilter::starting_steady(sos);
        let mut block = x.clone();
        stream.process(&mut block).unwrap();
        assert_eq!(block, batch);
        assert_eq!(stream.state(), zi);
    }

    #[test]
    fn non_finite_samples_are_rejected_without_harm() {
        let sos = Butterworth::low_pass(2, 5.0, 100.0)
            .unwrap()
            .into_sections();
        let mut a = StreamingFilter::new(sos.clone());
        let mut b = StreamingFilter::new(sos);
        a.push(1.0).unwrap();
        b.push(1.0).unwrap();
        assert!(a.push(f64::NAN).is_err());
        assert_eq!(a.push(2.0).unwrap(), b.push(2.0).unwrap());
        let mut block = [1.0, 2.0, f64::INFINITY];
        assert!(matches!(
            a.process(&mut block),
            Err(SignalError::NonFinite { index: 2, .. })
        ));
    }

    #[test]
    fn streaming_envelope_of_a_constant_tone() {
        let fs = 2000.0;
        let bp = Butterworth::band_pass(4, 30.0, 450.0, fs)
            .unwrap()
            .into_sections();
        let lp = Butterworth::low_pass(4, 6.0, fs).unwrap().into_sections();
        let mut env = StreamingEnvelope::new(Some(bp), lp);
        let mut last = 0.0;
        for i in 0..8000 {
            let t = i as f64 / fs;
            last = env
                .push(1.0 + (2.0 * std::f64::consts::PI * 100.0 * t).sin())
                .unwrap();
        }
        // The mean of |sin| is 2/π; the offset is removed by the band-pass.
        assert!((last - 2.0 / std::f64::consts::PI).abs() < 0.01, "{last}");
    }
}
