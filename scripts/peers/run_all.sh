#!/usr/bin/env bash
# The peers of docs/performance.md, measured on the same data as the criterion benchmarks, in
# one session: scipy (EMG envelope, Gaussian fit), scikit-learn (NMF, also against n), OpenSim
# 4.6 (MTU lengths and moment arms, muscle equilibrium, the muscle analysis of a trial).
#
#   scripts/peers/run_all.sh [--python PYTHON] [--big]
#
# Without --python it builds a throwaway venv (python3 -m venv + pip install of the versions
# PEERS.md quotes) in a temporary folder and deletes it at the end. --big adds scikit-learn on
# 16 x 1e6 (about a minute per run). Each figure goes, as one JSON line, to
# target/bench/peers.jsonl (or $IMPULSO_PEERS_JSONL); the machine and its load to
# target/bench/peers-machine.txt. Then
#
#   cargo xtask bench --no-run --peers        # ratios: target/bench/peers.md
#
# Nothing in the build or the tests needs Python: the peers are for comparison only.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PYTHON=""
BIG=()
while [ $# -gt 0 ]; do
    case "$1" in
        --python) PYTHON="$2"; shift 2 ;;
        --big) BIG=(--big); shift ;;
        *) echo "usage: $0 [--python PYTHON] [--big]" >&2; exit 2 ;;
    esac
done

if [ -z "$PYTHON" ]; then
    VENV="$(mktemp -d)"
    trap 'rm -rf "$VENV"' EXIT
    echo "== throwaway venv in $VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check \
        'numpy==2.4.*' 'scipy==1.17.*' 'scikit-learn==1.9.*' 'opensim==4.6.*' threadpoolctl
    PYTHON="$VENV/bin/python"
fi

OUT="${IMPULSO_PEERS_JSONL:-$ROOT/target/bench/peers.jsonl}"
mkdir -p "$(dirname "$OUT")"
: > "$OUT"
MACHINE="$(dirname "$OUT")/peers-machine.txt"
{
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
    echo "cpus: $(nproc)"
    echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "started: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    "$PYTHON" -c 'import numpy, scipy, sklearn, opensim; print("numpy", numpy.__version__, "scipy", scipy.__version__, "scikit-learn", sklearn.__version__, "opensim", opensim.__version__)'
} > "$MACHINE"
cat "$MACHINE"

# numpy's best kernels: OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE (set on some machines for old
# OpenBLAS builds) slow a current numpy down; unset for these commands only.
run() {
    echo "== $*"
    (cd "$ROOT" && env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE IMPULSO_PEERS_JSONL="$OUT" \
        "$PYTHON" "$@" 2> >(grep -v "Couldn't find file" >&2))
}

run scripts/peers/signal_envelope_scipy.py
run scripts/peers/nmf_sklearn.py --scaling "${BIG[@]}"
run scripts/primitives_peer.py fixtures/primitives/nmf_k5_factors.csv
run scripts/osim_peer_timing.py 200
run scripts/peers/opensim_equilibrium.py 200
if [ -f "$ROOT/scripts/model_peer_timing.py" ]; then
    run scripts/model_peer_timing.py 10
fi

{
    echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "finished: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
} >> "$MACHINE"
echo "== $(wc -l < "$OUT") peer figures in $OUT"
