#!/usr/bin/env bash
# docs/tune.md's tables: `nanofeed tune` on programs/naca2412.txt with programs/stage-servo.toml
# for E = 1, 2 and 4 nm; each tuned stage file planned and simulated again by `plan` and
# `simulate --max-contour-error E` (which exits 1 if the budget is missed), then the summary
# table and every evaluation of each run. Writes docs/img/tune-naca2412-<E>nm.svg.
# Usage: scripts/tune-table.sh [NANOFEED]   (default: target/release/nanofeed, built first)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-target/release/nanofeed}
[ $# -ge 1 ] || cargo build --release --quiet
P=programs/naca2412.txt
S=programs/stage-servo.toml
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p docs/img
for E in 1 2 4; do
  e=$(python3 -c "print($E / 1000)")
  "$B" tune $P --stage $S --max-contour-error "$e" -o "$T/tuned-$E.toml" \
    --report "$T/tune-$E.json" --plot "docs/img/tune-naca2412-${E}nm.svg" --quiet
  "$B" plan $P --stage "$T/tuned-$E.toml" -o "$T/p.bin" --format bin --quiet
  "$B" simulate "$T/p.bin" --stage "$T/tuned-$E.toml" --program $P --max-contour-error "$e" \
    --json --quiet > "$T/sim-$E.json"
done
python3 - "$T" <<'PY'
import json, sys
t = sys.argv[1]
def lim(e):
    a = e["limits"]["axes"][0]
    parts = [f"{k} {a[k]:.3g}" for k in ("jerk", "jounce", "crackle") if a[k] is not None]
    return ", ".join(parts) or "v/a only"
def how(e):
    f = e["family"]
    if f == "refined":
        o, k = e["raised"]
        return f"τ-family, {['jerk','jounce','crackle'][o-3]} ×{k:g}"
    return {"time_constant": "τ-family", "jerk_only": "jerk only", "velocity_acceleration": "v/a"}[f]
print("| E nm | evaluations | tuned limits (µm/s³, /s⁴, /s⁵) | how | duration s | simulated peak nm (re-run) | residual nm | fastest jerk-only meeting E | its duration s | its peak nm |")
print("|---|---|---|---|---|---|---|---|---|---|")
for E in (1, 2, 4):
    r = json.load(open(f"{t}/tune-{E}.json")); s = json.load(open(f"{t}/sim-{E}.json"))
    ev = r["evaluations"]; c = ev[r["chosen"]]
    j = ev[r["jerk_only"]] if r["jerk_only"] is not None else None
    jo = (f"{lim(j)} | {j['duration_s']:.5f} | {j['contour_peak']*1e3:.3f}" if j else "— | — | —")
    print(f"| {E} | {len(ev)} | {lim(c)} | {how(c)} | {c['duration_s']:.5f} | {s['contour']['peak']*1e3:.3f} | {c['residual_peak']*1e3:.3f} | {jo} |")
for E in (1, 2, 4):
    r = json.load(open(f"{t}/tune-{E}.json")); ev = r["evaluations"]
    print(f"\nE = {E} nm: {len(ev)} evaluations in the order made (* chosen, j = jerk-only answer); "
          f"{len(r['breaks'])} monotonicity breaks.\n")
    print("| # | family | τ s | limits | duration s | peak nm | residual nm | meets E |")
    print("|---|---|---|---|---|---|---|---|")
    for k, e in enumerate(ev):
        mark = "*" if k == r["chosen"] else ("j" if k == r["jerk_only"] else "")
        tau = f"{e['tau_s']:.4g}" if e["tau_s"] is not None else "—"
        print(f"| {k}{mark} | {how(e)} | {tau} | {lim(e)} | {e['duration_s']:.5f} | {e['contour_peak']*1e3:.3f} | {e['residual_peak']*1e3:.3f} | {'yes' if e['feasible'] else 'no'} |")
PY
