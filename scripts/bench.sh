#!/usr/bin/env bash
# The speed comparison of couette against LAMMPS, in one command (see tests/bench/RESULTS.md):
#   scripts/bench.sh                 # N = 1500 3100 8000 15700, 5 repetitions, then end to end
#   QUICK=1 scripts/bench.sh         # N = 1500 8000, 3 repetitions, end to end R25 only
#   NS="3100 8000" REPS=3 E2E="R25 R100" scripts/bench.sh
# Builds couette_bench and couette in Release (plain, as CI; COUETTE_NATIVE=ON to tune for this
# CPU) in build-bench/, runs the full step on the dense sheared packings (both integrators, 1 and
# 2 threads), then the LAMMPS peer (../shared/peers/lammps from the project root, or $PEER) on the
# same N, serial and with 2 MPI ranks, and prints medians, ns per particle-step and the ratios
# couette / LAMMPS (1 thread / serial, each pinned to every core in turn, the faster counting;
# 2 threads / 2 ranks) and 2 threads / 1 thread, with each core's speed probed before and after.
# LAMMPS packings are prepared once (in.prep, 10 s to 3 min per N) and kept in build-bench/lammps/.
# Then the cell users run (issue 19): BM_Cell, the annular cells R25 R50 R100 R200 (CELLS) from
# their prepared states (`couette prepare`, made once in build-bench/e2e/) at V_theta = 2.5 with
# the scene defaults and the SPEC's sampling, 1 thread (each core) and 2, against BM_Step at the
# same dt (0.12 tc) and N, and against LAMMPS at that dt as well as at its customary tc/50.
# Last, end to end: `couette prepare` of the E2E cells (R25 R100 R200) and the R25 steady run at
# V_theta = 2.5 from its prepared state, wall seconds from their summary.json.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${QUICK:-}" ]; then
  NS=${NS:-"1500 8000"}; REPS=${REPS:-3}; E2E=${E2E:-"R25"}
fi
NS=${NS:-"1500 3100 8000 15700"}
REPS=${REPS:-5}
E2E=${E2E-"R25 R100 R200"}
CELLS=${CELLS-"25 50 100 200"}
PEER=${PEER:-$(cd .. && pwd)/shared/peers/lammps}
if ! command -v lmp > /dev/null; then
  echo "bench.sh: LAMMPS (lmp) not found; install Debian's: apt-get install lammps" >&2
  exit 2
fi
[ -f "$PEER/in.shear" ] || { echo "bench.sh: no LAMMPS inputs in $PEER (set PEER)" >&2; exit 2; }
MPIRUN="mpirun -np 2"
[ "$(id -u)" -eq 0 ] && MPIRUN="mpirun --allow-run-as-root -np 2"
T0=$(date +%s)
NATIVE=${COUETTE_NATIVE:-OFF}
B=build-bench
mkdir -p "$B/lammps" "$B/cache" "$B/e2e"

echo "== machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
echo "== build: Release, COUETTE_NATIVE=$NATIVE"
cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=Release -DCOUETTE_NATIVE="$NATIVE" > "$B/cmake.log"
cmake --build "$B" -j "$(nproc)" --target couette_bench couette > "$B/build.log"

# The cores of a virtual machine need not be equally fast (this guest's two have differed by 1.4x,
# the slower one changing within minutes): the 1-thread rows of couette and the serial LAMMPS
# runs are made pinned to each core in turn (taskset; CORES="0" for one), and each program's
# faster core counts, so that the 1-thread ratios compare like with like and 2 threads / 1 thread
# is against the best single core. 2 threads and 2 ranks use both. Each core's speed is probed
# before and after (BM_Step 3100 Verlet, one thread, pinned) and printed.
CORES=${CORES:-$(seq -s ' ' 0 $(( $(nproc) - 1 )))}
# The runs of each program: threads (or ranks):core, "all" for both cores.
RUNS="$(for c in $CORES; do echo -n "1:$c "; done)2:all"
probe_cores() {
  local line="   core speed (BM_Step n:3100 verlet, 1 thread, ms per step):"
  for c in $CORES; do
    ms=$(CB_CACHE_DIR="$B/cache" taskset -c "$c" "$B/tests/bench/couette_bench" \
      --benchmark_filter='BM_Step/n:3100/verlet:1/skin:0/threads:1/' --benchmark_min_time=0.5 \
      --benchmark_format=json 2> /dev/null | python3 -c 'import json,sys; print("%.3f" % json.load(sys.stdin)["benchmarks"][0]["real_time"])')
    line="$line cpu$c $ms"
  done
  echo "$line"
}
# The prepared states BM_Cell starts from (CB_CELL_DIR), made once: `couette prepare` of each cell.
for R in $CELLS; do
  out="$B/e2e/prepare_R$R"
  if [ ! -f "$out/prepared.ckpt" ]; then
    echo "   preparing $out (couette prepare assets/scenes/couette_R$R.toml)"
    "$B/app/couette" prepare "assets/scenes/couette_R$R.toml" --out "$out" > "$out.log" 2>&1 ||
      echo "   (prepare R$R failed: $out.log)"
  fi
done
export CB_CELL_DIR="$B/e2e"
probe_cores
rm -f "$B"/couette_t*.json
# Google Benchmark's filter: every N and both integrators, at 1 thread (on each core) and at 2.
for run in $RUNS; do
  t=${run%%:*} core=${run#*:}
  filter="BM_Step/n:($(echo $NS | tr ' ' '|'))/verlet:[01]/skin:0/threads:$t/"
  [ -n "$CELLS" ] && filter="($filter|BM_Cell/R:($(echo $CELLS | tr ' ' '|'))/threads:$t/skin:0/)"
  pin=(); [ "$core" != all ] && pin=(taskset -c "$core")
  echo "== couette: ${pin[*]} $B/tests/bench/couette_bench --benchmark_filter='$filter' --benchmark_repetitions=$REPS"
  CB_CACHE_DIR="$B/cache" "${pin[@]}" "$B/tests/bench/couette_bench" --benchmark_filter="$filter" \
    --benchmark_repetitions="$REPS" --benchmark_min_time=1 --benchmark_report_aggregates_only=true \
    --benchmark_out="$B/couette_t${t}_$core.json" --benchmark_out_format=json > "$B/couette_t${t}_$core.txt"
done
echo "   load: $(cut -d' ' -f1-3 /proc/loadavg)"

echo "== LAMMPS: $(lmp -h | sed -n 's/^Large-scale Atomic.Molecular Massively Parallel Simulator - //p') from $PEER; serial on each core and $MPIRUN"
cp "$PEER"/{common.in,gen_data.py,in.prep,in.shear} "$B/lammps/"
# The peer at couette's step too: a copy of its inputs whose dt is 0.12 tc (6 x its tc/50).
mkdir -p "$B/lammps/dt120"
cp "$PEER"/in.shear "$B/lammps/dt120/"
awk '$1 == "variable" && $2 == "dt" { $4 = sprintf("%.6g", 6 * $4) } { print }' "$PEER/common.in" > "$B/lammps/dt120/common.in"
grep -q "variable dt equal" "$B/lammps/dt120/common.in" || { echo "bench.sh: no dt in $PEER/common.in" >&2; exit 2; }
: > "$B/lammps/runs.tsv"
for N in $NS; do
  (
    cd "$B/lammps"
    if [ ! -f "packed_$N.data" ]; then
      Lf=$(python3 gen_data.py "$N" 0.4 1234 "init_$N.data" | sed -E 's/.*Lfinal\(phi=0.82\)=([0-9.]+).*/\1/')
      echo "   preparing packed_$N.data (in.prep, Lf=$Lf)"
      lmp -in in.prep -var data "init_$N.data" -var Lf "$Lf" -var out "packed_$N.data" -log "log.prep_$N" -screen none
    fi
    # About 2 s of loop time per serial run whatever N.
    steps=$(( 40000000 / N / 100 * 100 ))
    here=$(pwd)
    for dt in 20 120; do
      dir=.; [ "$dt" = 120 ] && dir=dt120
      for run in $RUNS; do
        np=${run%%:*} core=${run#*:}
        cmd=(taskset -c "$core" lmp); [ "$np" -gt 1 ] && cmd=($MPIRUN lmp)
        for r in $(seq "$REPS"); do
          log="log.shear_${N}_np${np}_${core}_dt${dt}_$r"
          (cd "$dir" && "${cmd[@]}" -in in.shear -var data "$here/packed_$N.data" -var nsteps "$steps" -log "$log" -screen none)
          log="$dir/$log"
          loop=$(grep "Loop time" "$log" | tail -1 | awk '{print $4}')
          builds=$(grep "Neighbor list builds" "$log" | tail -1 | awk '{print $NF}')
          z=$(awk -v n="$N" '$2 == n && NF == 6 {z = $6} END {print z}' "$log")
          echo -e "$N\t$np\t$steps\t$loop\t$builds\t$z\t$core\t$dt" >> runs.tsv
        done
      done
    done
  )
done
echo "   load: $(cut -d' ' -f1-3 /proc/loadavg)"
probe_cores

python3 - "$B/lammps/runs.tsv" "$B"/couette_t*.json <<'PY'
import json, statistics, sys
from collections import defaultdict
# couette rows: (kind, n, integ, threads, dt in thousandths of tc) -> benchmark, the faster
# core's for one thread; kind "step" (BM_Step, the sheared box) or "cell" (BM_Cell).
rows, cores = {}, {}
CELL_N = {25: 1500, 50: 3100, 100: 8000, 200: 15700}
for f in sys.argv[2:]:
    core = f.rsplit("_", 1)[1].removesuffix(".json")
    for b in json.load(open(f))["benchmarks"]:
        # medians when there are repetitions, the single run otherwise
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
            continue
        if b.get("error_occurred"):
            print(f"   {b['run_name']}: {b.get('error_message')}")
            continue
        name = b["run_name"]
        arg = lambda k: int(name.split(k + ":")[1].split("/")[0])
        threads = arg("threads")
        if name.startswith("BM_Cell"):
            key = ("cell", CELL_N.get(arg("R"), arg("R")), "verlet", threads, round(1000 * b["dt_over_tc"]))
        else:
            key = ("step", arg("n"), "verlet" if "/verlet:1/" in name else "gear", threads, arg("dt"))
        if key not in rows or b["particle_steps_per_second"] > rows[key]["particle_steps_per_second"]:
            rows[key], cores[key] = b, core
by_core = defaultdict(list)
for line in open(sys.argv[1]):
    N, np, steps, loop, builds, z, core, dt = line.rstrip("\n").split("\t")
    by_core[(int(N), int(np), core, int(dt))].append((int(N) * int(steps) / float(loop), 1000 * int(builds) / int(steps), float(z)))
def med(runs, k):
    return statistics.median(r[k] for r in runs) if runs else float("nan")
lmp, lmp_core = {}, {}
for (n, np, core, dt), runs in by_core.items():
    if (n, np, dt) not in lmp or med(runs, 0) > med(lmp[(n, np, dt)], 0):
        lmp[(n, np, dt)], lmp_core[(n, np, dt)] = runs, core
ps = lambda key: rows[key]["particle_steps_per_second"] if key in rows else float("nan")
lps = lambda n, np, dt: med(lmp.get((n, np, dt)), 0)
where = lambda key: f" (cpu{cores[key]})" if key in cores and key[3] == 1 else ""

print("\n== the sheared box (BM_Step) against LAMMPS, same N and dt")
print("| N | integrator | dt/tc | threads | couette particle-steps/s | ns/particle-step | z | rebuilds/1000 steps "
      "| LAMMPS particle-steps/s | LAMMPS z | LAMMPS builds/1000 steps | couette/LAMMPS | 2 threads/1 |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for key, b in sorted(rows.items()):
    kind, n, integ, t, dt = key
    if kind != "step":
        continue
    runs = lmp.get((n, t, dt))
    one = rows.get((kind, n, integ, 1, dt))
    speedup = f"{b['particle_steps_per_second'] / one['particle_steps_per_second']:.2f}" if t == 2 and one else ""
    print(f"| {n} | {integ} | {dt / 1000:.3g} | {t}{where(key)} | {b['particle_steps_per_second']:.3e} | {b['ns_per_particle_step']:.1f} "
          f"| {b['contacts_per_grain']:.2f} | {b['rebuilds_per_1000_steps']:.1f} | {med(runs, 0):.3e} | {med(runs, 2):.2f} "
          f"| {med(runs, 1):.1f} | {b['particle_steps_per_second'] / med(runs, 0):.2f} | {speedup} |")

cells = sorted({k[1] for k in rows if k[0] == "cell"})
if cells:
    print("\n== the cell users run (BM_Cell: V_theta = 2.5, scene defaults, SPEC sampling) against the kernel and LAMMPS")
    print("| N | dt/tc | skin | rebuilds/1000 | samples/1000 | cell 1 thread | kernel (BM_Step) 1 thread, same dt | cell/kernel "
          "| LAMMPS serial, same dt | cell/LAMMPS same dt | LAMMPS serial tc/50 | sim. time/s: cell over LAMMPS at tc/50 "
          "| cell 2 threads | 2 threads/1 | LAMMPS 2 ranks, same dt | cell 2 threads/LAMMPS 2 ranks |")
    print("|" + "---|" * 16)
    for n in cells:
        c1 = rows.get(("cell", n, "verlet", 1, 120))
        if not c1:
            continue
        dt = round(1000 * c1["dt_over_tc"])
        c2 = ps(("cell", n, "verlet", 2, dt))
        k1 = ps(("step", n, "verlet", 1, dt))
        l1, l1s, l2 = lps(n, 1, dt), lps(n, 1, 20), lps(n, 2, dt)
        p1 = c1["particle_steps_per_second"]
        # simulated time per CPU second, in contact times: particle-steps/s x dt/tc
        sim = (p1 * c1["dt_over_tc"]) / (l1s * 0.02)
        print(f"| {n} | {c1['dt_over_tc']:.3f} | {c1['skin']:.2f} | {c1['rebuilds_per_1000_steps']:.1f} | {c1['samples_per_1000_steps']:.1f} "
              f"| {p1:.3e}{where(('cell', n, 'verlet', 1, dt))} | {k1:.3e} | {p1 / k1:.2f} | {l1:.3e} | {p1 / l1:.2f} | {l1s:.3e} | {sim:.1f} "
              f"| {c2:.3e} | {c2 / p1:.2f} | {l2:.3e} | {c2 / l2:.2f} |")
    lo, hi = cells[0], cells[-1]
    if lo != hi:
        for t in (1, 2):
            a, b = rows.get(("cell", lo, "verlet", t, 120)), rows.get(("cell", hi, "verlet", t, 120))
            if a and b:
                print(f"cell ns/particle-step N={hi} over N={lo}, {t} thread(s): {b['ns_per_particle_step'] / a['ns_per_particle_step']:.2f}")
nrep = max((len(v) for v in lmp.values()), default=0)
print(f"\n(couette: median of the repetitions, wall clock; LAMMPS: median of {nrep} runs, 1 and 2 MPI ranks;"
      " z = 2 x contacts / N for both; couette/LAMMPS compares 1 thread with 1 rank, 2 threads with 2 ranks;"
      " 1 thread and 1 rank: each program's faster core, in brackets; LAMMPS at dt = 0.12 tc runs a copy of"
      " the peer's inputs with 6 x its dt)")
PY

# End to end: the prepare command on each cell, and the R25 steady run at V_theta = 2.5 from its
# prepared state (wall seconds as the commands report them in summary.json).
if [ -n "$E2E" ]; then
  echo
  echo "== end to end ($B/app/couette, run.threads = 0: every core; load: $(cut -d' ' -f1-3 /proc/loadavg))"
  echo "| command | wall s | simulated | equilibrium / samples |"
  echo "|---|---|---|---|"
  for cell in $E2E; do
    out="$B/e2e/prepare_$cell"
    rm -rf "$out"
    "$B/app/couette" prepare "assets/scenes/couette_$cell.toml" --out "$out" > "$out.log" 2>&1 || echo "   (prepare $cell failed: $out.log)"
    python3 - "$out/summary.json" "prepare $cell" <<'PY'
import json, sys
try:
    j = json.load(open(sys.argv[1]))
except Exception as e:
    print(f"| {sys.argv[2]} | failed ({e}) | | |"); sys.exit()
p = j.get("preparation", j)
print(f"| {sys.argv[2]} | {p.get('wall_seconds', j.get('wall_seconds', float('nan'))):.1f} | t = {p.get('prepare_time', float('nan')):.1f} "
      f"| equilibrium: {str(p.get('equilibrium')).lower()} |")
PY
  done
  case " $E2E " in *" R25 "*)
    out="$B/e2e/steady_R25"
    rm -rf "$out"
    "$B/app/couette" run assets/scenes/couette_R25.toml --from "$B/e2e/prepare_R25/prepared.ckpt" \
      --set drive.V_theta=2.5 --until-steady --out "$out" > "$out.log" 2>&1 || echo "   (steady R25 failed: $out.log)"
    python3 - "$out/summary.json" <<'PY'
import json, sys
try:
    j = json.load(open(sys.argv[1]))
except Exception as e:
    print(f"| run R25 V=2.5 --until-steady | failed ({e}) | | |"); sys.exit()
print(f"| run R25 V=2.5 --until-steady | {j.get('wall_seconds', float('nan')):.1f} | travel {j.get('wall_travel', float('nan')):.0f} "
      f"| samples: {j.get('samples')} |")
PY
  ;; esac
fi
echo "== load after: $(cut -d' ' -f1-3 /proc/loadavg); bench.sh took $(( $(date +%s) - T0 )) s"
