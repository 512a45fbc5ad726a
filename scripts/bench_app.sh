#!/usr/bin/env bash
# Rendering costs, in one command (figures in tests/bench/RESULTS.md, "The app"):
#   scripts/bench_app.sh               # R25 and R200, build/ as it is
#   SCENES=R25 B=build scripts/bench_app.sh
# For each real cell (prepared once, kept in $B/bench-cache):
#   - simulation alone: `couette run --steps N` (no frames): particle-steps/s;
#   - offscreen path at 1280x720: `couette run --frames K --plots --size 1280x720` (OSMesa,
#     llvmpipe): frames per second of the drawing thread, and the simulation's rate meanwhile;
#   - window path under Xvfb (1600x900): `couette gui --max-fps 0 --exit-after F`: frames per
#     second flat out, and with the default cap (60 fps, at most half the time drawing), the
#     simulation's rate while the window draws;
#   - the classroom target (issue 10): the window at 1280x720 with the plots on, capped at
#     30 fps (llvmpipe drawing on one core, the simulation on the other): frames per second
#     (target 30) and the simulation's rate against "simulation alone" (target >= 90 %).
#     Wall-clock figures depend on the machine's load; so the same run also reports CPU time
#     (per thread: the drawing thread per frame, llvmpipe rasterising on it, and the
#     simulation thread per step), against the simulation alone's CPU time per step
#     (user+sys of `couette run --steps N` less that of `--steps 1`): what a quiet 2-core
#     laptop turns into frames per second (1 / CPU per frame, at most the 30 fps cap) and into
#     the simulation's rate with the window (CPU per step alone / with the window).
# R200 is prepared with looser equilibrium thresholds than the SPEC's (stress 6 %, kinetic
# energy 1e-5 per grain, wall speed 2e-3, over 1 time unit; approach at 2): the same cell and
# packing, a quarter of an hour instead of much longer on two loaded cores (at 3 % it hovered
# at sigma_rr(Ro)/P = 0.955 for a quarter of an hour); a real R200 state for drawing.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${B:-build}
SCENES=${SCENES:-"R25 R200"}
C="$B/app/couette"
CACHE=${CACHE:-"$B/bench-cache"}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
[ -x "$C" ] || { echo "build first: cmake --build $B -j 2"; exit 1; }
json() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

echo "== machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg); $(date -u +%FT%TZ)"
echo "== LP_NUM_THREADS=${LP_NUM_THREADS:-unset (couette sets its default)}"
for s in $SCENES; do
  scene=assets/scenes/couette_$s.toml
  sets=()
  # every: frames as fast as they can be drawn (fps); sparse: a frame interval the drawing
  # thread keeps up with, i.e. what a movie of a long run costs the simulation.
  steps=20000 every=200 sparse=2000 frames=100
  if [ "$s" = R200 ]; then
    sets=(--set prepare.stress_tol=0.06 --set prepare.ke_per_grain=1e-5 --set prepare.wall_speed=2e-3 --set prepare.window=1 --set prepare.approach_speed=2)
    steps=3000 every=100 sparse=500 frames=30
  fi
  echo "== $s: preparing or loading $CACHE"
  "$C" run "$scene" "${sets[@]}" --cache "$CACHE" --steps 1 --out "$T/warm" --quiet
  # Alone on one thread: the window's simulation runs on one core, beside the drawing on the
  # other, and "its rate without a window" is that of the same one thread. The untimed run
  # above fills the cache, so that the --steps 1 run times only the start-up, not a preparation.
  alone=(--set run.threads=1)
  /usr/bin/time -f "%U %S" -o "$T/cpu1" "$C" run "$scene" "${sets[@]}" "${alone[@]}" --cache "$CACHE" --steps 1 --out "$T/prep" --quiet
  /usr/bin/time -f "%U %S" -o "$T/cpuN" "$C" run "$scene" "${sets[@]}" "${alone[@]}" --cache "$CACHE" --steps "$steps" --out "$T/plain" --quiet
  cpu_alone_us=$(python3 -c "import sys; a=sum(map(float,open(sys.argv[1]).read().split()[-2:])); b=sum(map(float,open(sys.argv[2]).read().split()[-2:])); print(1e6*(b-a)/(int(sys.argv[3])-1))" "$T/cpu1" "$T/cpuN" "$steps")
  plain=$(json "$T/plain/summary.json" particle_steps_per_second)
  log=$("$C" run "$scene" "${sets[@]}" --cache "$CACHE" --steps "$steps" --frames "$every" --plots --size 1280x720 --out "$T/frames" 2>&1 >/dev/null | grep 'drawing took')
  nframes=$(echo "$log" | sed -n 's/^couette: \([0-9]*\) frames.*/\1/p')
  busy=$(echo "$log" | sed -n 's/.*drawing took \([0-9.]*\) s.*/\1/p')
  framed=$(json "$T/frames/summary.json" particle_steps_per_second)
  "$C" run "$scene" "${sets[@]}" --cache "$CACHE" --steps "$steps" --frames "$sparse" --plots --size 1280x720 --out "$T/sparse" --quiet
  sparse_rate=$(json "$T/sparse/summary.json" particle_steps_per_second)
  win_free=$(xvfb-run -a -s "-screen 0 1920x1080x24" "$C" gui "$scene" "${sets[@]}" --cache "$CACHE" --out "$T" --max-fps 0 --exit-after "$frames" 2>&1 | grep 'frames in')
  win_cap=$(xvfb-run -a -s "-screen 0 1920x1080x24" "$C" gui "$scene" "${sets[@]}" --cache "$CACHE" --out "$T" --exit-after "$frames" 2>&1 | grep 'frames in')
  win_720_log=$(xvfb-run -a -s "-screen 0 1920x1080x24" "$C" gui "$scene" "${sets[@]}" --cache "$CACHE" --out "$T" --size 1280x720 --max-fps 30 --exit-after "$frames" 2>&1)
  win_720=$(echo "$win_720_log" | grep 'frames in')
  cpu_720=$(echo "$win_720_log" | grep 'CPU time')
  python3 - "$s" "$plain" "$nframes" "$busy" "$framed" "$win_free" "$win_cap" "$every" "$sparse" "$sparse_rate" "$win_720" "$cpu_720" "$cpu_alone_us" <<'PY'
import re, sys
s, plain, n, busy, framed, free, cap, every, sparse, sparse_rate, w720, cpu720, alone_us = sys.argv[1:]
plain, framed, sparse_rate = float(plain), float(framed), float(sparse_rate)
def parse(line):
    fps = float(re.search(r"([0-9.]+) fps", line).group(1))
    ps = float(re.search(r"steps/s, ([0-9.e+]+) particle", line).group(1))
    return fps, ps
ff, fps_free = parse(free)
cf, fps_cap = parse(cap)
print(f"{s}: simulation alone            {plain:.3g} particle-steps/s")
print(f"{s}: offscreen 1280x720 + plots  {int(n)/float(busy):.1f} fps (drawing thread); simulation with a frame every {every} steps {framed:.3g} ({100*(framed/plain-1):+.0f} %: waits for the drawing)")
print(f"{s}: offscreen, sparse frames    a frame every {sparse} steps: simulation {sparse_rate:.3g} ({100*(sparse_rate/plain-1):+.0f} %)")
print(f"{s}: window 1600x900, no cap     {ff:.1f} fps; simulation meanwhile {fps_free:.3g} ({100*(fps_free/plain-1):+.0f} %)")
print(f"{s}: window, default cap         {cf:.1f} fps; simulation meanwhile {fps_cap:.3g} ({100*(fps_cap/plain-1):+.0f} %)")
tf, tps = parse(w720)
print(f"{s}: window 1280x720 + plots, 30 fps cap  {tf:.1f} fps (target 30); simulation {tps:.3g} = {100*tps/plain:.0f} % of alone (target >= 90 %)  [wall clock, load {open('/proc/loadavg').read().split()[0]}]")
draw_ms = float(re.search(r"drawing thread ([0-9.]+) ms", cpu720).group(1))
sim_us = float(re.search(r"simulation thread ([0-9.]+) us", cpu720).group(1))
alone = float(alone_us)
print(f"{s}: CPU time: drawing {draw_ms:.1f} ms/frame (budget 33.3), simulation {sim_us:.1f} us/step with the window, {alone:.1f} us/step alone")
print(f"{s}: quiet 2-core estimate: {min(30.0, 1e3/draw_ms):.1f} fps (target 30); simulation with the window {100*alone/sim_us:.0f} % of alone (target >= 90 %)")
PY
done
