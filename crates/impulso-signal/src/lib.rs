//! # impulso-signal
//!
//! The stage that turns raw EMG (and noisy kinematics or forces) into what the model eats
//! (SPEC §3), with filters that agree with `scipy.signal`:
//!
//! * [`butterworth`]: Butterworth low-pass, high-pass, band-pass and band-stop of any order
//!   (1–24) in second-order sections, from cut-offs in Hz and the sample rate — the sections of
//!   `scipy.signal.butter(N, Wn, btype, fs=fs, output='sos')` (bilinear transform of the
//!   pre-warped analog prototype `p_m = −e^{iπm/(2N)}`, scipy's pole–zero pairing);
//! * [`filter`]: causal [`sosfilt`] (with initial conditions, scipy's `zi`/`zf`) and zero-phase
//!   [`sosfiltfilt`] (scipy's defaults: odd extension of `3·(2·n_sections + 1 − …)` samples,
//!   steady-state initial conditions), one or many channels;
//! * [`stream`]: the causal filter and an on-line envelope one sample at a time, no
//!   allocation, bit-for-bit equal to the batch filter (real-time use);
//! * [`envelope`]: offset removal → band-pass 30–450 Hz → full-wave rectification → low-pass
//!   6 Hz (order 4, zero lag by default, all configurable) on an
//!   [`impulso_core::TimeSeries`], and normalisation to each channel's peak over a set of
//!   trials ([`PeakNormalization`], reusable on other trials);
//! * [`residual`]: Winter's residual analysis to choose a low-pass cut-off for markers or forces.
//!
//! Each biquad runs the transposed direct form II, `y = b0·x + z0`, `z0 ← b1·x − a1·y + z1`,
//! `z1 ← b2·x − a2·y` (scipy's `_sosfilt`). Order `N` is scipy's: a band-pass of order 4 has 8
//! poles; zero-phase filtering squares the magnitude response (−6 dB at the cut-off).
//!
//! To line EMG up with kinematics, resample the envelopes onto the kinematics' time base with
//! [`impulso_core::TimeSeries::resample_at`] (not-a-knot cubic spline).
//!
//! This crate does no file I/O. Invalid settings (an order out of range, a cut-off at or above
//! Nyquist), non-finite samples, signals shorter than the padding and non-uniform sampling are
//! errors ([`SignalError`]), never a silent NaN.
//!
//! ## Example
//!
//! ```
//! use impulso_core::TimeSeries;
//! use impulso_signal::{Butterworth, EnvelopeSettings, PeakNormalization, emg_envelope, sosfiltfilt};
//!
//! // Raw EMG at 2 kHz: a 100-Hz burst whose amplitude rises and falls once a second.
//! let rate = 2000.0;
//! let raw: Vec<f64> = (0..6000)
//!     .map(|i| {
//!         let t = i as f64 / rate;
//!         let amplitude = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * t).cos();
//!         0.02 + amplitude * (2.0 * std::f64::consts::PI * 100.0 * t).sin()
//!     })
//!     .collect();
//! let series = TimeSeries::uniform(0.0, rate, vec!["soleus".into()], vec![raw]).unwrap();
//!
//! // SPEC §3: band-pass 30–450 Hz, rectify, low-pass 6 Hz, order 4, zero lag.
//! let envelope = emg_envelope(&series, &EnvelopeSettings::default()).unwrap();
//! let peaks = PeakNormalization::from_trials(&[&envelope]).unwrap();
//! let normalised = peaks.apply(&envelope).unwrap();
//! let soleus = normalised.column("soleus").unwrap();
//! assert!(soleus.iter().cloned().fold(f64::MIN, f64::max) == 1.0);
//!
//! // Onto a 100-Hz kinematics time base.
//! let at: Vec<f64> = (0..300).map(|i| i as f64 / 100.0).collect();
//! let aligned = normalised.resample_at(&at).unwrap();
//! assert_eq!(aligned.len(), 300);
//!
//! // A filter on its own: 4th-order 6-Hz low-pass of 100-Hz marker data, zero lag.
//! let low_pass = Butterworth::low_pass(4, 6.0, 100.0).unwrap();
//! let smooth = sosfiltfilt(low_pass.sections(), &[0.0, 1.0, 0.0, 1.0].repeat(10)).unwrap();
//! assert!((smooth[20] - 0.5).abs() < 0.05);
//! ```

#![deny(missing_docs)]

pub mod butterworth;
mod complex;
pub mod envelope;
pub mod error;
pub mod filter;
mod kernel;
pub mod residual;
pub mod sos;
pub mod stream;

pub use butterworth::{Band, Butterworth};
pub use envelope::{Envelope, EnvelopeSettings, PeakNormalization, emg_envelope, sample_rate};
pub use error::{Result, SignalError};
pub use filter::{
    PadType, Padding, sosfilt, sosfilt_with_state, sosfiltfilt, sosfiltfilt_channels,
    sosfiltfilt_with,
};
pub use residual::{NoiseLine, ResidualAnalysis, ResidualSettings, residual_analysis};
pub use sos::{SecondOrderSections, Section};
pub use stream::{StreamingEnvelope, StreamingFilter};
