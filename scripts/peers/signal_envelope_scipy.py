#!/usr/bin/env python3
"""The peer figure for `cargo bench -p impulso-benches --bench signal`: scipy's EMG envelope of
16 channels x 60 s at 2000 Hz (PEERS.md): sosfiltfilt band-pass 30-450 Hz (N = 4), full-wave
rectification, sosfiltfilt low-pass 6 Hz (N = 4), all channels in one call along the last axis.

    python scripts/peers/signal_envelope_scipy.py

Prints the best and the median of 15 runs (one thread; numpy's BLAS is not involved).
"""
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy import signal

sys.path.insert(0, str(Path(__file__).resolve().parent))
from record import record  # noqa: E402

FS = 2000.0
CHANNELS = 16
SECONDS = 60


def main():
    rng = np.random.default_rng(42)
    raw = rng.standard_normal((CHANNELS, int(FS * SECONDS))) * 1e-4
    bp = signal.butter(4, [30.0, 450.0], "bandpass", fs=FS, output="sos")
    lp = signal.butter(4, 6.0, "lowpass", fs=FS, output="sos")

    def envelope():
        return signal.sosfiltfilt(lp, np.abs(signal.sosfiltfilt(bp, raw, axis=-1)), axis=-1)

    envelope()  # warm up
    times = []
    for _ in range(15):
        start = time.perf_counter()
        envelope()
        times.append(time.perf_counter() - start)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}: envelope {CHANNELS} ch x "
          f"{SECONDS} s at {FS:.0f} Hz: best {min(times) * 1e3:.1f} ms, "
          f"median {statistics.median(times) * 1e3:.1f} ms")
    record(f"scipy/envelope {CHANNELS} ch x {SECONDS} s", min(times), f"scipy {scipy.__version__}",
           f"best of 15, median {statistics.median(times) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
