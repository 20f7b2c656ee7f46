#!/bin/sh
# Builds the seed corpora in fuzz/corpus/<target>/ (not committed: the shared corpus files keep
# their own licences) from programs/, tests/bad/ and, when present, ../shared/corpus/.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
corpus="$root/fuzz/corpus"
shared="$root/../shared/corpus"
mkdir -p "$corpus/gcode" "$corpus/splinepath" "$corpus/stage_toml" "$corpus/check_csv" \
    "$corpus/check_bin" "$corpus/plan_small" "$corpus/simulate"
seed() { # seed TARGET FILE...
    target=$1
    shift
    for f in "$@"; do
        [ -f "$f" ] || continue
        # At most 64 KiB per seed: libFuzzer's default -max_len is derived from the seeds.
        head -c 65536 "$f" > "$corpus/$target/$(basename "$f" | tr -c 'A-Za-z0-9._-' _)"
    done
}
seed gcode "$root"/programs/*.ngc "$root"/tests/bad/*.ngc
# Expressions: values that overflow (issue #34 item 1) and nesting around the cap of 256
# levels (item 3), as programs for `gcode` and as bare expressions for `gcode_expr`.
mkdir -p "$corpus/gcode_expr"
repeat() { # repeat TEXT N
    awk -v t="$1" -v n="$2" 'BEGIN { for (i = 0; i < n; i++) printf "%s", t }'
}
i=0
for e in '0**-1' 'EXP[1000]' '10**400' '10**200*10**200' '10**306' '0-EXP[1000]' '1/0'     'SQRT[-1]' 'ATAN[1]/[0]' '-[10**308]*10' "$(repeat '1+' 1000)1" "$(repeat '2**' 300)1"     "$(repeat '[' 260)1$(repeat ']' 260)" "$(repeat '[' 255)1$(repeat ']' 255)"     "$(repeat 'SIN[' 260)1$(repeat ']' 260)" "$(repeat 'ATAN[' 260)1$(repeat ']/[1]' 260)"     "$(repeat '-' 300)1" "$(repeat '#' 300)1" "$(repeat '[' 300)"; do
    i=$((i + 1))
    printf '%s' "$e" | head -c 65536 > "$corpus/gcode_expr/seed$i"
    printf 'G21 G90 F600
G1 X0.01 Y0.01
G1 X[%s]
G1 Y0.02
M2
' "$e" | head -c 65536 \
        > "$corpus/gcode/expr$i.ngc"
done
seed plan_small "$root"/programs/*.ngc "$root"/tests/bad/*.ngc
seed splinepath "$root"/programs/*.txt "$root"/programs/*.csv
seed stage_toml "$root"/programs/*.toml
if [ -d "$shared" ]; then
    seed gcode $(find "$shared" -type f \( -name '*.ngc' -o -name '*.nc' -o -name '*.gcode' \
        -o -name '*.tap' \) | head -n 400)
    seed splinepath $(find "$shared" -type f \( -name '*.txt' -o -name '*.dat' \
        -o -name '*.csv' -o -name '*.pts' \) | head -n 400)
fi
# Setpoint files: plan two short programs with the built-in stage (needs a built nanofeed).
bin="${NANOFEED:-$root/target/release/nanofeed}"
if [ -x "$bin" ]; then
    "$bin" plan "$root/programs/square_g1.ngc" -q -o "$corpus/check_csv/square.csv"
    "$bin" plan "$root/programs/square_g1.ngc" -q -o "$corpus/check_bin/square.bin.full" \
        --format bin
    # The check_bin target prepends the magic itself.
    tail -c +9 "$corpus/check_bin/square.bin.full" | head -c 65536 > "$corpus/check_bin/square"
    rm "$corpus/check_bin/square.bin.full"
    head -c 65536 "$corpus/check_csv/square.csv" > "$corpus/check_csv/square" && \
        rm "$corpus/check_csv/square.csv"
fi
# simulate: a control section, a NUL, a setpoint file at the target's 1 kHz.
sim() { # sim NAME CONTROL SETPOINTS
    printf '%s\000%s' "$2" "$3" > "$corpus/simulate/$1"
}
rows='t,x,y,z
0,10,10,0
0.001,10.1,10,0
0.002,10.3,10.1,0
0.003,10.6,10.3,0
0.004,10.8,10.6,0
0.005,10.9,10.8,0
'
sim pid 'kind = "pid"
feedforward = true
feedforward_gain = 0.9' "$rows"
sim pi_notch 'kind = "pi_notch"
bandwidth_hz = 40.0
notch_hz = 411.0
notch_damping_ratio = 0.5' "$rows"
sim gains 'kp_n_per_m = 2.0e6
ki_n_per_m_s = 1.0e9
kd_n_s_per_m = 800.0
derivative_filter_hz = 400.0
noise_rms = 0.001
noise_seed = 7' "$rows"
sim tiny_bandwidth 'bandwidth_hz = 1e-300' "$rows"
sim out_of_travel '' 't,x,y,z
0,10,10,0
0.001,1e300,10,0
'
if [ -x "$bin" ]; then
    # A binary seed at the target's 1 kHz (the stage of fuzz_targets/simulate.rs, no control).
    stage=$(mktemp)
    sed -n '/^const BASE/,/^\[axes.x.control\]/p' "$root/fuzz/fuzz_targets/simulate.rs" \
        | sed -e '1s/.*/units = "um"/' -e '/^\[axes.x.control\]/d' > "$stage"
    printf 'G21 G90\nG0 X0.010 Y0.010\nG1 X0.011 Y0.0105 F60\nM2\n' > "$stage.ngc"
    "$bin" plan "$stage.ngc" --stage "$stage" -q --format bin -o "$stage.bin"
    { printf 'kind = "pid"\000'; head -c 4000 "$stage.bin"; } > "$corpus/simulate/bin"
    rm -f "$stage" "$stage.ngc" "$stage.bin"
fi
