#!/usr/bin/env bash
# Issue 9, item 6: wall time of the full calibration (gait2392's 34 right-leg MTUs, 6 DOFs,
# 6 stance phases: stances 10 and 30 of walk36, walk45 and run81), EMG-driven, default
# parameter set, schedule and budget, with `impulso calibrate` (release build), side by side
# with the same annealer without caching on one thread, and the variants of docs/calibration.md.
#
#   scripts/calibration_timing.sh [OUT_DIR] [UNCACHED_BUDGET]
#
# OUT_DIR (default /tmp/impulso-calibration-timing) receives the subject, the calibrated
# subjects and one report (JSON) per run; a summary table is printed at the end.
# UNCACHED_BUDGET (default: the default budget) caps the uncached run: its per-evaluation cost
# is constant, so its full-budget time extrapolates linearly (the script prints it).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/impulso-calibration-timing}
UNCACHED_BUDGET=${2:-}
mkdir -p "$OUT"
cargo build --release -p impulso-cli
B=target/release/impulso
F=fixtures/ceinmsrt-lowerlimb
[ -f "$OUT/subject.json" ] || $B subject new --model fixtures/models/gait2392_thelen2003muscle.osim -o "$OUT/subject.json" > /dev/null
common=(--subject "$OUT/subject.json"
        --trials "$F/walk36#10,30" "$F/walk45#10,30" "$F/run81#10,30"
        --emg --emg-mapping fixtures/ceinmsrt-lowerlimb/emg_mapping.json --quiet)
run() {
    local name=$1; shift
    echo "== $name: $* (load: $(cut -d' ' -f1-3 /proc/loadavg))"
    "$@" "${common[@]}" -o "$OUT/$name.json" --report "$OUT/$name.report.json" | grep -v '^wrote'
}
run cached "$B" calibrate
run cached_serial env RAYON_NUM_THREADS=1 "$B" calibrate --serial
if [ -n "$UNCACHED_BUDGET" ]; then
    run uncached env RAYON_NUM_THREADS=1 "$B" calibrate --serial --no-cache --budget "$UNCACHED_BUDGET"
else
    run uncached env RAYON_NUM_THREADS=1 "$B" calibrate --serial --no-cache
fi
run chains2 "$B" calibrate --chains 2
run chains4 "$B" calibrate --chains 4
for seed in 2 3; do run "seed$seed" "$B" calibrate --seed "$seed"; done
# Corana's slower schedule (r_T = 0.85, N_S = 20, N_T = 5), budget 1.5 million.
cat > "$OUT/slow.settings.json" <<'EOF'
{ "anneal": { "initial_temperature": 1.0, "temperature_reduction": 0.85,
              "cycles_per_step_adjustment": 20, "step_adjustments_per_temperature": 5,
              "tolerance": 1e-4, "tolerance_temperatures": 3, "max_evaluations": 1500000 } }
EOF
run slow "$B" calibrate --settings "$OUT/slow.settings.json"

python3 - "$OUT" <<'EOF'
import json, sys
out = sys.argv[1]
paper = 21 * 3600 + 24 * 60
rows = ["cached", "cached_serial", "uncached", "chains2", "chains4", "seed2", "seed3", "slow"]
reports = {n: json.load(open(f"{out}/{n}.report.json")) for n in rows}
per_eval = reports["uncached"]["wall_time_s"] / reports["uncached"]["evaluations"]
full = reports["cached"]["evaluations"]
print(f"uncached: {1e3 * per_eval:.3f} ms per evaluation -> {per_eval * full:.1f} s for {full} evaluations")
print(f"{'run':<14} {'evaluations':>11} {'wall s':>9} {'objective':>10} {'vs uncached':>12} {'vs paper':>9}  R² after (hip fl, add, rot, knee, ankle, subtalar)")
reduced = reports["uncached"]["evaluations"] < full
for n in rows:
    r = reports[n]
    if n == "uncached" and reduced:
        print(f"(uncached: {r['evaluations']} evaluations run, wall time extrapolated to {full}; its objective and R² are at {r['evaluations']} evaluations)")
    # The uncached run at the full budget (extrapolated if it ran on fewer evaluations).
    wall = per_eval * full if n == "uncached" else r["wall_time_s"]
    r2 = " ".join(f"{d['r2']:.3f}" for d in r["after"])
    print(f"{n:<14} {r['evaluations']:>11} {wall:>9.2f} {r['objective_after']:>10.5f} {per_eval * full / wall:>11.1f}x {paper / wall:>8.0f}x  {r2}")
print("before:", " ".join(f"{d['r2']:.3f}" for d in reports["cached"]["before"]), f"objective {reports['cached']['objective_before']:.5f}")
EOF
