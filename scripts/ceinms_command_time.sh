#!/usr/bin/env bash
# Whole-command time of `impulso ceinms run` on CEINMS's walk36 case (fixtures/ceinms-reference),
# the figure PEERS.md gives for CEINMS 0.9 as 161 ms (stiff) and 332 ms (elastic): read the four
# XML files and the .sto inputs, run 1000 frames of 34 MTUs, write the eight output files.
#
# Usage: scripts/ceinms_command_time.sh [RUNS]   (default 20; release build)
set -euo pipefail
runs=${1:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
cargo build --release -q -p impulso-cli --manifest-path "$root/Cargo.toml"
bin="$root/target/release/impulso"
in="$root/fixtures/ceinms-reference/inputs"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for case in stiff eq; do
  times=()
  for _ in $(seq "$runs"); do
    start=$(date +%s%N)
    "$bin" ceinms run --quiet --subject "$in/subject_3dof.xml" --trial "$in/trial_3dof.xml" \
      --excitation-generator "$in/excitationGenerator.xml" --execution "$in/exec_$case.xml" \
      -o "$out/$case"
    end=$(date +%s%N)
    times+=($(( (end - start) / 1000 )))
  done
  sorted=($(printf '%s\n' "${times[@]}" | sort -n))
  echo "$case: min $(( sorted[0] / 1000 )) ms, median $(( sorted[runs / 2] / 1000 )) ms over $runs runs"
done
