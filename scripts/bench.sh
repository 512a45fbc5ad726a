#!/usr/bin/env bash
# The speed comparison of couette against LAMMPS, in one command (see tests/bench/RESULTS.md):
#   scripts/bench.sh                 # N = 1500 3100 8000 15700, 5 repetitions each
#   NS="3100 8000" REPS=3 scripts/bench.sh
# Builds couette_bench in Release (plain, as CI; COUETTE_NATIVE=ON to tune for this CPU) in
# build-bench/, runs the full step on the dense sheared packings (both integrators, single
# thread), then the LAMMPS peer (/work/shared/peers/lammps or $PEER) on the same N, one core,
# and prints medians and the ratio couette / LAMMPS. LAMMPS packings are prepared once
# (in.prep, 10 s to 3 min per N) and kept in build-bench/lammps/.
set -euo pipefail
cd "$(dirname "$0")/.."
NS=${NS:-"1500 3100 8000 15700"}
REPS=${REPS:-5}
PEER=${PEER:-/work/shared/peers/lammps}
NATIVE=${COUETTE_NATIVE:-OFF}
B=build-bench
mkdir -p "$B/lammps" "$B/cache"

echo "== machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
echo "== build: Release, COUETTE_NATIVE=$NATIVE"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Release -DCOUETTE_NATIVE="$NATIVE" > "$B/cmake.log"
cmake --build "$B" -j "$(nproc)" --target couette_bench > "$B/build.log"

filter="BM_Step/n:($(echo $NS | tr ' ' '|'))/"
echo "== couette: $B/tests/bench/couette_bench --benchmark_filter='$filter' --benchmark_repetitions=$REPS"
CB_CACHE_DIR="$B/cache" "$B/tests/bench/couette_bench" --benchmark_filter="$filter" \
  --benchmark_repetitions="$REPS" --benchmark_min_time=1 --benchmark_report_aggregates_only=true \
  --benchmark_out="$B/couette.json" --benchmark_out_format=json > "$B/couette.txt"

echo "== LAMMPS: $(lmp -h | sed -n 's/^Large-scale Atomic.Molecular Massively Parallel Simulator - //p') from $PEER"
cp "$PEER"/{common.in,gen_data.py,in.prep,in.shear} "$B/lammps/"
: > "$B/lammps/runs.tsv"
for N in $NS; do
  (
    cd "$B/lammps"
    if [ ! -f "packed_$N.data" ]; then
      Lf=$(python3 gen_data.py "$N" 0.4 1234 "init_$N.data" | sed -E 's/.*Lfinal\(phi=0.82\)=([0-9.]+).*/\1/')
      echo "   preparing packed_$N.data (in.prep, Lf=$Lf)"
      lmp -in in.prep -var data "init_$N.data" -var Lf "$Lf" -var out "packed_$N.data" -log "log.prep_$N" -screen none
    fi
    # About 2 s of loop time per run whatever N.
    steps=$(( 40000000 / N / 100 * 100 ))
    for r in $(seq "$REPS"); do
      lmp -in in.shear -var data "packed_$N.data" -var nsteps "$steps" -log "log.shear_${N}_$r" -screen none
      loop=$(grep "Loop time" "log.shear_${N}_$r" | tail -1 | awk '{print $4}')
      builds=$(grep "Neighbor list builds" "log.shear_${N}_$r" | tail -1 | awk '{print $NF}')
      z=$(awk -v n="$N" '$2 == n && NF == 6 {z = $6} END {print z}' "log.shear_${N}_$r")
      echo -e "$N\t$steps\t$loop\t$builds\t$z" >> runs.tsv
    done
  )
done

python3 - "$B/couette.json" "$B/lammps/runs.tsv" <<'PY'
import json, statistics, sys
from collections import defaultdict
bench = json.load(open(sys.argv[1]))
rows = {}
for b in bench["benchmarks"]:
    # medians when there are repetitions, the single run otherwise
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
        continue
    n = int(b["run_name"].split("n:")[1].split("/")[0])
    integ = "verlet" if "/verlet:1/" in b["run_name"] else "gear"
    rows[(n, integ)] = b
lmp = defaultdict(list)
for line in open(sys.argv[2]):
    N, steps, loop, builds, z = line.split("\t")
    lmp[int(N)].append((int(N) * int(steps) / float(loop), 1000 * int(builds) / int(steps), float(z)))
print()
print("| N | integrator | couette particle-steps/s | ns/particle-step | z | rebuilds/1000 steps "
      "| LAMMPS particle-steps/s | LAMMPS z | LAMMPS builds/1000 steps | couette/LAMMPS |")
print("|---|---|---|---|---|---|---|---|---|---|")
for (n, integ), b in sorted(rows.items()):
    runs = lmp.get(n)
    lp = statistics.median(r[0] for r in runs) if runs else float("nan")
    lb = statistics.median(r[1] for r in runs) if runs else float("nan")
    lz = statistics.median(r[2] for r in runs) if runs else float("nan")
    ps = b["particle_steps_per_second"]
    print(f"| {n} | {integ} | {ps:.3e} | {b['ns_per_particle_step']:.1f} | {b['contacts_per_grain']:.2f} "
          f"| {b['rebuilds_per_1000_steps']:.1f} | {lp:.3e} | {lz:.2f} | {lb:.1f} | {ps / lp:.2f} |")
print(f"\n(couette: median of the repetitions; LAMMPS: median of {max(len(v) for v in lmp.values()) if lmp else 0} runs;"
      " z = 2 x contacts / N for both)")
PY
echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg)"
