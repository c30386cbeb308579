"""Envelopes against scipy: the stored scipy 1.17 outputs the Rust tests use
(fixtures/signal/, scripts/signal_reference.py) and scipy itself, live."""

import numpy as np
import pytest
from scipy import signal as sp

import impulso


def raw_emg(fixtures):
    counts = np.fromfile(fixtures / "signal/raw_emg.i16", dtype="<i2").astype(float)
    return counts.reshape(4, 16000) * 1e-6


def relative_error(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_envelopes_equal_the_stored_scipy_outputs(fixtures):
    raw = raw_emg(fixtures)
    refs = np.fromfile(fixtures / "signal/raw_emg_outputs.f64", dtype="<f8").reshape(-1, 16000)
    env = impulso.envelope(raw, 2000.0)
    assert env.shape == raw.shape
    assert relative_error(env[0], refs[2]) < 1e-9
    assert relative_error(env[2], refs[3]) < 1e-9


def test_envelope_equals_scipy_live(fixtures):
    x = raw_emg(fixtures)[1]
    bp = sp.butter(4, [30, 450], btype="bandpass", fs=2000, output="sos")
    lp = sp.butter(4, 6, fs=2000, output="sos")
    expected = sp.sosfiltfilt(lp, np.abs(sp.sosfiltfilt(bp, x - x.mean())))
    assert relative_error(impulso.envelope(x, 2000.0), expected) < 1e-9
    causal = sp.sosfilt(lp, np.abs(sp.sosfilt(bp, x - x.mean())))
    assert relative_error(impulso.envelope(x, 2000.0, zero_lag=False), causal) < 1e-9


def test_streaming_equals_the_causal_batch_in_any_blocks(fixtures):
    raw = raw_emg(fixtures)[:, :3000]
    batch = impulso.envelope(raw, 2000.0, zero_lag=False, remove_offset=False)
    stream = impulso.StreamingEnvelope(2000.0, channels=4)
    parts = [stream.process(np.ascontiguousarray(raw[:, a:b])) for a, b in [(0, 1), (1, 700), (700, 3000)]]
    np.testing.assert_array_equal(np.concatenate(parts, axis=1), batch)
    stream.reset()
    np.testing.assert_array_equal(stream.process(raw), batch)


def test_non_contiguous_is_accepted_with_a_copy(fixtures):
    raw = raw_emg(fixtures)
    strided = np.asfortranarray(raw)
    np.testing.assert_array_equal(impulso.envelope(strided, 2000.0), impulso.envelope(raw, 2000.0))
    np.testing.assert_array_equal(impulso.envelope(raw[:, ::2], 1000.0, band_pass=(30, 450), low_pass=6),
                                  impulso.envelope(raw[:, ::2].copy(), 1000.0))


def test_bad_input_is_a_clear_exception():
    with pytest.raises(TypeError, match="raw: expected dtype float64, got float32"):
        impulso.envelope(np.zeros(100, dtype=np.float32), 2000.0)
    with pytest.raises(TypeError, match="raw: expected a numpy.ndarray"):
        impulso.envelope([0.0] * 100, 2000.0)
    with pytest.raises(ValueError, match=r"raw: expected shape \(samples,\) or \(channels, samples\), got \[2, 3, 4\]"):
        impulso.envelope(np.zeros((2, 3, 4)), 2000.0)
    x = np.zeros((2, 500))
    x[1, 7] = np.inf
    with pytest.raises(ValueError, match="raw: inf at row 1, column 7"):
        impulso.envelope(x, 2000.0)
    with pytest.raises(impulso.SignalError, match="Nyquist"):
        impulso.envelope(np.zeros(500), 2000.0, low_pass=1500.0)
    with pytest.raises(ValueError, match=r"block: expected shape \(3, samples\)"):
        impulso.StreamingEnvelope(2000.0, channels=3).process(np.zeros((2, 10)))
