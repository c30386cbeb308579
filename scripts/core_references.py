#!/usr/bin/env python3
"""Reference values for impulso-core's splines, from scipy (an independent implementation).

    /path/to/venv/bin/python scripts/core_references.py   # needs numpy and scipy

Writes fixtures/core/spline_scipy.csv: for a set of irregular knots and values (seeded), the
values and first derivatives of scipy.interpolate.CubicSpline with bc_type 'not-a-knot' and
'natural' at points between (and slightly beyond) the knots.
"""
from pathlib import Path

import numpy as np
import scipy
from scipy.interpolate import CubicSpline

rng = np.random.default_rng(20261212)
x = np.cumsum(rng.uniform(0.05, 0.5, size=17))
y = np.sin(3 * x) + 0.3 * rng.standard_normal(x.size)
at = np.concatenate([np.linspace(x[0] - 0.1, x[-1] + 0.1, 97), x])
rows = ["kind,x,value,derivative"]
for bc in ["not-a-knot", "natural"]:
    s = CubicSpline(x, y, bc_type=bc)
    for t in at:
        rows.append(f"{bc},{float(t)!r},{float(s(t))!r},{float(s(t, 1))!r}")
knots = ["x,y"] + [f"{float(a)!r},{float(b)!r}" for a, b in zip(x, y)]
out = Path(__file__).resolve().parent.parent / "fixtures/core"
out.mkdir(parents=True, exist_ok=True)
(out / "spline_knots.csv").write_text("\n".join(knots) + "\n")
(out / "spline_scipy.csv").write_text("\n".join(rows) + "\n")
print("scipy", scipy.__version__, "rows", len(rows) - 1)
