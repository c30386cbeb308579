"""The bindings' overhead against the same work in Rust, and the envelope and NMF against scipy
and scikit-learn, in one run (docs/python.md, "Speed").

    cargo build -p impulso-py --example overhead [--release]   # the Rust side, same profile as the wheel
    python python/bench/overhead.py target/debug/examples/overhead [--rounds 5] [--evaluations 20000]

Each figure is the best of ``rounds`` interleaved rounds (the machine is shared): a whole-trial
open-loop run of walk45 (34 MTUs, 6 DOFs, elastic tendon, EMG-driven) through ``Model.run`` and
through the Rust API (and the same run with every one of its arrays read, which makes them); a calibration on four stances (walk36 and run81, stances 10 and 30) through
``calibrate`` and through ``CalibrationProblem``; the envelope of 4 × 16000 samples against
scipy's ``sosfiltfilt`` chain; a rank-4 NMF of walk36's envelopes (9 × 6097), 200 HALS iterations
and to scikit-learn's stopping rule at tol 1e-4, against scikit-learn's ``NMF(solver='cd')`` with the
same start (scikit-learn the faster of OpenBLAS's default threads and one thread).

Wall and CPU times are both given: the CPU time (all the process's threads, from
/proc/self/task/*/schedstat on both sides) excludes the waits a loaded machine adds. With
``RAYON_NUM_THREADS=1`` in the environment (both sides inherit it) no worker spins while waiting
for work, and the CPU times compare the same single-threaded work.
"""

import argparse
import glob
import math
import subprocess
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from scipy import signal as sp
from sklearn.decomposition import NMF
from threadpoolctl import threadpool_limits

import impulso

ROOT = Path(__file__).resolve().parents[2]
F = ROOT / "fixtures"
RT = F / "ceinmsrt-lowerlimb"


def cpu_seconds():
    """CPU time used so far by all this process's threads, s, read as the Rust side reads it
    (the first field of each /proc/self/task/*/schedstat, ns); NaN without them."""
    try:
        return sum(int(Path(f).read_text().split()[0]) for f in glob.glob("/proc/self/task/*/schedstat")) * 1e-9 or math.nan
    except (OSError, ValueError, IndexError):
        return math.nan


def best(f, repeats):
    return best_both(f, repeats)[0]


def best_both(f, repeats):
    """The best wall time and the best CPU time of ``repeats`` calls of ``f``."""
    times, cpus = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), cpu_seconds()
        f()
        times.append(time.perf_counter() - t)
        cpus.append(cpu_seconds() - c)
    return min(times), min(cpus)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("rust", help="the overhead example binary (cargo build -p impulso-py --example overhead)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--evaluations", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=10)
    args = ap.parse_args()

    subject_file = Path(tempfile.mkdtemp()) / "gait2392.json"
    subject = impulso.Subject.from_osim(F / "models/gait2392_thelen2003muscle.osim", curves="ceinms")
    subject.save(subject_file)
    mapping = (RT / "emg_mapping.json").read_text()
    walk45, walk36, run81 = (impulso.load_trial(RT / n) for n in ("walk45", "walk36", "run81"))

    model = impulso.Model(subject)

    def py_run():
        model.run(walk45, emg_mapping=mapping)

    def py_run_read():
        # The run and every one of its arrays read (each quantity's columns gathered once).
        model.run(walk45, emg_mapping=mapping).quantities

    def py_calibrate():
        return impulso.calibrate(subject, [walk36, run81], dofs=subject.dofs, stances=[10, 30], lead_in=0.3,
                                 emg_mapping=mapping, max_evaluations=args.evaluations, seed=1)

    # rows[work][clock] = (Python times, Rust times); clock 0 is wall time, 1 CPU time.
    rows = {name: (([], []), ([], [])) for name in ("run", "run_read", "calibrate")}

    def add(name, python, rust):
        for clock in (0, 1):
            rows[name][clock][0].append(python[clock])
            rows[name][clock][1].append(rust[clock])

    values = set()
    for _ in range(args.rounds):
        out = subprocess.run([args.rust, str(subject_file), str(F), str(args.evaluations), str(args.repeats)],
                             check=True, capture_output=True, text=True).stdout.split("\n")
        rust = {line.split()[0]: [float(v) for v in line.split()[1:]] for line in out if line}
        values.add(rust["calibrate"][1])
        add("run", best_both(py_run, args.repeats), rust["run"])
        add("run_read", best_both(py_run_read, args.repeats), rust["run"])
        t, c = time.perf_counter(), cpu_seconds()
        values.add(py_calibrate().best_value)
        add("calibrate", (time.perf_counter() - t, cpu_seconds() - c), (rust["calibrate"][0], rust["calibrate"][2]))
    assert len(values) == 1, f"the bindings and Rust disagree: {values}"
    for clock, title in [(0, "wall"), (1, "CPU")]:
        print(f"{'work (' + title + ' time)':<34} {'Python':>10} {'Rust':>10} {'overhead':>9}")
        for name, label in [("run", "whole-trial run (walk45)"), ("run_read", "the same, every array read"),
                            ("calibrate", f"calibration ({args.evaluations} evaluations)")]:
            p, r = min(rows[name][clock][0]), min(rows[name][clock][1])
            print(f"{label:<34} {p * 1e3:8.1f} ms {r * 1e3:8.1f} ms {100 * (p / r - 1):+8.1f} %")

    counts = np.fromfile(F / "signal/raw_emg.i16", dtype="<i2").astype(float)
    raw = counts.reshape(4, 16000) * 1e-6
    bp = sp.butter(4, [30, 450], btype="bandpass", fs=2000, output="sos")
    lp = sp.butter(4, 6, fs=2000, output="sos")

    def scipy_envelope():
        x = raw - raw.mean(axis=1, keepdims=True)
        return sp.sosfiltfilt(lp, np.abs(sp.sosfiltfilt(bp, x, axis=1)), axis=1)

    assert np.max(np.abs(impulso.envelope(raw, 2000.0) - scipy_envelope())) < 1e-9 * np.max(np.abs(scipy_envelope()))
    sto = impulso.read_storage(RT / "walk36/emgFilt.sto")
    v = np.ascontiguousarray(np.clip(sto.data.T, 0.0, None))

    def sklearn_nmf(tol, iterations):
        def fit():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                NMF(n_components=4, init="nndsvda", solver="cd", tol=tol, max_iter=iterations).fit_transform(v.T)
        return fit

    def impulso_nmf(tol, iterations):
        return lambda: impulso.synergies(v, 4, starts=1, stopping="violation", tol=tol, max_iter=iterations)

    def sklearn_best(fit):
        # As docs/performance.md: OpenBLAS's default threads and one thread, the faster.
        default = min(best(fit, args.repeats) for _ in range(args.rounds))
        with threadpool_limits(limits=1):
            single = min(best(fit, args.repeats) for _ in range(args.rounds))
        return min(default, single)

    print(f"{'work':<34} {'Impulso':>10} {'reference':>10} {'speed-up':>9}")
    for label, ours, theirs, reference in [
        ("envelope 4 x 16000 vs scipy", lambda: impulso.envelope(raw, 2000.0), scipy_envelope,
         lambda f: min(best(f, args.repeats) for _ in range(args.rounds))),
        ("NMF k=4, tol 1e-4 vs scikit-learn", impulso_nmf(1e-4, 1000), sklearn_nmf(1e-4, 1000), sklearn_best),
        ("NMF k=4, 200 it. vs scikit-learn", impulso_nmf(1e-12, 200), sklearn_nmf(1e-12, 200), sklearn_best),
    ]:
        a = min(best(ours, args.repeats) for _ in range(args.rounds))
        b = reference(theirs)
        print(f"{label:<34} {a * 1e3:8.2f} ms {b * 1e3:8.2f} ms {b / a:8.1f} x")


if __name__ == "__main__":
    main()
