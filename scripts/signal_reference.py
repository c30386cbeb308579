#!/usr/bin/env python3
"""Reference numbers for impulso-signal, computed with scipy (independent of Impulso).

Writes fixtures/signal/:
  designs.json        scipy.signal.butter(N, Wn, btype, fs=fs, output='sos') for N = 1..8, the four
                      band types and three sample rates; with sosfilt_zi and sosfiltfilt's
                      default padlen for each.
  short_signal.f64    a seeded 400-sample test signal (little-endian float64).
  short_outputs.f64   for every design at fs = 2000 Hz, in designs.json order: sosfiltfilt(sos, x)
                      then sosfilt(sos, x, zi=sosfilt_zi(sos)*x[0]) (400 float64 each).
  raw_emg.i16         synthetic raw EMG, 4 channels x 16000 samples at 2000 Hz, int16 counts
                      (1 count = 1 uV), channel-major; see make_raw_emg() for how it is made.
  raw_emg_outputs.f64 on the raw EMG in volts: [0] sosfilt(bp, ch0, zi=sosfilt_zi(bp)*ch0[0]);
                      [1] sosfiltfilt(bp, ch1); [2], [3] the envelope of ch0 and ch2 (mean
                      removed, sosfiltfilt band-pass 30-450 N=4, abs, sosfiltfilt low-pass 6 Hz
                      N=4); 16000 float64 each.
  envelope_100hz.csv  the envelopes of all four channels, each divided by its peak, resampled at
                      100 Hz with scipy.interpolate.CubicSpline(bc_type='not-a-knot').
  manifest.json       what is where, shapes, seeds, versions.
  raw_emg.c3d         the first 2 s of the raw EMG as C3D analog channels (see make_c3d()).

Run from the repository root with a Python that has numpy and scipy (and `c3d` for the C3D file):

    python scripts/signal_reference.py

Nothing in the build or the tests runs it; it is the record of how the numbers were made.
"""
import json
import sys
from pathlib import Path

import numpy as np
import scipy
from scipy import signal
from scipy.interpolate import CubicSpline

OUT = Path("fixtures/signal")
ENVELOPE_SOURCE = Path("fixtures/ceinmsrt-lowerlimb/walk36/emgFilt.sto")
CHANNELS = ["soleus_r", "med_gas_r", "tib_ant_r", "vas_lat_r"]
FS_EMG = 2000.0
N_EMG = 16000  # 8 s
SEED = 20130917


def design_cases():
    """(fs, btype, Wn) for the designs checked; each for orders 1..8."""
    cases = []
    for fs, low, high, stop in [
        (2000.0, 6.0, 30.0, (30.0, 450.0)),
        (100.0, 6.0, 1.0, (0.5, 20.0)),
        (1000.0, 200.0, 400.0, (1.0, 499.0)),
    ]:
        cases.append((fs, "lowpass", low))
        cases.append((fs, "highpass", high))
        cases.append((fs, "bandpass", list(stop)))
        # Band-stop: 45-55 Hz hum at 2 kHz, otherwise the same edges as the band-pass.
        cases.append((fs, "bandstop", [45.0, 55.0] if fs == 2000.0 else list(stop)))
    return cases


def default_padlen(sos):
    """sosfiltfilt's default: 3 * ntaps, ntaps = 2*n_sections + 1 - min(#b2==0, #a2==0)."""
    ntaps = 2 * len(sos) + 1
    ntaps -= min((sos[:, 2] == 0).sum(), (sos[:, 5] == 0).sum())
    return int(3 * ntaps)


def load_envelopes():
    """The CEINMS-RT walk36 normalised envelopes (100 Hz) of CHANNELS."""
    lines = ENVELOPE_SOURCE.read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    labels = lines[end + 1].split()
    data = np.array([[float(v) for v in l.split()] for l in lines[end + 2:] if l.strip()])
    cols = [labels.index(c) for c in CHANNELS]
    return data[:, 0], data[:, cols]


def make_raw_emg():
    """Synthetic raw EMG: for each channel, zero-mean Gaussian noise (seeded PCG64) band-limited
    by sosfilt with butter(2, [20, 400], 'bandpass', fs=2000), scaled to unit rms, multiplied by
    the real envelope (walk36, first 8 s, cubic-spline upsampled to 2000 Hz, times 1 mV), plus a
    per-channel offset and 20 uV of 50-Hz hum; quantised to int16 counts of 1 uV."""
    rng = np.random.default_rng(SEED)
    t_env, env = load_envelopes()
    t = np.arange(N_EMG) / FS_EMG
    shaping = signal.butter(2, [20.0, 400.0], "bandpass", fs=FS_EMG, output="sos")
    offsets_uv = [310.0, -150.0, 80.0, 25.0]
    counts = np.empty((len(CHANNELS), N_EMG), dtype=np.int16)
    for c in range(len(CHANNELS)):
        amplitude = np.clip(CubicSpline(t_env, env[:, c])(t), 0.0, None) * 1000.0  # uV
        noise = signal.sosfilt(shaping, rng.standard_normal(N_EMG))
        noise /= np.sqrt(np.mean(noise**2))
        hum = 20.0 * np.sin(2 * np.pi * 50.0 * t + 0.3 * c)
        uv = offsets_uv[c] + amplitude * noise + hum
        counts[c] = np.clip(np.round(uv), -32768, 32767).astype(np.int16)
    return counts


def envelope(sos_bp, sos_lp, x):
    x = x - np.mean(x)
    x = signal.sosfiltfilt(sos_bp, x)
    return signal.sosfiltfilt(sos_lp, np.abs(x))


def make_c3d(volts, path):
    """A C3D file (python `c3d` package) with the 4 channels' first 2 s as analog data: point
    rate 100 Hz, 20 analog samples per frame, one dummy point, float format, ANALOG:UNITS 'V',
    SCALE 1, OFFSET 0, GEN_SCALE 1 (the writer leaves UNITS out and SCALE/OFFSET empty unless
    told; the C3D specification expects them for analog data, and c3dio requires them)."""
    import c3d

    frames = 200
    per_frame = 20
    writer = c3d.Writer(point_rate=100.0, analog_rate=FS_EMG)
    writer.set_point_labels(["dummy"])
    writer.set_analog_labels(CHANNELS)
    writer.set_analog_scales([1.0] * len(CHANNELS))
    writer.set_analog_offsets([0] * len(CHANNELS))
    writer.set_analog_general_scale(1.0)
    writer.analog_group.add_str("UNITS", "Analog units.", "V" * len(CHANNELS), 1, len(CHANNELS))
    for f in range(frames):
        points = np.zeros((1, 5), dtype=np.float32)
        analog = volts[:, f * per_frame:(f + 1) * per_frame].astype(np.float32)
        writer.add_frames([(points, analog)])
    with open(path, "wb") as handle:
        writer.write(handle)
    # Check that the file reads back.
    with open(path, "rb") as handle:
        reader = c3d.Reader(handle)
        got = np.concatenate([a for (_, _, a) in reader.read_frames()], axis=1)
    assert got.shape == (4, frames * per_frame), got.shape
    assert np.array_equal(got, volts[:, :frames * per_frame].astype(np.float32))
    return {"file": path.name, "frames": frames, "analog_per_frame": per_frame,
            "point_rate": 100.0, "analog_rate": FS_EMG, "labels": CHANNELS,
            "c3d_version": c3d.__version__ if hasattr(c3d, "__version__") else "unknown"}


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    manifest = {"scipy": scipy.__version__, "numpy": np.__version__, "seed": SEED}

    # 1. Designs.
    designs = []
    for fs, btype, wn in design_cases():
        for order in range(1, 9):
            sos = signal.butter(order, wn, btype, fs=fs, output="sos")
            designs.append({
                "order": order, "btype": btype, "wn": wn, "fs": fs,
                "sos": sos.tolist(),
                "zi": signal.sosfilt_zi(sos).tolist(),
                "padlen": default_padlen(sos),
            })
    (OUT / "designs.json").write_text(json.dumps(designs, indent=0))

    # 2. Short-signal filtering for every fs = 2000 design.
    rng = np.random.default_rng(SEED + 1)
    n = 400
    x = np.cumsum(rng.standard_normal(n)) + 0.5 * rng.standard_normal(n)
    x.astype("<f8").tofile(OUT / "short_signal.f64")
    outputs = []
    short = [d for d in designs if d["fs"] == 2000.0]
    for d in short:
        sos = np.array(d["sos"])
        outputs.append(signal.sosfiltfilt(sos, x))
        y, _ = signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * x[0])
        outputs.append(y)
    np.array(outputs, dtype="<f8").tofile(OUT / "short_outputs.f64")
    manifest["short"] = {"n": n, "designs": [designs.index(d) for d in short],
                         "per_design": ["sosfiltfilt", "sosfilt_zi_x0"]}

    # 3. Raw EMG and its envelopes.
    counts = make_raw_emg()
    counts.astype("<i2").tofile(OUT / "raw_emg.i16")
    volts = counts.astype(np.float64) * 1e-6
    bp = signal.butter(4, [30.0, 450.0], "bandpass", fs=FS_EMG, output="sos")
    lp = signal.butter(4, 6.0, "lowpass", fs=FS_EMG, output="sos")
    causal, _ = signal.sosfilt(bp, volts[0], zi=signal.sosfilt_zi(bp) * volts[0, 0])
    envelopes = np.array([envelope(bp, lp, v) for v in volts])
    np.array([causal, signal.sosfiltfilt(bp, volts[1]), envelopes[0], envelopes[2]],
             dtype="<f8").tofile(OUT / "raw_emg_outputs.f64")
    manifest["raw_emg"] = {
        "channels": CHANNELS, "rate": FS_EMG, "n": N_EMG, "volts_per_count": 1e-6,
        "envelope_source": str(ENVELOPE_SOURCE),
        "outputs": ["sosfilt_bp_ch0_zi_x0", "sosfiltfilt_bp_ch1", "envelope_ch0",
                    "envelope_ch2"],
    }

    # 4. Normalised envelopes at 100 Hz (spline from scipy, not Impulso).
    t = np.arange(N_EMG) / FS_EMG
    peaks = envelopes.max(axis=1)
    t100 = np.arange(0, int(t[-1] * 100) + 1) / 100.0
    rows = ["time," + ",".join(CHANNELS)]
    resampled = [CubicSpline(t, envelopes[c] / peaks[c], bc_type="not-a-knot")(t100)
                 for c in range(len(CHANNELS))]
    for i, ti in enumerate(t100):
        rows.append(",".join([repr(float(ti))] + [repr(float(r[i])) for r in resampled]))
    (OUT / "envelope_100hz.csv").write_text("\n".join(rows) + "\n")
    manifest["envelope_100hz"] = {"peaks": peaks.tolist()}

    # 5. C3D file.
    try:
        manifest["c3d"] = make_c3d(volts, OUT / "raw_emg.c3d")
    except ImportError:
        print("python package `c3d` not installed: raw_emg.c3d not written", file=sys.stderr)

    (OUT / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    print("wrote", sorted(p.name for p in OUT.iterdir()))


if __name__ == "__main__":
    main()
