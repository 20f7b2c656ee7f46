#!/usr/bin/env bash
# Issue #29's large-program measurement in one command: a G1 program of 10⁶ moves with a
# corner at every joint (the spiral of docs/benchmarks.md, r 5 → 45 µm, 8 turns, 20,000
# points, traced 50 times: `g1_1e6.ngc`), planned on the built-in stage streamed into a binary
# file under /usr/bin/time -v (wall time, peak RSS), then `nanofeed check` on the file; one
# line of results on stdout:
#
#   scripts/million-moves.sh [BIN] [MOVES]
#
# BIN defaults to target/release/nanofeed; MOVES (default 1000000, a multiple of 20,000, or
# fewer than 20,000 for a quick run) traces the spiral MOVES / 20,000 times. The program and
# the output go into a temporary directory (the output is ~0.5 GB per 10⁶ moves at 20 kHz and
# 3 columns) that is removed at the end; KEEP=DIR keeps them there instead. Extra plan options
# can be given in PLAN_ARGS (e.g. PLAN_ARGS="--batch-sections 1024"). Needs GNU time
# (/usr/bin/time) and python3.
set -euo pipefail
bin=$(realpath "${1:-target/release/nanofeed}")
moves=${2:-1000000}
[[ -x $bin ]] || { echo "million-moves: $bin is not an executable" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "million-moves: needs GNU time (/usr/bin/time)" >&2; exit 2; }
if [[ -n ${KEEP:-} ]]; then
    work=$KEEP
    mkdir -p "$work"
else
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi
prog=$work/g1_moves.ngc
python3 - "$moves" >"$prog" <<'EOF'
import math, sys
moves = int(sys.argv[1])
n = 20000
points = [
    f"G1 X{(50 + (5 + 40 * k / n) * math.cos(2 * math.pi * 8 * k / n)) / 1000:.6f} "
    f"Y{(50 + (5 + 40 * k / n) * math.sin(2 * math.pi * 8 * k / n)) / 1000:.6f}"
    for k in range(min(n, moves))
]
print("G21 G90 G61 F600")
laps, rest = divmod(moves, len(points))
for _ in range(laps):
    print("\n".join(points))
if rest:
    print("\n".join(points[:rest]))
print("M2")
EOF
out=$work/g1_moves.bin
# shellcheck disable=SC2086
/usr/bin/time -v -o "$work/time.txt" "$bin" plan "$prog" ${PLAN_ARGS:-} -q -o "$out" \
    --format bin --report "$work/report.json" 2>"$work/plan.err" || {
    echo "million-moves: plan failed:" >&2
    cat "$work/plan.err" "$work/time.txt" >&2
    exit 1
}
wall=$(sed -n 's/^\s*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/time.txt")
user=$(sed -n 's/^\s*User time (seconds): //p' "$work/time.txt")
rss_kb=$(sed -n 's/^\s*Maximum resident set size (kbytes): //p' "$work/time.txt")
check_start=$(date +%s.%N)
if "$bin" check "$out" >"$work/check.txt" 2>&1; then
    check="check passes"
else
    check="check FAILS (exit $?)"
fi
check_s=$(awk -v a="$check_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
read -r duration samples planning < <(python3 - "$work/report.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
print(r["duration_s"], r["samples"], r["planning_s"])
EOF
)
printf '%s G1 moves: wall %s (user %s s), peak RSS %d MB, planning_s %.1f, motion %.1f s, %s samples, %s (%s s)\n' \
    "$moves" "$wall" "$user" "$((rss_kb / 1024))" "$planning" "$duration" "$samples" "$check" "$check_s"
