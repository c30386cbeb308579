#!/usr/bin/env python3
"""Peer timing for the Gaussian fit of one factor (docs/primitives.md).

The same problem as impulso_primitives::fit_gaussian: minimise the RMSE between
clip(h*exp(-(t-b)^2/(2c^2)) - s, 0, 1) and a factor's mean curve (101 points), over
h in [0, 2 max], b in [0, 100], c in [1, 25], s in [-max, max], by scipy's global optimiser
(dual_annealing, seeded, default settings, its own local search), then Nelder-Mead as a polish;
and, for scale, scipy's local least squares (curve_fit, unclamped) from the same start.

    python scripts/primitives_peer.py fixtures/primitives/nmf_k5_factors.csv \
        [fixtures/primitives/scipy_gaussian_fits.csv]

With a second argument, also writes scipy's optimum (dual_annealing seed 0 + Nelder-Mead) for
each of the five factors: the independent reference the Rust fit must match or beat.
"""
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.optimize import curve_fit, dual_annealing, minimize

sys.path.insert(0, str(Path(__file__).resolve().parent / "peers"))
from record import record  # noqa: E402


def reference(path, out):
    data = np.genfromtxt(path, delimiter=",", names=True)
    t = data["percent"]
    with open(out, "w") as f:
        f.write("factor,h,b,c,s,rmse\n")
        for j in range(1, 6):
            y = data[f"factor{j}_mean"]
            peak = y.max()

            def rmse(x):
                g = x[0] * np.exp(-(t - x[1]) ** 2 / (2 * x[2] ** 2)) - x[3]
                return np.sqrt(np.mean((np.clip(g, 0, 1) - y) ** 2))

            bounds = [(0, 2 * peak), (0, 100), (1, 25), (-peak, peak)]
            res = dual_annealing(rmse, bounds, seed=0)
            pol = minimize(rmse, res.x, method="Nelder-Mead", bounds=bounds,
                           options={"xatol": 1e-10, "fatol": 1e-15, "maxfev": 40000})
            best = pol if pol.fun <= res.fun else res
            f.write(f"factor{j}," + ",".join(f"{v:.12g}" for v in best.x) + f",{best.fun:.12g}\n")
    # Two Gaussians over one baseline, for the two factors one Gaussian does not describe.
    two_out = str(out).replace("scipy_gaussian_fits", "scipy_two_gaussian_fits")
    with open(two_out, "w") as f:
        f.write("factor,h1,b1,c1,h2,b2,c2,s,rmse\n")
        for j in (3, 4):
            y = data[f"factor{j}_mean"]
            peak = y.max()

            def rmse2(x):
                g = (x[0] * np.exp(-(t - x[1]) ** 2 / (2 * x[2] ** 2))
                     + x[3] * np.exp(-(t - x[4]) ** 2 / (2 * x[5] ** 2)) - x[6])
                return np.sqrt(np.mean((np.clip(g, 0, 1) - y) ** 2))

            one = [(0, 2 * peak), (0, 100), (1, 25)]
            bounds = one + one + [(-peak, peak)]
            best = None
            for seed in range(4):
                res = dual_annealing(rmse2, bounds, seed=seed)
                pol = minimize(rmse2, res.x, method="Nelder-Mead", bounds=bounds,
                               options={"xatol": 1e-10, "fatol": 1e-15, "maxfev": 40000})
                for r in (res, pol):
                    if best is None or r.fun < best.fun:
                        best = r
            x = best.x
            if x[1] > x[4]:
                x = np.concatenate([x[3:6], x[0:3], x[6:]])
            f.write(f"factor{j}," + ",".join(f"{v:.12g}" for v in x) + f",{best.fun:.12g}\n")


def main(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    t = data["percent"]
    for name in ["factor1", "factor4"]:
        y = data[f"{name}_mean"]
        peak = y.max()

        def rmse(x):
            g = x[0] * np.exp(-(t - x[1]) ** 2 / (2 * x[2] ** 2)) - x[3]
            return np.sqrt(np.mean((np.clip(g, 0, 1) - y) ** 2))

        bounds = [(0, 2 * peak), (0, 100), (1, 25), (-peak, peak)]
        runs = 5
        start = time.perf_counter()
        for seed in range(runs):
            res = dual_annealing(rmse, bounds, seed=seed)
            pol = minimize(rmse, res.x, method="Nelder-Mead", bounds=bounds,
                           options={"xatol": 1e-9, "fatol": 1e-14, "maxfev": 20000})
        da = (time.perf_counter() - start) / runs
        start = time.perf_counter()
        for _ in range(runs):
            p0 = [peak - y.min(), t[np.argmax(y)], 10.0, -y.min()]
            cf, _ = curve_fit(lambda t, h, b, c, s: h * np.exp(-(t - b) ** 2 / (2 * c ** 2)) - s,
                              t, y, p0=p0, bounds=([0, 0, 1, -peak], [2 * peak, 100, 25, peak]))
        lm = (time.perf_counter() - start) / runs
        print(f"{name}: dual_annealing + Nelder-Mead {da * 1e3:.1f} ms (nfev {res.nfev} + {pol.nfev}), "
              f"RMSE {pol.fun:.6f} at h b c s = {np.round(pol.x, 4)}; curve_fit {lm * 1e3:.2f} ms, "
              f"RMSE {rmse(cf):.6f}")
        record(f"scipy/gaussian fit {name} dual_annealing+nelder-mead", da, f"scipy {scipy.__version__}",
               f"mean of {runs} seeds; RMSE {pol.fun:.6f}")
        record(f"scipy/gaussian fit {name} curve_fit", lm, f"scipy {scipy.__version__}",
               f"local least squares from the peak, mean of {runs}")


if __name__ == "__main__":
    if len(sys.argv) > 2:
        reference(sys.argv[1], sys.argv[2])
    main(sys.argv[1])
