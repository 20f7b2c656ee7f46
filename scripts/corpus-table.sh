#!/usr/bin/env bash
# The corpus table of README/docs/benchmarks.md in one command: every ../shared/corpus program
# planned as the corpus tests plan it (`nanofeed plan FILE --fit --extra-axes tool`, built-in
# stage, binary output) once with the default options and once with `--exact`, one program at
# a time, and a Markdown table on stdout:
#
#   scripts/corpus-table.sh BIN            # one binary
#   scripts/corpus-table.sh OLD NEW        # before/after columns for duration_s and planning_s
#
# Columns: blocks with motion time (the report's `blocks`), duration_s (default options), duration
# with --exact, optimal_s, bound_s and bound_ratio (— when the report has no such field),
# planning_s (the report's wall time), the CPU seconds (user + system) of that run, planning /
# motion. Programs that do not plan with a binary are
# listed under the table with the first line of the error. Environment: CORPUS (default
# ../shared/corpus), STAGE (a stage file, default the built-in stage), TIMEOUT seconds per run
# (default 600). Needs jq and GNU time (/usr/bin/time). Wall times grow with whatever else
# runs on the machine: run it on an idle machine, or read the CPU seconds beside them.
# (Binaries before the report's `phases` partition report the planner's wall time alone as
# planning_s; later ones the whole command's.)
set -euo pipefail
if [[ $# -lt 1 || $# -gt 2 ]]; then
    echo "usage: $0 BIN [NEW_BIN]" >&2
    exit 2
fi
command -v jq >/dev/null || { echo "corpus-table: needs jq" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "corpus-table: needs GNU time (/usr/bin/time)" >&2; exit 2; }
bins=()
for b in "$@"; do
    [[ -x $b ]] || { echo "corpus-table: $b is not an executable" >&2; exit 2; }
    bins+=("$(realpath "$b")")
done
cd "$(dirname "$0")/.."
corpus=${CORPUS:-../shared/corpus}
[[ -d $corpus ]] || { echo "corpus-table: $corpus is absent" >&2; exit 2; }
stage_args=()
[[ -n ${STAGE:-} ]] && stage_args=(--stage "$STAGE")
timeout_s=${TIMEOUT:-600}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# plan BIN PROGRAM TAG [extra args]: writes $work/TAG.json (the report), $work/TAG.cpu (user +
# system seconds) or $work/TAG.err.
plan() {
    local bin=$1 prog=$2 tag=$3
    shift 3
    if /usr/bin/time -f "%U %S" -o "$work/$tag.time" timeout "$timeout_s" "$bin" plan "$prog" \
        --fit --extra-axes tool "${stage_args[@]}" "$@" -q -o "$work/o.bin" --format bin \
        --report "$work/$tag.json" 2>"$work/$tag.err"; then
        awk '{ printf "%.2f", $1 + $2 }' "$work/$tag.time" >"$work/$tag.cpu"
        return 0
    fi
    local rc=$?
    [[ $rc -eq 124 ]] && echo "timed out after ${timeout_s} s" >"$work/$tag.err"
    rm -f "$work/$tag.json"
    return 1
}
# field TAG JQ: the value, or — when the report or the field is absent.
field() {
    [[ -f $work/$1.json ]] || { echo "—"; return; }
    jq -r "$2 // \"—\"" "$work/$1.json"
}
fmt() { # number with N significant decimals, or — as given
    local v=$1 digits=$2
    [[ $v == "—" ]] && { echo "—"; return; }
    printf "%.${digits}f" "$v"
}
ratio() {
    [[ $1 == "—" || $2 == "—" ]] && { echo "—"; return; }
    awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'
}
change() {
    [[ $1 == "—" || $2 == "—" ]] && { echo "—"; return; }
    awk -v a="$1" -v b="$2" 'BEGIN { printf "%+.2f %%", 100 * (b / a - 1) }'
}

if [[ ${#bins[@]} -eq 1 ]]; then
    echo "| program | blocks | duration_s | --exact | optimal_s | bound_s | bound_ratio | planning_s | CPU s | planning / motion |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
else
    echo "| program | blocks | duration_s before | after | change | --exact (after) | optimal_s | bound_s | bound_ratio | planning_s before | after | CPU s before | after | planning / motion (after) |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
fi
failures=()
for prog in "$corpus"/*; do
    name=$(basename "$prog")
    [[ $name == README* ]] && continue
    ok=1
    for i in "${!bins[@]}"; do
        plan "${bins[$i]}" "$prog" "d$i" || ok=0
    done
    last=$((${#bins[@]} - 1))
    if [[ $ok -eq 0 ]]; then
        for i in "${!bins[@]}"; do
            [[ -f $work/d$i.err && ! -f $work/d$i.json ]] &&
                failures+=("$name with ${bins[$i]}: $(grep -m1 . "$work/d$i.err" || echo "exit non-zero")")
        done
        rm -f "$work"/d*.json "$work"/*.cpu
        continue
    fi
    plan "${bins[$last]}" "$prog" x --exact || true
    blocks=$(field "d$last" '.blocks | length')
    dur=$(field "d$last" .duration_s)
    exact=$(field x .duration_s)
    optimal=$(field "d$last" .optimal_s)
    bound=$(field "d$last" .bound_s)
    bratio=$(field "d$last" .bound_ratio)
    planning=$(field "d$last" .planning_s)
    row="| $name | $blocks"
    if [[ ${#bins[@]} -eq 2 ]]; then
        dur0=$(field d0 .duration_s)
        row+=" | $(fmt "$dur0" 4) | $(fmt "$dur" 4) | $(change "$dur0" "$dur")"
    else
        row+=" | $(fmt "$dur" 4)"
    fi
    row+=" | $(fmt "$exact" 4) | $(fmt "$optimal" 4) | $(fmt "$bound" 4) | $(fmt "$bratio" 3)"
    if [[ ${#bins[@]} -eq 2 ]]; then
        row+=" | $(fmt "$(field d0 .planning_s)" 2)"
    fi
    row+=" | $(fmt "$planning" 2)"
    if [[ ${#bins[@]} -eq 2 ]]; then
        row+=" | $(cat "$work/d0.cpu")"
    fi
    row+=" | $(cat "$work/d$last.cpu") | $(ratio "$planning" "$dur") |"
    echo "$row"
    rm -f "$work"/*.json "$work"/*.cpu
done
if [[ ${#failures[@]} -gt 0 ]]; then
    echo
    echo "Not planned:"
    for f in "${failures[@]}"; do
        echo "- $f"
    done
fi
