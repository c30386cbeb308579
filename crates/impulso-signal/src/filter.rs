//! Applying second-order sections: causal (`sosfilt`), zero-phase (`sosfiltfilt`) and
//! multi-channel zero-phase, with scipy's semantics.
//!
//! Zero-phase filtering follows `scipy.signal.sosfiltfilt` with its defaults: the signal is
//! extended at both ends by `padlen` samples (odd extension `2·x₀ − x[k]`, default
//! `padlen = 3·(2·n_sections + 1 − min(#{b2 = 0}, #{a2 = 0}))`), filtered forward from the
//! steady state `zi·x_ext[0]`, filtered backward from `zi·y[last]`, and cut back to its length.
//! The result has zero phase and the squared magnitude response of the filter.

use rayon::prelude::*;

use crate::error::{Result, SignalError, ensure_finite, ensure_finite_output};
use crate::kernel::{self, LANES, State};
use crate::sos::SecondOrderSections;

/// How a signal is extended at its ends before zero-phase filtering (scipy's `padtype`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PadType {
    /// Point-symmetric about the end sample, `2·x₀ − x[k]` (scipy's default).
    #[default]
    Odd,
    /// Mirror-symmetric, `x[k]`.
    Even,
    /// The end sample repeated.
    Constant,
    /// No extension.
    None,
}

/// The extension used by zero-phase filtering: its kind and length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Padding {
    /// Kind of extension.
    pub kind: PadType,
    /// Samples added at each end; `None` is scipy's default for the filter.
    pub len: Option<usize>,
}

impl Padding {
    /// The number of samples added at each end for `sos`.
    pub fn len_for(&self, sos: &SecondOrderSections) -> usize {
        match self.kind {
            PadType::None => 0,
            _ => self.len.unwrap_or_else(|| sos.default_padding()),
        }
    }
}

/// Causal filtering from a zero initial state (`scipy.signal.sosfilt(sos, x)`).
pub fn sosfilt(sos: &SecondOrderSections, input: &[f64]) -> Result<Vec<f64>> {
    let mut state = vec![[0.0; 2]; sos.len()];
    sosfilt_with_state(sos, input, &mut state)
}

/// Causal filtering from the state `state` (one `[z0, z1]` per section, scipy's `zi`); on
/// return `state` holds the final state (scipy's `zf`), so a long signal can be filtered in
/// blocks.
pub fn sosfilt_with_state(
    sos: &SecondOrderSections,
    input: &[f64],
    state: &mut [[f64; 2]],
) -> Result<Vec<f64>> {
    if state.len() != sos.len() {
        return Err(SignalError::InitialConditions {
            expected: 2 * sos.len(),
            found: 2 * state.len(),
        });
    }
    ensure_finite(input)?;
    if let Some(index) = state.iter().flatten().position(|v| !v.is_finite()) {
        return Err(SignalError::invalid(
            "initial conditions",
            state[index / 2][index % 2],
            "must be finite",
        ));
    }
    let mut lanes: Vec<State<1>> = state.iter().map(|z| [[z[0]], [z[1]]]).collect();
    let mut data: Vec<[f64; 1]> = input.iter().map(|&x| [x]).collect();
    kernel::forward(sos.sections(), &mut lanes, &mut data);
    for (z, l) in state.iter_mut().zip(&lanes) {
        *z = [l[0][0], l[1][0]];
    }
    let out: Vec<f64> = data.into_iter().map(|[y]| y).collect();
    ensure_finite_output(&out)?;
    Ok(out)
}

/// Zero-phase filtering with scipy's defaults (`scipy.signal.sosfiltfilt(sos, x)`).
pub fn sosfiltfilt(sos: &SecondOrderSections, input: &[f64]) -> Result<Vec<f64>> {
    sosfiltfilt_with(sos, input, Padding::default())
}

/// Zero-phase filtering with the given padding (`sosfiltfilt(sos, x, padtype, padlen)`).
pub fn sosfiltfilt_with(
    sos: &SecondOrderSections,
    input: &[f64],
    padding: Padding,
) -> Result<Vec<f64>> {
    let zero_phase = ZeroPhase::new(sos, padding);
    let len = check_channels(&[input])?;
    zero_phase.check_len(len)?;
    let mut out = zero_phase.group::<1>(&[input], len)?;
    Ok(out.pop().unwrap_or_default())
}

/// Zero-phase filtering of several channels (each its own signal, all of the same length),
/// four at a time in lock-step and the groups in parallel (rayon). Each channel's result is
/// identical to [`sosfiltfilt_with`] on it alone.
pub fn sosfiltfilt_channels(
    sos: &SecondOrderSections,
    channels: &[&[f64]],
    padding: Padding,
) -> Result<Vec<Vec<f64>>> {
    let zero_phase = ZeroPhase::new(sos, padding);
    let len = check_channels(channels)?;
    zero_phase.check_len(len)?;
    let groups: Vec<Result<Vec<Vec<f64>>>> = channels
        .par_chunks(LANES)
        .map(|group| zero_phase.group::<LANES>(group, len))
        .collect();
    let mut out = Vec::with_capacity(channels.len());
    for group in groups {
        out.extend(group?);
    }
    Ok(out)
}

/// Checks that the channels are non-empty, equally long and finite; returns their length.
pub(crate) fn check_channels(channels: &[&[f64]]) -> Result<usize> {
    let len = channels.first().map_or(0, |c| c.len());
    for (i, c) in channels.iter().enumerate() {
        if c.len() != len {
            return Err(SignalError::Core(impulso_core::Error::LengthMismatch {
                what: format!("channel {i}"),
                expected: len,
                found: c.len(),
            }));
        }
        ensure_finite(c)?;
    }
    Ok(len)
}

/// Interleaves up to `LANES` channels into `buf[start..]` (missing lanes are zero), sizing
/// `buf` to `total` samples.
pub(crate) fn load<const L: usize>(
    group: &[&[f64]],
    buf: &mut Vec<[f64; L]>,
    start: usize,
    total: usize,
) {
    buf.clear();
    buf.resize(total, [0.0; L]);
    for (lane, channel) in group.iter().enumerate() {
        for (slot, &x) in buf[start..].iter_mut().zip(channel.iter()) {
            slot[lane] = x;
        }
    }
}

/// De-interleaves the first `n` lanes of `data`, checking that every value is finite.
pub(crate) fn store<const L: usize>(data: &[[f64; L]], n: usize) -> Result<Vec<Vec<f64>>> {
    (0..n)
        .map(|lane| {
            let column: Vec<f64> = data.iter().map(|v| v[lane]).collect();
            ensure_finite_output(&column)?;
            Ok(column)
        })
        .collect()
}

/// A zero-phase filter ready to run: sections, steady state and padding.
pub(crate) struct ZeroPhase<'a> {
    sos: &'a SecondOrderSections,
    steady: Vec<[f64; 2]>,
    kind: PadType,
    /// Samples added at each end.
    pub(crate) edge: usize,
}

impl<'a> ZeroPhase<'a> {
    pub(crate) fn new(sos: &'a SecondOrderSections, padding: Padding) -> Self {
        ZeroPhase {
            sos,
            steady: sos.steady_state(),
            kind: padding.kind,
            edge: padding.len_for(sos),
        }
    }

    /// scipy requires the signal to be longer than the padding.
    pub(crate) fn check_len(&self, len: usize) -> Result<()> {
        if len > self.edge {
            Ok(())
        } else {
            Err(SignalError::TooShort {
                len,
                padding: self.edge,
            })
        }
    }

    /// Zero-phase filters a group of at most `L` channels of length `len`.
    fn group<const L: usize>(&self, group: &[&[f64]], len: usize) -> Result<Vec<Vec<f64>>> {
        let mut buf = Vec::new();
        let mut state = Vec::new();
        let start = self.edge;
        load::<L>(group, &mut buf, start, len + 2 * start);
        self.apply(&mut buf, start, len, &mut state);
        store(&buf[start..start + len], group.len())
    }

    /// Zero-phase filters `buf[start..start + len]` in place; `buf[start - edge..start]` and
    /// `buf[start + len..start + len + edge]` are overwritten by the extension.
    pub(crate) fn apply<const L: usize>(
        &self,
        buf: &mut [[f64; L]],
        start: usize,
        len: usize,
        state: &mut Vec<State<L>>,
    ) {
        let edge = self.edge;
        let first = buf[start];
        let last = buf[start + len - 1];
        for i in 1..=edge {
            let (left, right) = (buf[start + i], buf[start + len - 1 - i]);
            let (l, r) = match self.kind {
                PadType::Odd => (odd(first, left), odd(last, right)),
                PadType::Even => (left, right),
                PadType::Constant | PadType::None => (first, last),
            };
            buf[start - i] = l;
            buf[start + len - 1 + i] = r;
        }
        let region = &mut buf[start - edge..start + len + edge];
        let sections = self.sos.sections();
        kernel::scaled_state(&self.steady, region[0], state);
        kernel::forward(sections, state, region);
        kernel::scaled_state(&self.steady, region[region.len() - 1], state);
        kernel::backward(sections, state, region);
    }
}

/// `2·end − x`, lane by lane.
#[inline]
fn odd<const L: usize>(end: [f64; L], x: [f64; L]) -> [f64; L] {
    let mut out = [0.0; L];
    for l in 0..L {
        out[l] = 2.0 * end[l] - x[l];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Butterworth;

    #[test]
    fn short_signals_are_rejected() {
        let sos = Butterworth::low_pass(4, 6.0, 100.0)
            .unwrap()
            .into_sections();
        assert_eq!(sos.default_padding(), 15);
        let err = sosfiltfilt(&sos, &[1.0; 15]).unwrap_err();
        assert_eq!(
            err,
            SignalError::TooShort {
                len: 15,
                padding: 15
            }
        );
        assert!(sosfiltfilt(&sos, &[1.0; 16]).is_ok());
        let odd = Butterworth::low_pass(3, 6.0, 100.0)
            .unwrap()
            .into_sections();
        assert_eq!(odd.default_padding(), 12);
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let sos = Butterworth::low_pass(2, 6.0, 100.0)
            .unwrap()
            .into_sections();
        let mut x = vec![0.0; 100];
        x[42] = f64::NAN;
        assert!(matches!(
            sosfilt(&sos, &x),
            Err(SignalError::NonFinite { index: 42, .. })
        ));
        assert!(matches!(
            sosfiltfilt(&sos, &x),
            Err(SignalError::NonFinite { index: 42, .. })
        ));
        let mut state = vec![[0.0; 2]; 3];
        assert!(matches!(
            sosfilt_with_state(&sos, &[1.0], &mut state),
            Err(SignalError::InitialConditions {
                expected: 2,
                found: 6
            })
        ));
    }

    #[test]
    fn constant_signal_passes_a_low_pass_unchanged() {
        let sos = Butterworth::low_pass(4, 6.0, 100.0)
            .unwrap()
            .into_sections();
        let y = sosfiltfilt(&sos, &[3.5; 200]).unwrap();
        assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-12));
        for kind in [PadType::Even, PadType::Constant, PadType::None] {
            let y = sosfiltfilt_with(&sos, &[3.5; 200], Padding { kind, len: None }).unwrap();
            assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-12), "{kind:?}");
        }
    }

    #[test]
    fn channels_equal_single_channel_results_exactly() {
        let sos = Butterworth::band_pass(4, 30.0, 450.0, 2000.0)
            .unwrap()
            .into_sections();
        let channels: Vec<Vec<f64>> = (0..6)
            .map(|c| {
                (0..500)
                    .map(|i| ((i * (c + 3)) as f64 * 0.37).sin())
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = channels.iter().map(Vec::as_slice).collect();
        let together = sosfiltfilt_channels(&sos, &refs, Padding::default()).unwrap();
        for (c, y) in channels.iter().zip(&together) {
            assert_eq!(&sosfiltfilt(&sos, c).unwrap(), y);
        }
    }
}
