#!/usr/bin/env bash
# "A feature switched off costs nothing measurable" (issue 11), as a rerunnable A/B:
#   scripts/bench_feature_off.sh              # 8 rounds x 3 repetitions, n = 1500, 1 thread
#   ROUNDS=4 REPS=2 NS="1500 3100" scripts/bench_feature_off.sh
# A: the ordinary Release build (build-bench/), energy ledger compiled in and switched off.
# B: the same build configured with -DCOUETTE_ENERGY_LEDGER=OFF (build-bench-noledger/): no
#    ledger instance of the pair loop, no test of the flag in World::step.
# Both run couette_bench's BM_Step (dense sheared periodic box, both integrators, ledger off)
# in interleaved rounds (A B, then B A, ...), so that a drift of the machine's load falls on
# both alike; tests/bench/feature_off.py prints per build and integrator the median
# ns per particle-step over all repetitions, its spread, and B/A with the spread of the
# per-round ratios. Results: ARCHITECTURE.md, "What each scene pays for" (energy ledger).
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-8}
REPS=${REPS:-3}
NS=${NS:-1500}
A=build-bench
B=build-bench-noledger
OUT=${OUT:-$B/ab}
mkdir -p "$A" "$B" "$OUT"
echo "== machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
cmake -S . -B "$A" -DCMAKE_BUILD_TYPE=Release > "$A/cmake.log"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Release -DCOUETTE_ENERGY_LEDGER=OFF > "$B/cmake.log"
cmake --build "$A" -j "$(nproc)" --target couette_bench > "$A/build.log"
cmake --build "$B" -j "$(nproc)" --target couette_bench > "$B/build.log"
filter="BM_Step/n:($(echo $NS | tr ' ' '|'))/verlet:[01]/skin:0/threads:1/"
echo "== $ROUNDS rounds, each: couette_bench --benchmark_filter='$filter' --benchmark_repetitions=$REPS in A and B"
rm -f "$OUT"/round_*.json
for r in $(seq 1 "$ROUNDS"); do
  if [ $((r % 2)) -eq 1 ]; then order="A B"; else order="B A"; fi
  for x in $order; do
    dir=$A
    [ "$x" = B ] && dir=$B
    mkdir -p "$dir/cache"
    CB_CACHE_DIR="$dir/cache" "$dir/tests/bench/couette_bench" --benchmark_filter="$filter" \
      --benchmark_repetitions="$REPS" --benchmark_min_time=0.5 \
      --benchmark_out="$OUT/round_${r}_$x.json" --benchmark_out_format=json > /dev/null
  done
  echo "   round $r done ($order), load: $(cut -d' ' -f1-3 /proc/loadavg)"
done
python3 tests/bench/feature_off.py "$OUT"
echo "== end: load $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
