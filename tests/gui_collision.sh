#!/usr/bin/env bash
# The collision scene in the window (Xvfb): it starts with a gap, and once the grains are apart
# the status JSON's measured restitution matches the law's closed form.
#   gui_collision.sh COUETTE SCENE OUT_DIR
set -euo pipefail
couette=$1 scene=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
# 300 frames of 4 steps: the approach over a quarter diameter (~570 steps), the contact (~50)
# and the rebound; --max-fps 0: a test need not watch in real time (and --steps-per-frame
# replaces the window's slow motion, which is paced by the wall clock).
xvfb-run -a -s "-screen 0 1280x720x24" "$couette" gui "$scene" --classroom --out "$out" \
  --size 1280x720 --max-fps 0 --exit-after 300 --steps-per-frame 4 --status-json "$out/status.json" \
  --screenshot "$out/collision.png" >"$out/couette.log" 2>&1 || { cat "$out/couette.log" >&2; exit 1; }
python3 - "$out/status.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s['collision']
print(f"collision: {c['phase']}, before {c['v_before']}, after {c['v_after']}, "
      f"restitution {c['restitution']} (law {c['restitution_law']:.6f})")
assert c['phase'] == 'apart', 'the grains never separated'
assert c['v_before'][0][0] == 1.0 and c['v_before'][1] == [0.0, 0.0], 'a head-on approach at 1'
# The scene runs Gear at dt/tc = 0.02: a first-order scheme with a dashpot, whose restitution
# error test_integrators measures as 0.1-0.5 dt/tc rms, twice that at the worst phase of the
# contact's end within a step: 0.02 here. The velocities are the snapshot's floats (7 digits).
assert abs(c['restitution'] - c['restitution_law']) < 0.02, c
# Momentum: equal masses, so the centre's velocity (0.5) is kept through the contact.
v = c['v_after']
assert abs(0.5 * (v[0][0] + v[1][0]) - 0.5) < 1e-5, v
PY
echo "PASS: collision in the window: measured restitution matches the law"
