#!/usr/bin/env bash
# Plan every programs/ program and every ../shared/corpus program (with --fit --extra-axes tool)
# on the built-in stage and on programs/stage-va.toml with two nanofeed binaries, and compare the
# setpoint files, the exit codes and the JSON reports byte for byte (the report's timing fields,
# `phases` and `planning_s`, are dropped first). Use it to show that a refactor keeps plans
# bit-identical:
#
#   cp target/release/nanofeed /tmp/before   # on the old commit
#   cargo build --release                    # on the new one
#   scripts/compare-plans.sh /tmp/before target/release/nanofeed
#
# Exits 0 when every output is identical, 1 when any differs (each difference is listed), 2 on
# a usage error. Needs jq.
set -euo pipefail
if [[ $# -ne 2 ]]; then
    echo "usage: $0 OLD_BINARY NEW_BINARY" >&2
    exit 2
fi
old=$(realpath "$1")
new=$(realpath "$2")
cd "$(dirname "$0")/.."
root=$(pwd)
command -v jq >/dev/null || { echo "compare-plans: needs jq" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

jobs=()
for p in programs/*.ngc programs/*.txt programs/plotter/*.ngc; do
    jobs+=("$root/$p|")
done
if [[ -d ../shared/corpus ]]; then
    for p in ../shared/corpus/*; do
        [[ $p == *README* ]] && continue
        jobs+=("$(realpath "$p")|--fit --extra-axes tool")
    done
else
    echo "compare-plans: ../shared/corpus absent, planning programs/ only" >&2
fi

run() { # binary tag program stage_args extra_args
    local bin=$1 out=$2 prog=$3 stage=$4 extra=$5
    set +e
    # shellcheck disable=SC2086
    "$bin" plan "$prog" $stage $extra -q -o "$out.csv" --report "$out.json" 2>"$out.err"
    echo $? >"$out.rc"
    set -e
    if [[ -f $out.json ]]; then
        jq -S 'del(.phases, .planning_s)' "$out.json" >"$out.report"
        rm "$out.json"
    fi
}

total=0
differ=0
for job in "${jobs[@]}"; do
    prog=${job%%|*}
    extra=${job#*|}
    for stage in "" "--stage $root/programs/stage-va.toml"; do
        total=$((total + 1))
        name=$(basename "$prog")${stage:+-va}
        run "$old" "$work/old" "$prog" "$stage" "$extra"
        run "$new" "$work/new" "$prog" "$stage" "$extra"
        same=1
        for ext in rc csv report err; do
            if [[ -e $work/old.$ext || -e $work/new.$ext ]]; then
                if ! cmp -s "$work/old.$ext" "$work/new.$ext"; then
                    same=0
                    echo "DIFFER $name ($ext)"
                fi
            fi
        done
        if [[ $same == 1 ]]; then
            echo "same   $name (exit $(cat "$work/new.rc"))"
        else
            differ=$((differ + 1))
        fi
        rm -f "$work"/old.* "$work"/new.*
    done
done
echo "compare-plans: $((total - differ)) of $total plans identical, $differ differ"
[[ $differ == 0 ]]
