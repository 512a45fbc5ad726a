#!/usr/bin/env bash
# The energy ledger's residual against dt for the R25 cell at V_theta = 2.5 (README, "Energy
# ledger"), in one command:
#   scripts/ledger_table.sh [BUILD] [OUT]      # default build/ and out/ledger-table/
#   TIME=10 VARIANTS="verlet:0.12 verlet:0.06" scripts/ledger_table.sh
# First the shipped steady state (V_theta = 1) is brought to V_theta = 2.5 over a wall travel of
# 100 (the SPEC's transient, defaults: Verlet at dt/tc = 0.12), then every variant runs TIME
# (default 40: a wall travel of 100) from that state with the ledger on, one thread. Prints one
# markdown row per variant: residual / work in, the measured order against the previous dt of
# the same integrator, CPU seconds (user + sys).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
OUT=${2:-out/ledger-table}
TIME=${TIME:-40}
VARIANTS=${VARIANTS:-"verlet:0.12 verlet:0.06 verlet:0.03 verlet:0.015 gear:0.04 gear:0.02 gear:0.01 gear:0.005"}
C="$BUILD/app/couette"
S=assets/scenes/couette_R25.toml
mkdir -p "$OUT"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
if [ ! -f "$OUT/V2.5/final.ckpt" ]; then
  "$C" run "$S" --from assets/steady/couette_R25.ckpt --set drive.V_theta=2.5 --set run.threads=1 \
    --time 40 --out "$OUT/V2.5" --quiet
fi
echo "| integrator | dt/tc | steps | work in | residual / work in | order | CPU s |"
echo "|---|--:|--:|--:|--:|--:|--:|"
prev_i="" prev_x="" prev_r=""
for v in $VARIANTS; do
  I=${v%%:*} X=${v##*:} D="$OUT/${v/:/_}"
  /usr/bin/time -f "%U %S" -o "$D.time" "$C" run "$S" --from "$OUT/V2.5/final.ckpt" \
    --set drive.V_theta=2.5 --set run.threads=1 --set run.energy_ledger=true \
    --set run.dt_over_tc="$X" --set run.integrator="$I" --time "$TIME" --out "$D" --quiet
  row=$(python3 - "$D" "$I" "$X" "$prev_i" "$prev_x" "$prev_r" << 'PY'
import json, math, sys
d, i, x, pi, px, pr = sys.argv[1:]
j = json.load(open(d + "/summary.json"))
l = j["energy_ledger"]
u, s = open(d + ".time").read().split()
r = l["residual_over_work_in"]
order = ""
if pi == i and pr:
    order = f"{math.log(abs(float(pr)) / abs(r)) / math.log(float(px) / float(x)):.2f}"
print(f"{r!r}@@| {i} | {x} | {j['steps']} | {l['work_in']:.1f} | {r:+.2e} | {order} | {float(u) + float(s):.1f} |")
PY
  )
  echo "${row#*@@}"
  prev_i=$I prev_x=$X prev_r=${row%%@@*}
done
echo "end: load $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
