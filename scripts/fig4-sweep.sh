#!/usr/bin/env bash
# The paper's Fig. 4 sweep on the airfoil (docs/tune.md): programs/naca2412.txt planned with
# v/a only, with jerk limits J (programs/stage-jerk.toml with J replaced) and with the built-in
# stage's limits, each plan simulated on the built-in stage (default PID, feedback only) and
# on programs/stage-servo.toml; prints the Markdown table (contour errors in nm).
# Usage: scripts/fig4-sweep.sh [NANOFEED]   (default: target/release/nanofeed, built first)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-target/release/nanofeed}
[ $# -ge 1 ] || cargo build --release --quiet
P=programs/naca2412.txt
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
sim() { # setpoints [stage] -> "duration corner peak residual" (s, nm)
  "$B" simulate "$1" ${2:+--stage "$2"} --program $P --near 95,50 --json --quiet |
    python3 -c 'import json,sys; r=json.load(sys.stdin); print(r["duration_s"], r["contour"]["near"]["peak"]*1e3, r["contour"]["peak"]*1e3, r["residual"]["peak"]*1e3)'
}
rows=()
plan_row() { # label stage-or-empty
  local out="$T/p.bin"
  "$B" plan $P ${2:+--stage "$2"} -o "$out" --format bin --quiet
  rows+=("$1|$(sim "$out")|$(sim "$out" programs/stage-servo.toml)")
}
plan_row "v/a only" programs/stage-va.toml
for J in 1e6 3e6 1e7 5e7 2e8 1e9; do
  sed "s/^jerk = .*/jerk = $J/" programs/stage-jerk.toml > "$T/stage-j$J.toml"
  plan_row "jerk $J" "$T/stage-j$J.toml"
done
plan_row "built-in (jerk, jounce, crackle)" ""
printf '%s\n' "${rows[@]}" | python3 -c '
import sys
rows = [l.rstrip("\n").split("|") for l in sys.stdin]
va = float(rows[0][2].split()[1])
print("| plan | duration s | built-in: corner | peak | residual | servo: corner | ratio to v/a | peak | residual |")
print("|---|---|---|---|---|---|---|---|---|")
for label, b, s in rows:
    d, bc, bp, br = map(float, b.split()); _, sc, sp, sr = map(float, s.split())
    print(f"| {label} | {d:.5f} | {bc:.3f} | {bp:.1f} | {br:.1f} | {sc:.3f} | {sc/va:.3f} | {sp:.3f} | {sr:.3f} |")
'
