"""MINPACK lmdif iterates for one-variable problems, from scipy.optimize.leastsq (which is
MINPACK's lmdif), for the unit tests of impulso-osim's `wrap/lmdif1.rs`.

Writes fixtures/osim/wrap/lmdif1_scipy.txt: one line per run,
`case;settings;x0;info;nfev;x;calls` with `calls` every point lmdif evaluated the function at,
in order (space separated, repr floats). Run: /tmp/osim-venv/bin/python scripts/lmdif1_scipy_reference.py
"""

import math
from pathlib import Path

import scipy
from scipy.optimize import leastsq

# (p1, p2, radius) of a torus residual (WrapTorus::calcCircleResids), as in lmdif1.rs's tests.
P1 = (0.09, -0.02, 0.04)
P2 = (-0.03, 0.07, -0.05)
RADIUS = 0.05


def circle(u):
    d = [P2[i] - P1[i] for i in range(3)]
    mag = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    nx, ny, nz = d[0] / mag, d[1] / mag, d[2] / mag
    c2 = 2.0 * (P1[0] * nx + P1[1] * ny + P1[2] * nz)
    c3 = P1[0] * nx + P1[1] * ny
    c4 = nx * nx + ny * ny
    c5 = P1[0] * P1[0] + P1[1] * P1[1]
    return c2 + 2.0 * u - 2.0 * RADIUS * (2.0 * c4 * u + 2.0 * c3) / math.sqrt(
        u * u * c4 + 2.0 * c3 * u + c5
    )


PROBLEMS = {
    "cubic": lambda x: x * x * x - 2.0,
    "exp": lambda x: math.exp(x) - 3.0,
    "atan": lambda x: math.atan(x),
    "no_root": lambda x: x * x + 1.0,
    "circle": circle,
}
# name: (ftol, xtol, maxfev, factor); gtol 0, epsfcn = machine epsilon, mode 1.
SETTINGS = {
    "torus": (1e-4, 1e-4, 500, 0.2),
    "scipy_default": (1.49012e-08, 1.49012e-08, 400, 100.0),
}
RUNS = [
    ("cubic", "torus", 1.0),
    ("cubic", "torus", 0.0),
    ("cubic", "scipy_default", 3.0),
    ("exp", "torus", 0.0),
    ("exp", "scipy_default", -2.0),
    ("atan", "torus", 3.0),
    ("atan", "scipy_default", 1.5),
    ("no_root", "torus", 2.0),
    ("no_root", "scipy_default", 0.5),
    ("circle", "torus", 0.0),
    ("circle", "scipy_default", 0.0),
]


def main():
    lines = [f"# scipy {scipy.__version__} leastsq (MINPACK lmdif); see scripts/lmdif1_scipy_reference.py"]
    for name, settings, x0 in RUNS:
        f = PROBLEMS[name]
        calls = []

        def fun(x):
            calls.append(float(x[0]))
            return [f(float(x[0]))]

        ftol, xtol, maxfev, factor = SETTINGS[settings]
        x, _, info, _, ier = leastsq(
            fun, [x0], full_output=True, ftol=ftol, xtol=xtol, gtol=0.0, maxfev=maxfev,
            factor=factor,
        )
        # leastsq evaluates twice at x0 (its shape check, then scipy's own first call)
        # before lmdif's: the list keeps lmdif's evaluations only.
        assert calls[0] == x0 and calls[1] == x0 and calls[2] == x0
        calls = calls[2:]
        lines.append(
            f"{name};{settings};{x0!r};{ier};{info['nfev']};{float(x[0])!r};"
            + " ".join(repr(c) for c in calls)
        )
    out = Path(__file__).resolve().parent.parent / "fixtures/osim/wrap/lmdif1_scipy.txt"
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
