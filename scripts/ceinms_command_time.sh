#!/usr/bin/env bash
# Whole-command time of `impulso ceinms run` on CEINMS's walk36 case (fixtures/ceinms-reference),
# the figure PEERS.md gives for CEINMS 0.9 as 161 ms (stiff) and 332 ms (elastic): read the four
# XML files and the .sto inputs, run 1000 frames of 34 MTUs, write the eight output files.
#
# Prints the median wall time and the median CPU time (user + sys) of RUNS runs. Impulso writes
# its files atomically (written, flushed to disk, renamed): on a busy disk the flushes dominate
# the wall time; OUTDIR=/dev/shm measures without them.
#
# Usage: [OUTDIR=dir] scripts/ceinms_command_time.sh [RUNS]   (default 20; release build)
set -euo pipefail
runs=${1:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release -q -p impulso-cli --manifest-path "$root/Cargo.toml"
bin="$root/target/release/impulso"
in="$root/fixtures/ceinms-reference/inputs"
out=$(mktemp -d "${OUTDIR:-${TMPDIR:-/tmp}}/ceinms-time.XXXXXX")
trap 'rm -rf "$out"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR + 1) / 2)]}'; }
for case in stiff eq; do
  : > "$out/times"
  for _ in $(seq "$runs"); do
    /usr/bin/time -a -o "$out/times" -f "%e %U %S" "$bin" ceinms run --quiet \
      --subject "$in/subject_3dof.xml" --trial "$in/trial_3dof.xml" \
      --excitation-generator "$in/excitationGenerator.xml" --execution "$in/exec_$case.xml" \
      -o "$out/$case"
  done
  wall=$(awk '{print $1 * 1000}' "$out/times" | median)
  cpu=$(awk '{print ($2 + $3) * 1000}' "$out/times" | median)
  echo "$case: median wall $wall ms, median CPU (user + sys) $cpu ms over $runs runs (output in $out)"
done
