"""Reference VAFs of scikit-learn's NMF on the real fixture envelopes, for impulso-nmf's tests.

The matrix V (9 muscle groups x 181 stances * 101 points) is the one `impulso synergies` builds
from fixtures/ceinmsrt-lowerlimb/{walk36,walk45,run81}/emgFilt.sto cut at the stances of XLD.mot
(`--grf ... --clip-negative`): negative envelope samples set to 0, each stance interpolated with a
not-a-knot cubic spline (scipy's CubicSpline, as impulso_core::normalize::time_normalize: the
samples from 3 before the stance to 3 after it) onto 101 points, spline overshoot below 0 set to 0,
stances concatenated in file order. The stance times are taken from the segments.csv that
`impulso synergies` writes (the stance detector is impulso-core's, tested there); everything else
is rebuilt here from the files, and the row sums written to fixtures/nmf/ let the Rust test check
that both sides hold the same matrix.

Run from the repository root:  python scripts/nmf_sklearn_fixture.py
Writes fixtures/nmf/fixture_matrix.csv (row checksums) and fixtures/nmf/sklearn_fixture_vaf.csv.
"""

import csv
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import scipy
import sklearn
from scipy.interpolate import CubicSpline
from sklearn.decomposition import NMF

ROOT = Path(__file__).resolve().parent.parent
TRIALS = ["walk36", "walk45", "run81"]
POINTS = 101
MARGIN = 3


def read_sto(path):
    lines = Path(path).read_text().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    names = lines[end + 1].split()
    data = np.array([[float(x) for x in l.split()] for l in lines[end + 2 :] if l.strip()])
    return names[1:], data[:, 0], data[:, 1:]


def segments_from_impulso(out):
    base = ROOT / "fixtures" / "ceinmsrt-lowerlimb"
    cmd = ["cargo", "run", "--release", "-q", "-p", "impulso-cli", "--", "synergies"]
    cmd += [str(base / t / "emgFilt.sto") for t in TRIALS]
    for t in TRIALS:
        cmd += ["--grf", str(base / t / "XLD.mot")]
    cmd += ["-k", "1", "--starts", "1", "--clip-negative", "-o", str(out)]
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    with open(Path(out) / "segments.csv") as f:
        return list(csv.DictReader(f))


def build_matrix(segments):
    blocks = []
    cache = {}
    for s in segments:
        if s["source"] not in cache:
            names, t, x = read_sto(s["source"])
            cache[s["source"]] = (names, t, np.maximum(x, 0.0))
        names, t, x = cache[s["source"]]
        start, end = float(s["start_s"]), float(s["end_s"])
        a = max(np.searchsorted(t, start, side="left") - MARGIN, 0)
        b = min(np.searchsorted(t, end, side="right") + MARGIN, len(t))
        at = np.array([start + (100.0 * i / (POINTS - 1)) / 100.0 * (end - start) for i in range(POINTS)])
        at = np.clip(at, t[0], t[-1])
        spline = CubicSpline(t[a:b], x[a:b], axis=0, bc_type="not-a-knot")
        blocks.append(np.maximum(spline(at), 0.0).T)
    return names, np.hstack(blocks)


def vafs(V, W, H):
    sse = np.sum((V - W @ H) ** 2)
    centred = np.sum((V - V.mean(axis=1, keepdims=True)) ** 2)
    return 1.0 - sse / np.sum(V**2), 1.0 - sse / centred


def main():
    with tempfile.TemporaryDirectory() as out:
        segments = segments_from_impulso(out)
    names, V = build_matrix(segments)
    m, n = V.shape
    print(f"V: {m} x {n} from {len(segments)} stances", file=sys.stderr)
    dest = ROOT / "fixtures" / "nmf"
    dest.mkdir(parents=True, exist_ok=True)
    with open(dest / "fixture_matrix.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["group", "n_samples", "sum", "sum_of_squares", "max", "value_at_1000"])
        for i, name in enumerate(names):
            w.writerow([name, n, repr(float(V[i].sum())), repr(float((V[i] ** 2).sum())), repr(float(V[i].max())), repr(float(V[i, 1000]))])
    rows = []
    settings = {"default": (1e-4, 200), "tight": (1e-8, 5000)}
    for k in range(1, m + 1):
        row = {"k": k}
        for label, (tol, max_iter) in settings.items():
            model = NMF(n_components=k, init="nndsvda", solver="cd", tol=tol, max_iter=max_iter, random_state=0)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t0 = time.perf_counter()
                W = model.fit_transform(V)
                seconds = time.perf_counter() - t0
            u, c = vafs(V, W, model.components_)
            row.update({f"vaf_{label}": repr(float(u)), f"vaf_centred_{label}": repr(float(c)),
                        f"n_iter_{label}": model.n_iter_, f"seconds_{label}": f"{seconds:.4f}"})
        print(row, file=sys.stderr)
        rows.append(row)
    with open(dest / "sklearn_fixture_vaf.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    meta = {"numpy": np.__version__, "scipy": scipy.__version__, "scikit-learn": sklearn.__version__,
            "settings": {k: {"init": "nndsvda", "solver": "cd", "tol": t, "max_iter": mi, "random_state": 0}
                         for k, (t, mi) in settings.items()},
            "matrix": {"groups": names, "n_samples": n, "stances": len(segments), "points": POINTS}}
    (dest / "sklearn_fixture_meta.json").write_text(json.dumps(meta, indent=2) + "\n")


if __name__ == "__main__":
    main()
