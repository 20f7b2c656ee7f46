#!/bin/sh
# Builds the seed corpora in fuzz/corpus/<target>/ (not committed: the shared corpus files keep
# their own licences) from programs/, tests/bad/ and, when present, ../shared/corpus/.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
corpus="$root/fuzz/corpus"
shared="$root/../shared/corpus"
mkdir -p "$corpus/gcode" "$corpus/splinepath" "$corpus/stage_toml" "$corpus/check_csv" \
    "$corpus/check_bin" "$corpus/plan_small"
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
