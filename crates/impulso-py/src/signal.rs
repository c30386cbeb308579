//! EMG envelopes (`impulso-signal`): `envelope` over whole recordings and the on-line
//! `StreamingEnvelope`.

use impulso_signal::{Envelope, EnvelopeSettings, StreamingEnvelope as RustStreaming};
use numpy::IntoPyArray;
use numpy::PyArrayDyn;
use numpy::ndarray::{ArrayD, IxDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::Input;
use crate::errors::{Raise, SignalError};

/// The envelope pipeline's settings from the keyword arguments.
fn design(
    fs: f64,
    band_pass: Option<(f64, f64)>,
    low_pass: Option<f64>,
    order: usize,
    remove_offset: bool,
    zero_lag: bool,
) -> PyResult<Envelope> {
    let settings = EnvelopeSettings {
        remove_offset,
        band_pass_hz: band_pass,
        band_pass_order: order,
        low_pass_hz: low_pass,
        low_pass_order: order,
        zero_lag,
    };
    Envelope::new(&settings, fs).raise::<SignalError>()
}

/// Linear envelopes of raw EMG (SPEC §3): offset removed, Butterworth band-pass, full-wave
/// rectification, Butterworth low-pass, each applied forward and backward (scipy's
/// `sosfiltfilt` of `butter(order, …, output='sos')`; `zero_lag=False` filters causally, as
/// `sosfilt`). `raw` is (samples,) or (channels, samples), time along the last axis as in
/// scipy; the result has its shape. No peak normalisation.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (raw, fs, *, band_pass = Some((30.0, 450.0)), low_pass = Some(6.0), order = 4, remove_offset = true, zero_lag = true))]
pub(crate) fn envelope<'py>(
    py: Python<'py>,
    raw: &Bound<'py, PyAny>,
    fs: f64,
    band_pass: Option<(f64, f64)>,
    low_pass: Option<f64>,
    order: usize,
    remove_offset: bool,
    zero_lag: bool,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let input = Input::new(raw, "raw")?;
    input.expect_ndim(&[1, 2], "(samples,) or (channels, samples)")?;
    let shape = input.shape().to_vec();
    let samples = shape.last().copied().unwrap_or(0);
    if samples == 0 {
        return Err(input.shape_error("with at least one sample"));
    }
    let envelope = design(fs, band_pass, low_pass, order, remove_offset, zero_lag)?;
    let values = input.values()?;
    let out = py
        .detach(|| {
            let channels: Vec<&[f64]> = values.chunks(samples).collect();
            envelope.apply_channels(&channels)
        })
        .raise::<SignalError>()?;
    ArrayD::from_shape_vec(IxDyn(&shape), out.concat())
        .map(|a| a.into_pyarray(py))
        .map_err(crate::arrays::internal_shape_error)
}

/// The on-line envelope: causal band-pass, rectification, causal low-pass, one sample in and
/// one out per channel (bit-identical to `envelope(..., zero_lag=False, remove_offset=False)`).
#[pyclass(module = "impulso")]
pub(crate) struct StreamingEnvelope {
    channels: Vec<RustStreaming>,
}

#[pymethods]
impl StreamingEnvelope {
    /// `channels` independent envelopes at `fs` Hz.
    #[new]
    #[pyo3(signature = (fs, *, channels = 1, band_pass = Some((30.0, 450.0)), low_pass = 6.0, order = 4))]
    fn new(
        fs: f64,
        channels: usize,
        band_pass: Option<(f64, f64)>,
        low_pass: f64,
        order: usize,
    ) -> PyResult<Self> {
        if channels == 0 {
            return Err(PyValueError::new_err("channels: must be at least 1"));
        }
        let design = design(fs, band_pass, Some(low_pass), order, false, false)?;
        let low = design
            .low_pass()
            .cloned()
            .ok_or_else(|| PyValueError::new_err("low_pass: a low-pass cut-off is needed"))?;
        let one = RustStreaming::new(design.band_pass().cloned(), low);
        Ok(StreamingEnvelope {
            channels: vec![one; channels],
        })
    }

    /// Filters a block: (samples,) for one channel or (channels, samples); returns the
    /// envelope samples, same shape. The filters' state carries over to the next block.
    fn process<'py>(
        &mut self,
        py: Python<'py>,
        block: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let input = Input::new(block, "block")?;
        let n = self.channels.len();
        let shape = input.shape().to_vec();
        let ok = match shape.as_slice() {
            [_] => n == 1,
            [c, _] => *c == n,
            _ => false,
        };
        if !ok {
            let expected = if n == 1 {
                "(samples,) or (1, samples)".to_string()
            } else {
                format!("({n}, samples)")
            };
            return Err(input.shape_error(&expected));
        }
        let values = input.values()?;
        let samples = shape.last().copied().unwrap_or(0).max(1);
        let channels = &mut self.channels;
        let out = py
            .detach(|| {
                let mut out = Vec::with_capacity(values.len());
                for (filter, channel) in channels.iter_mut().zip(values.chunks(samples)) {
                    for &x in channel {
                        out.push(filter.push(x)?);
                    }
                }
                Ok::<_, impulso_signal::SignalError>(out)
            })
            .raise::<SignalError>()?;
        ArrayD::from_shape_vec(IxDyn(&shape), out)
            .map(|a| a.into_pyarray(py))
            .map_err(crate::arrays::internal_shape_error)
    }

    /// Back to rest.
    fn reset(&mut self) {
        self.channels.iter_mut().for_each(RustStreaming::reset);
    }
}
