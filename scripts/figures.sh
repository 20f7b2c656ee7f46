#!/usr/bin/env bash
# Regenerates the documentation's figures: docs/img/naca2412-feed.svg (the README's feedrate
# picture, examples/feed_plot.rs) and, through scripts/tune-table.sh, the trade-off plots
# docs/img/tune-naca2412-{1,2,4}nm.svg (its tables go to stdout).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin nanofeed --example feed_plot
mkdir -p docs/img
target/release/examples/feed_plot programs/naca2412.txt docs/img/naca2412-feed.svg
scripts/tune-table.sh target/release/nanofeed
