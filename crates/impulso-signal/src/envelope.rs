//! The EMG envelope (SPEC §3): offset removal → band-pass 30–450 Hz → full-wave rectification →
//! low-pass 6 Hz, Butterworth of order 4 applied forward and backward (zero lag), then
//! normalisation to each channel's peak over all the trials of a subject.
//!
//! Every step is configurable in [`EnvelopeSettings`]. The filtering of a zero-lag envelope is
//! exactly `scipy.signal.sosfiltfilt` (default odd padding) of `butter(N, …, output='sos')`:
//!
//! ```text
//! x  ← x − mean(x)                      (offset removal)
//! x  ← sosfiltfilt(butter(N, [30, 450], 'bandpass', fs), x)
//! x  ← |x|
//! x  ← sosfiltfilt(butter(N, 6, 'lowpass', fs), x)
//! ```
//!
//! Channels are processed four at a time in lock-step, the groups in parallel.

use impulso_core::{TimeSeries, Unit};
use rayon::prelude::*;

use crate::butterworth::{Butterworth, check_order};
use crate::error::{Result, SignalError};
use crate::filter::{Padding, ZeroPhase, check_channels, load, store};
use crate::kernel::{self, LANES, State};
use crate::sos::SecondOrderSections;

/// The settings of the envelope pipeline. [`Default`] is SPEC §3: offset removal, band-pass
/// 30–450 Hz, rectification, low-pass 6 Hz, order 4, zero lag.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeSettings {
    /// Subtract each channel's mean before filtering.
    pub remove_offset: bool,
    /// Band-pass edges `(low, high)` in Hz; `None` skips the band-pass (pre-filtered EMG).
    pub band_pass_hz: Option<(f64, f64)>,
    /// Band-pass order (scipy's `N`: `2N` poles).
    pub band_pass_order: usize,
    /// Low-pass cut-off of the rectified signal, Hz; `None` leaves it unsmoothed.
    pub low_pass_hz: Option<f64>,
    /// Low-pass order.
    pub low_pass_order: usize,
    /// Filter forward and backward (zero phase, scipy's `sosfiltfilt`); `false` filters
    /// causally from rest (scipy's `sosfilt`), as a real-time system must.
    pub zero_lag: bool,
}

impl Default for EnvelopeSettings {
    fn default() -> Self {
        EnvelopeSettings {
            remove_offset: true,
            band_pass_hz: Some((30.0, 450.0)),
            band_pass_order: 4,
            low_pass_hz: Some(6.0),
            low_pass_order: 4,
            zero_lag: true,
        }
    }
}

impl EnvelopeSettings {
    /// Sets both filters' order.
    pub fn with_order(mut self, order: usize) -> Self {
        self.band_pass_order = order;
        self.low_pass_order = order;
        self
    }

    /// Checks what can be checked without the sample rate (orders; cut-offs positive and
    /// ordered). [`Envelope::new`] also checks the cut-offs against Nyquist.
    pub fn check(&self) -> Result<()> {
        check_order("band-pass order", self.band_pass_order)?;
        check_order("low-pass order", self.low_pass_order)?;
        if let Some((low, high)) = self.band_pass_hz
            && !(low.is_finite() && high.is_finite() && low > 0.0 && low < high)
        {
            return Err(SignalError::invalid(
                "band-pass",
                format!("{low}–{high} Hz"),
                "needs 0 < low < high (Hz)",
            ));
        }
        if let Some(hz) = self.low_pass_hz
            && !(hz.is_finite() && hz > 0.0)
        {
            return Err(SignalError::invalid(
                "low-pass cut-off",
                hz,
                "must be a positive frequency in Hz",
            ));
        }
        Ok(())
    }
}

/// An envelope pipeline designed for one sample rate.
#[derive(Debug, Clone)]
pub struct Envelope {
    settings: EnvelopeSettings,
    sample_rate_hz: f64,
    band_pass: Option<SecondOrderSections>,
    low_pass: Option<SecondOrderSections>,
}

impl Envelope {
    /// Designs the filters for `sample_rate_hz`; rejects invalid settings and cut-offs at or
    /// above Nyquist.
    pub fn new(settings: &EnvelopeSettings, sample_rate_hz: f64) -> Result<Self> {
        settings.check()?;
        let band_pass = settings
            .band_pass_hz
            .map(|(low, high)| {
                Butterworth::band_pass(settings.band_pass_order, low, high, sample_rate_hz)
                    .map(Butterworth::into_sections)
            })
            .transpose()?;
        let low_pass = settings
            .low_pass_hz
            .map(|hz| {
                Butterworth::low_pass(settings.low_pass_order, hz, sample_rate_hz)
                    .map(Butterworth::into_sections)
            })
            .transpose()?;
        Ok(Envelope {
            settings: settings.clone(),
            sample_rate_hz,
            band_pass,
            low_pass,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &EnvelopeSettings {
        &self.settings
    }

    /// The sample rate the filters are designed for, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The band-pass sections, if any.
    pub fn band_pass(&self) -> Option<&SecondOrderSections> {
        self.band_pass.as_ref()
    }

    /// The low-pass sections, if any.
    pub fn low_pass(&self) -> Option<&SecondOrderSections> {
        self.low_pass.as_ref()
    }

    /// The shortest signal the pipeline accepts (zero lag pads each end).
    pub fn min_len(&self) -> usize {
        let pad = |s: &Option<SecondOrderSections>| {
            s.as_ref().map_or(0, |s| Padding::default().len_for(s))
        };
        if self.settings.zero_lag {
            pad(&self.band_pass).max(pad(&self.low_pass)) + 1
        } else {
            1
        }
    }

    /// Envelopes of equally long raw channels (volts or any unit; the envelope keeps it).
    pub fn apply_channels(&self, channels: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        let len = check_channels(channels)?;
        let stages: Vec<ZeroPhase<'_>> = [&self.band_pass, &self.low_pass]
            .into_iter()
            .flatten()
            .map(|sos| ZeroPhase::new(sos, Padding::default()))
            .collect();
        if self.settings.zero_lag {
            for stage in &stages {
                stage.check_len(len)?;
            }
        } else if len == 0 {
            return Err(SignalError::TooShort { len, padding: 0 });
        }
        let edge = if self.settings.zero_lag {
            stages.iter().map(|s| s.edge).max().unwrap_or(0)
        } else {
            0
        };
        let groups: Vec<Result<Vec<Vec<f64>>>> = channels
            .par_chunks(LANES)
            .map(|group| {
                let mut buf = Vec::new();
                let mut state = Vec::new();
                load::<LANES>(group, &mut buf, edge, len + 2 * edge);
                self.run(&mut buf[..], edge, len, &mut state);
                store(&buf[edge..edge + len], group.len())
            })
            .collect();
        let mut out = Vec::with_capacity(channels.len());
        for group in groups {
            out.extend(group?);
        }
        Ok(out)
    }

    /// The pipeline on interleaved channels `buf[start..start + len]`, in place.
    fn run(
        &self,
        buf: &mut [[f64; LANES]],
        start: usize,
        len: usize,
        state: &mut Vec<State<LANES>>,
    ) {
        if self.settings.remove_offset {
            let mut sum = [0.0; LANES];
            for v in &buf[start..start + len] {
                for l in 0..LANES {
                    sum[l] += v[l];
                }
            }
            let mean = sum.map(|s| s / len as f64);
            for v in &mut buf[start..start + len] {
                for l in 0..LANES {
                    v[l] -= mean[l];
                }
            }
        }
        let filter = |sos: &SecondOrderSections, buf: &mut [[f64; LANES]], state: &mut Vec<_>| {
            if self.settings.zero_lag {
                ZeroPhase::new(sos, Padding::default()).apply(buf, start, len, state);
            } else {
                state.clear();
                state.resize(sos.len(), [[0.0; LANES]; 2]);
                kernel::forward(sos.sections(), state, &mut buf[start..start + len]);
            }
        };
        if let Some(sos) = &self.band_pass {
            filter(sos, buf, state);
        }
        for v in &mut buf[start..start + len] {
            *v = v.map(f64::abs);
        }
        if let Some(sos) = &self.low_pass {
            filter(sos, buf, state);
        }
    }

    /// Envelopes of every column of a uniformly sampled series of raw EMG; the result keeps
    /// the time axis, the channel names and the units.
    pub fn apply(&self, raw: &TimeSeries) -> Result<TimeSeries> {
        let rate = sample_rate(raw)?;
        if ((rate - self.sample_rate_hz) / self.sample_rate_hz).abs() > 1e-6 {
            return Err(SignalError::invalid(
                "sample rate",
                rate,
                format!("the filters were designed for {} Hz", self.sample_rate_hz),
            ));
        }
        let channels: Vec<&[f64]> = raw.columns().iter().map(Vec::as_slice).collect();
        let columns = self.apply_channels(&channels)?;
        Ok(TimeSeries::with_all(
            raw.time().to_vec(),
            raw.names().to_vec(),
            raw.units().to_vec(),
            columns,
        )?)
    }
}

/// Envelopes of every column of `raw` with `settings`, at the series' own sample rate.
pub fn emg_envelope(raw: &TimeSeries, settings: &EnvelopeSettings) -> Result<TimeSeries> {
    Envelope::new(settings, sample_rate(raw)?)?.apply(raw)
}

/// The sample rate of a uniformly sampled series, or an error saying where it is not uniform.
pub fn sample_rate(series: &TimeSeries) -> Result<f64> {
    if let Some(rate) = series.sample_rate() {
        return Ok(rate);
    }
    let time = series.time();
    if time.len() < 2 {
        return Err(SignalError::TooShort {
            len: time.len(),
            padding: 1,
        });
    }
    let expected = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    // The interval that deviates most from the mean one.
    let (index, interval) =
        time.windows(2)
            .map(|w| w[1] - w[0])
            .enumerate()
            .fold((0, expected), |best, (i, dt)| {
                if (dt - expected).abs() > (best.1 - expected).abs() {
                    (i + 1, dt)
                } else {
                    best
                }
            });
    Err(SignalError::NonUniform {
        index,
        interval_s: interval,
        expected_s: expected,
    })
}

/// Per-channel peaks over a set of trials, to normalise envelopes to `[0, 1]` (SPEC §3). Keep
/// it to apply the same normalisation to other trials of the subject.
#[derive(Debug, Clone, PartialEq)]
pub struct PeakNormalization {
    channels: Vec<String>,
    peaks: Vec<f64>,
}

impl PeakNormalization {
    /// The peak (largest value) of each channel of the first trial over all `trials`; every
    /// trial must have those channels.
    pub fn from_trials(trials: &[&TimeSeries]) -> Result<Self> {
        let first = trials
            .first()
            .ok_or_else(|| SignalError::invalid("trials", "[]", "need at least one trial"))?;
        let channels = first.names().to_vec();
        let mut peaks = vec![f64::NEG_INFINITY; channels.len()];
        for (t, trial) in trials.iter().enumerate() {
            for (name, peak) in channels.iter().zip(&mut peaks) {
                let column = trial
                    .column(name)
                    .map_err(|_| SignalError::MissingChannel {
                        trial: t,
                        channel: name.clone(),
                        available: trial.names().join(", "),
                    })?;
                *peak = column.iter().copied().fold(*peak, f64::max);
            }
        }
        Self::new(channels, peaks)
    }

    /// From known peaks (e.g. saved from an earlier run); each must be positive and finite.
    pub fn new(channels: Vec<String>, peaks: Vec<f64>) -> Result<Self> {
        if channels.len() != peaks.len() {
            return Err(SignalError::Core(impulso_core::Error::LengthMismatch {
                what: "peaks".into(),
                expected: channels.len(),
                found: peaks.len(),
            }));
        }
        for (name, &peak) in channels.iter().zip(&peaks) {
            if !(peak.is_finite() && peak > 0.0) {
                return Err(SignalError::ZeroPeak {
                    channel: name.clone(),
                });
            }
        }
        Ok(PeakNormalization { channels, peaks })
    }

    /// The channel names, in order.
    pub fn channels(&self) -> &[String] {
        &self.channels
    }

    /// The peaks, in the order of [`Self::channels`].
    pub fn peaks(&self) -> &[f64] {
        &self.peaks
    }

    /// The peak of `channel`.
    pub fn peak(&self, channel: &str) -> Option<f64> {
        self.channels
            .iter()
            .position(|c| c == channel)
            .map(|i| self.peaks[i])
    }

    /// Divides every column of `envelopes` by its channel's peak (units become
    /// dimensionless). Every column must have a peak.
    pub fn apply(&self, envelopes: &TimeSeries) -> Result<TimeSeries> {
        let mut columns = Vec::with_capacity(envelopes.n_columns());
        for (name, column) in envelopes.names().iter().zip(envelopes.columns()) {
            let peak = self.peak(name).ok_or_else(|| SignalError::MissingChannel {
                trial: 0,
                channel: name.clone(),
                available: self.channels.join(", "),
            })?;
            columns.push(column.iter().map(|v| v / peak).collect());
        }
        let mut out = TimeSeries::new(
            envelopes.time().to_vec(),
            envelopes.names().to_vec(),
            columns,
        )?;
        out = out.with_units(Unit::Dimensionless);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(n: usize, rate: f64) -> TimeSeries {
        let tone = |f: f64| -> Vec<f64> {
            (0..n)
                .map(|i| 0.01 + (2.0 * std::f64::consts::PI * f * i as f64 / rate).sin())
                .collect()
        };
        TimeSeries::uniform(
            0.0,
            rate,
            vec!["a".into(), "b".into()],
            vec![tone(100.0), tone(200.0)],
        )
        .unwrap()
    }

    #[test]
    fn envelope_of_a_tone_is_its_rectified_mean() {
        // A tone inside the pass band: the envelope is the mean of the rectified samples
        // (2/π for a finely sampled sine; 0.6155 for 10 samples a period).
        let series = raw(8000, 2000.0);
        let env = emg_envelope(&series, &EnvelopeSettings::default()).unwrap();
        assert_eq!(env.names(), &["a".to_string(), "b".to_string()]);
        for (c, x) in env.columns().iter().zip(series.columns()) {
            let rectified_mean = x.iter().map(|v| (v - 0.01).abs()).sum::<f64>() / x.len() as f64;
            let mid = c[4000];
            assert!(
                (mid - rectified_mean).abs() < 2e-3,
                "{mid} vs {rectified_mean}"
            );
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let settings = EnvelopeSettings::default();
        assert!(matches!(
            emg_envelope(&raw(8000, 800.0), &settings),
            Err(SignalError::AboveNyquist { .. })
        ));
        assert!(matches!(
            emg_envelope(&raw(20, 2000.0), &settings),
            Err(SignalError::TooShort {
                len: 20,
                padding: 27
            })
        ));
        let bumpy = TimeSeries::new(
            vec![0.0, 0.001, 0.002, 0.0035, 0.0045],
            vec!["a".into()],
            vec![vec![0.0; 5]],
        )
        .unwrap();
        let err = emg_envelope(&bumpy, &settings).unwrap_err();
        assert!(
            matches!(err, SignalError::NonUniform { index: 3, .. }),
            "{err}"
        );
        let bad = EnvelopeSettings {
            band_pass_hz: Some((450.0, 30.0)),
            ..EnvelopeSettings::default()
        };
        assert!(bad.check().is_err());
        assert!(EnvelopeSettings::default().with_order(0).check().is_err());
        let envelope = Envelope::new(&settings, 2000.0).unwrap();
        assert!(envelope.apply(&raw(8000, 1000.0)).is_err());
        let nan = [1.0, f64::NAN];
        assert!(matches!(
            envelope.apply_channels(&[&nan]),
            Err(SignalError::NonFinite { index: 1, .. })
        ));
    }

    #[test]
    fn peak_normalisation_over_trials() {
        let a =
            TimeSeries::uniform(0.0, 10.0, vec!["m".into()], vec![vec![0.0, 2.0, 1.0]]).unwrap();
        let b =
            TimeSeries::uniform(0.0, 10.0, vec!["m".into()], vec![vec![4.0, 1.0, 0.0]]).unwrap();
        let norm = PeakNormalization::from_trials(&[&a, &b]).unwrap();
        assert_eq!(norm.peak("m"), Some(4.0));
        let na = norm.apply(&a).unwrap();
        assert_eq!(na.column("m").unwrap(), &[0.0, 0.5, 0.25]);
        assert_eq!(na.unit(0), Unit::Dimensionless);
        let zero = TimeSeries::uniform(0.0, 10.0, vec!["m".into()], vec![vec![0.0; 3]]).unwrap();
        assert!(matches!(
            PeakNormalization::from_trials(&[&zero]),
            Err(SignalError::ZeroPeak { .. })
        ));
        let other = TimeSeries::uniform(0.0, 10.0, vec!["x".into()], vec![vec![1.0; 3]]).unwrap();
        assert!(matches!(
            PeakNormalization::from_trials(&[&a, &other]),
            Err(SignalError::MissingChannel { trial: 1, .. })
        ));
        assert!(norm.apply(&other).is_err());
    }

    #[test]
    fn causal_envelope_equals_streaming() {
        let settings = EnvelopeSettings {
            zero_lag: false,
            ..EnvelopeSettings::default()
        };
        let series = raw(4000, 2000.0);
        let envelope = Envelope::new(&settings, 2000.0).unwrap();
        let batch = EnvelopeSettings {
            remove_offset: false,
            ..settings
        };
        let batch = Envelope::new(&batch, 2000.0).unwrap();
        let out = batch.apply(&series).unwrap();
        let mut stream = crate::StreamingEnvelope::new(
            envelope.band_pass().cloned(),
            envelope.low_pass().cloned().unwrap(),
        );
        let online: Vec<f64> = series
            .column("a")
            .unwrap()
            .iter()
            .map(|&x| stream.push(x).unwrap())
            .collect();
        assert_eq!(online.as_slice(), out.column("a").unwrap());
    }
}
