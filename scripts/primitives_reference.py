#!/usr/bin/env python3
"""Independent reference for impulso-primitives: scikit-learn NMF of the fixture EMG.

The stance-normalised envelopes come from Impulso's own loader (so that the stances and the
time normalisation are exactly those of impulso_io::load_trial + impulso_core::normalize):

    cargo run -p impulso-primitives --example export_stance_envelopes -- /tmp/stance_env.csv
    python scripts/primitives_reference.py /tmp/stance_env.csv fixtures/primitives

Then, with numpy 2.4 and scikit-learn 1.9 only:
* V (9 channels x 181 stances * 101 points), each channel divided by its peak over all stances
  (SPEC section 4); the cubic-spline time normalisation undershoots zero at 97 of 164 529
  samples (down to -0.0055): those are set to 0, as NMF needs V >= 0;
* sklearn.decomposition.NMF(n_components=5, init='nndsvda', solver='cd', beta_loss=2,
  tol=1e-6, max_iter=20000);
* each factor rescaled so that its weight column peaks at 1 (W[:, j] /= s_j, H[j] *= s_j;
  W H is unchanged), so that H is in the units of the envelopes;
* H cut back into its 181 stances and averaged: mean and sample SD (n - 1) per factor over all
  stances, and the mean per task.

Writes (small):
* nmf_k5_weights.csv  -- contract format: group,factor1..5,factor1_normalised..factor5_normalised
                         (normalised = W / max over factors, per group; SPEC section 4)
* nmf_k5_factors.csv  -- percent, factorJ_mean, factorJ_sd, factorJ_<task> for J = 1..5
* nmf_k5_meta.json    -- settings, versions, VAF, number of stances per task
Nothing in the build runs this script; the Rust tests read its outputs.

With a third argument, also writes a whole synergy directory (contracts.md: weights.csv,
activations.sto, segments.csv, vaf.csv) there, not committed, to run the command on:

    python scripts/primitives_reference.py /tmp/stance_env.csv \
        fixtures/primitives /tmp/synergies
    cargo run -p impulso-cli -- primitives /tmp/synergies -o /tmp/primitives.json
"""
import json
import sys
from pathlib import Path

import numpy as np
import sklearn
from sklearn.decomposition import NMF

K = 5
POINTS = 101


def write_synergy_dir(path, channels, w, h, order, starts, ends, vaf, vaf_centred):
    """The contract files of `impulso synergies` for this factorisation."""
    d = Path(path)
    d.mkdir(parents=True, exist_ok=True)
    w_norm = w / w.max(axis=1, keepdims=True)
    with open(d / "weights.csv", "w") as f:
        cols = [f"factor{j + 1}" for j in range(K)] + [f"factor{j + 1}_normalised" for j in range(K)]
        f.write("group," + ",".join(cols) + "\n")
        for i, name in enumerate(channels):
            f.write(name + "," + ",".join(f"{x:.12g}" for x in list(w[i]) + list(w_norm[i])) + "\n")
    n = h.shape[1]
    with open(d / "activations.sto", "w") as f:
        f.write("activations\nversion=1\n")
        f.write(f"nRows={n}\nnColumns={K + 1}\ninDegrees=no\n")
        f.write("time is the running sample index of the concatenated stances\nendheader\n")
        f.write("time\t" + "\t".join(f"factor{j + 1}" for j in range(K)) + "\n")
        for t in range(n):
            f.write(f"{t}\t" + "\t".join(f"{h[j, t]:.12g}" for j in range(K)) + "\n")
    with open(d / "segments.csv", "w") as f:
        f.write("segment,source,trial,start_s,end_s,first_sample,n_samples,normalised\n")
        for k, (task, _) in enumerate(order):
            f.write(f"{k},{task}/emgFilt.sto,emgFilt,{starts[k]!r},{ends[k]!r},{k * POINTS},{POINTS},true\n")
    with open(d / "vaf.csv", "w") as f:
        f.write(f"k,vaf_uncentred,vaf_centred\n{K},{vaf!r},{vaf_centred!r}\n")


def main(csv_path: str, out_dir: str, synergy_dir=None) -> None:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with open(csv_path) as f:
        header = f.readline().strip().split(",")
    channels = header[5:]
    raw = np.genfromtxt(csv_path, delimiter=",", skip_header=1, dtype=None, encoding=None)
    sources = np.array([r[0] for r in raw])
    stance = np.array([int(r[1]) for r in raw])
    values = np.array([[float(v) for v in list(r)[5:]] for r in raw])  # samples x channels
    n_samples = values.shape[0]
    assert n_samples % POINTS == 0
    n_stances = n_samples // POINTS
    # Stances are contiguous blocks of 101 samples, in file order.
    order = []
    for k in range(n_stances):
        block = slice(k * POINTS, (k + 1) * POINTS)
        assert len(set(sources[block])) == 1 and len(set(stance[block])) == 1
        order.append((sources[k * POINTS], int(stance[k * POINTS])))
    v = values.T.copy()  # channels x samples
    undershoot = int((v < 0).sum())
    v = np.maximum(v, 0.0)
    peaks = v.max(axis=1, keepdims=True)
    v /= peaks
    model = NMF(n_components=K, init="nndsvda", solver="cd", beta_loss="frobenius",
                tol=1e-6, max_iter=20000)
    w = model.fit_transform(v)  # channels x K
    h = model.components_  # K x samples
    scale = w.max(axis=0)
    w = w / scale
    h = h * scale[:, None]
    recon = w @ h
    vaf = 1.0 - ((v - recon) ** 2).sum() / (v ** 2).sum()
    vaf_centred = 1.0 - ((v - recon) ** 2).sum() / ((v - v.mean()) ** 2).sum()
    w_norm = w / w.max(axis=1, keepdims=True)

    with open(out / "nmf_k5_weights.csv", "w") as f:
        cols = [f"factor{j + 1}" for j in range(K)] + [f"factor{j + 1}_normalised" for j in range(K)]
        f.write("group," + ",".join(cols) + "\n")
        for i, name in enumerate(channels):
            row = [f"{x:.9g}" for x in w[i]] + [f"{x:.9g}" for x in w_norm[i]]
            f.write(name + "," + ",".join(row) + "\n")

    pieces = h.reshape(K, n_stances, POINTS)  # factor x stance x point
    tasks = list(dict.fromkeys(s for s, _ in order))
    task_of = np.array([s for s, _ in order])
    with open(out / "nmf_k5_factors.csv", "w") as f:
        cols = ["percent"]
        for j in range(K):
            cols += [f"factor{j + 1}_mean", f"factor{j + 1}_sd"] + [f"factor{j + 1}_{t}" for t in tasks]
        f.write(",".join(cols) + "\n")
        mean = pieces.mean(axis=1)
        sd = pieces.std(axis=1, ddof=1)
        per_task = {t: pieces[:, task_of == t, :].mean(axis=1) for t in tasks}
        for p in range(POINTS):
            row = [f"{p}"]
            for j in range(K):
                row += [f"{mean[j, p]:.9g}", f"{sd[j, p]:.9g}"] + [f"{per_task[t][j, p]:.9g}" for t in tasks]
            f.write(",".join(row) + "\n")

    meta = {
        "what": "scikit-learn NMF of the stance-normalised fixture EMG (walk36, walk45, run81)",
        "script": "scripts/primitives_reference.py",
        "sklearn": sklearn.__version__,
        "numpy": np.__version__,
        "nmf": {"n_components": K, "init": "nndsvda", "solver": "cd", "beta_loss": "frobenius",
                "tol": 1e-6, "max_iter": 20000, "n_iter": int(model.n_iter_)},
        "channels": channels,
        "channel_peaks": [float(x) for x in peaks[:, 0]],
        "negative_samples_set_to_zero": undershoot,
        "points_per_stance": POINTS,
        "stances": {t: int((task_of == t).sum()) for t in tasks},
        "vaf_uncentred": float(vaf),
        "vaf_centred": float(vaf_centred),
        "scaling": "weight columns peak at 1; H carries the amplitude",
    }
    (out / "nmf_k5_meta.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(json.dumps(meta, indent=2))
    if synergy_dir:
        starts = [float(raw[k * POINTS][2]) for k in range(n_stances)]
        ends = [float(raw[k * POINTS][3]) for k in range(n_stances)]
        write_synergy_dir(synergy_dir, channels, w, h, order, starts, ends, vaf, vaf_centred)
    for j in range(K):
        top = np.argsort(-w[:, j])[:3]
        print(f"factor{j + 1}: peak at {np.argmax(mean[j])} %, max {mean[j].max():.3f}; "
              + ", ".join(f"{channels[i]} {w[i, j]:.2f}" for i in top))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
