#!/usr/bin/env bash
# Writes a zigzag G1 program of N moves to stdout (G21, G64 without P: the default continuous
# mode), for the reader and blending benchmarks (docs/benchmarks.md):
#
#   scripts/zigzag.sh 200000 > /tmp/zigzag-200k.ngc
#   nanofeed parse /tmp/zigzag-200k.ngc
#
# x walks 0 → 7 mm → 0 in steps of 7 µm while y alternates between 0 and 7 µm, so every joint
# is a sharp 90° corner (blended within the default 100 nm) but the one at each end of a sweep
# (a reversal: a stop), one in 1000. Generated programs are not committed.
set -euo pipefail
n=${1:?usage: $0 MOVES}
awk -v n="$n" 'BEGIN {
    print "G21 G90 G64"
    print "G0 X0 Y0 Z0"
    print "F600"
    steps = 1000
    for (i = 1; i <= n; i++) {
        k = i % (2 * steps)
        x = (k <= steps ? k : 2 * steps - k) * 0.007
        y = (i % 2) * 0.007
        printf "G1 X%.3f Y%.3f\n", x, y
    }
    print "M2"
}'
