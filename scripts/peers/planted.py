"""numpy mirror of `impulso_nmf::synthetic::planted` (see that module's docs): the same matrix,
bit for bit, built from the same counter-based generator with integer operations and IEEE
+, -, *, / only."""

import numpy as np

GAMMA = 0x9E3779B97F4A7C15
STREAM = 0xD1B54A32D192ED03
MASK = (1 << 64) - 1


def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def uniform(seed, stream, index):
    """The index-th uniform number(s) in [0, 1) of `stream` (index: int or uint64 array)."""
    key = ((seed * GAMMA) & MASK) ^ ((stream * STREAM) & MASK)
    index = np.asarray(index, dtype=np.uint64)
    with np.errstate(over="ignore"):
        z = np.uint64(key) + (index + np.uint64(1)) * np.uint64(GAMMA)
        z = _mix(z)
    return (z >> np.uint64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)


def planted(m, n, k, period, noise, seed):
    """V (m x n), W (m x k), H (k x n)."""
    i = np.arange(m)[:, None]
    j = np.arange(k)[None, :]
    u = uniform(seed, 1, (i * k + j).astype(np.uint64))
    W = np.where(j == i % k, 0.5 + 0.5 * u, 0.25 * u * u * u)
    t = np.arange(n)
    c = (t // period).astype(np.uint64)
    p = (t % period).astype(np.float64) / float(period - 1)
    H = np.zeros((k, n))
    for jj in range(k):
        cell = c * np.uint64(k) + np.uint64(jj)
        centre = (jj + 0.5) / k + 0.05 * (2.0 * uniform(seed, 2, cell) - 1.0)
        x = (p - centre) / (1.0 / k)
        q = 1.0 - x * x
        H[jj] = np.where(np.abs(x) < 1.0, (0.75 + 0.5 * uniform(seed, 3, cell)) * (q * q), 0.0)
    V = np.zeros((m, n))
    for jj in range(k):
        V += W[:, jj : jj + 1] * H[jj : jj + 1, :]
    idx = (t[None, :] * m + np.arange(m)[:, None]).astype(np.uint64)
    V = V + noise * uniform(seed, 4, idx)
    return V, W, H
