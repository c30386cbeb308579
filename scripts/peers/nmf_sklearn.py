"""scikit-learn's NMF on the matrices of benches/benches/nmf.rs, for the speed ratio.

The matrices are impulso_nmf::synthetic::planted(16, n, 5, 101, 0.02, 1), rebuilt bit for bit
by planted.py (checked: V[3, 1234] below). scikit-learn runs `NMF(5, init='nndsvda',
solver='cd', tol, max_iter)`, the same algorithm, start and stopping rule as impulso's
`NmfSettings::like_scikit_learn(5, tol, max_iter)`; the script prints the time (best of
--repeat), the iterations and the VAF reached, so that both sides can be compared at the same
stopping point. Each case is timed with BLAS's default thread count and with one BLAS thread
(threadpoolctl), and the faster is recorded: on a loaded 2-core machine OpenBLAS's threads can
make scikit-learn several times slower on small matrices, which would flatter impulso.

With --scaling it also times a fixed 50 iterations (tol = 0) on 16 x n for the n of
benches/benches/scaling.rs (`scaling/nmf`), up to --max-n.

Run: python scripts/peers/nmf_sklearn.py [--big] [--repeat 5] [--scaling]
(unset OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE for this command only, if set, so that numpy runs
its best kernel.)
"""

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import sklearn
from sklearn.decomposition import NMF
from threadpoolctl import threadpool_info, threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from planted import planted  # noqa: E402
from record import record  # noqa: E402


def run(V, tol, max_iter, repeat):
    """Best time over `repeat` fits with each BLAS thread setting; (seconds, iterations, VAF,
    threads of the best: "default" or "1 BLAS thread")."""
    best = None
    for limit, threads in [(None, "default BLAS threads"), (1, "1 BLAS thread")]:
        for _ in range(repeat):
            model = NMF(5, init="nndsvda", solver="cd", tol=tol, max_iter=max_iter)
            with warnings.catch_warnings(), threadpool_limits(limit):
                warnings.simplefilter("ignore")
                t0 = time.perf_counter()
                W = model.fit_transform(V)
                dt = time.perf_counter() - t0
            if best is None or dt < best[0]:
                best = (dt, threads)
    vaf = 1.0 - np.sum((V - W @ model.components_) ** 2) / np.sum(V**2)
    return best[0], model.n_iter_, vaf, best[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--big", action="store_true", help="also 16 x 1e6 (minutes)")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--scaling", action="store_true", help="50 iterations on 16 x n")
    parser.add_argument("--max-n", type=int, default=256_000, help="largest n of --scaling")
    args = parser.parse_args()
    print(f"scikit-learn {sklearn.__version__}, numpy {np.__version__}, "
          f"BLAS {[(i['internal_api'], i.get('architecture'), i.get('num_threads')) for i in threadpool_info()]}")
    V, _, _ = planted(16, 4000, 5, 101, 0.02, 1)
    assert V[3, 1234].hex() == "0x1.a9b68adaa9311p-4", "not impulso's planted matrix"
    for tol, max_iter, label in [(1e-4, 200, "1e-4"), (1e-6, 2000, "1e-6")]:
        dt, it, vaf, threads = run(V, tol, max_iter, args.repeat)
        print(f"16x4000 k=5 tol={tol:g} max_iter={max_iter}: {dt * 1e3:.1f} ms ({threads}), {it} iterations, VAF {vaf:.10f}")
        record(f"scikit-learn/nmf 16x4000 tol {label}", dt, f"scikit-learn {sklearn.__version__}",
               f"best of {args.repeat}, {threads}; {it} iterations, VAF {vaf:.10f}")
    if args.big:
        V, _, _ = planted(16, 1_000_000, 5, 101, 0.02, 1)
        dt, it, vaf, threads = run(V, 1e-4, 200, max(1, args.repeat // 5))
        print(f"16x1000000 k=5 tol=1e-4 max_iter=200: {dt:.2f} s ({threads}), {it} iterations, VAF {vaf:.10f}")
        record("scikit-learn/nmf 16x1000000 tol 1e-4", dt, f"scikit-learn {sklearn.__version__}",
               f"{threads}; {it} iterations, VAF {vaf:.10f}")
    if args.scaling:
        for n in [1_000, 4_000, 16_000, 64_000, 256_000, 1_000_000]:
            if n > args.max_n:
                break
            V, _, _ = planted(16, n, 5, 101, 0.02, 1)
            repeat = args.repeat if n <= 64_000 else 1
            dt, it, vaf, threads = run(V, 0.0, 50, repeat)
            print(f"16x{n} k=5 50 iterations: {dt * 1e3:.1f} ms ({threads}, {it} iterations)")
            record(f"scikit-learn/nmf 16x{n} 50 iterations", dt, f"scikit-learn {sklearn.__version__}",
                   f"best of {repeat}, {threads}; {it} iterations")


if __name__ == "__main__":
    main()
