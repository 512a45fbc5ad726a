#!/usr/bin/env bash
# The classroom window driven by real X input (xdotool) under Xvfb:
#   gui_classroom.sh COUETTE SCENE OUT_DIR CACHE_DIR
# Starts `couette gui SCENE --classroom --status-json`, waits for the sheared cell, then, as a
# teacher would: clicks Pause, clicks a grain, presses 2 (force chains) and C (screenshot), and
# checks each effect in the status dump the window writes every frame (and the screenshot).
set -euo pipefail
if [[ "${1:-}" != --inner ]]; then
  exec xvfb-run -a -s "-screen 0 1600x900x24" "$0" --inner "$@"
fi
shift
couette=$1 scene=$2 out=$3 cache=$4
rm -rf "$out" && mkdir -p "$out"
status=$out/status.json
"$couette" gui "$scene" --classroom --cache "$cache" --out "$out" --status-json "$status" --max-fps 30 \
  >"$out/couette.log" 2>&1 &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT

# q KEY: a field of the latest status (a Python expression over s).
q() { python3 -c "import json,sys; s=json.load(open('$status')); print($1)"; }
# wait_for EXPR SECONDS WHAT: until EXPR holds in the status, or fail saying WHAT.
wait_for() {
  local t=0
  until [[ -f $status ]] && [[ "$(q "$1" 2>/dev/null)" == True ]]; do
    sleep 0.5
    t=$((t + 1))
    if ((t > 2 * $2)); then
      echo "FAIL: $3 (waited $2 s); status:" >&2
      cat "$status" >&2 || true
      tail -5 "$out/couette.log" >&2
      exit 1
    fi
    kill -0 $pid 2>/dev/null || { echo "FAIL: couette exited; log:" >&2; cat "$out/couette.log" >&2; exit 1; }
  done
}
# Preparation on a cold cache takes about a minute on two cores.
wait_for "s['ready'] and s['playing'] and s['frame'] > 5" 600 "the cell is sheared and playing"
wait_for "s['classroom'] and s['whole_ring'] and s['colouring'] == 'velocity'" 5 "classroom preset"
wid=$(xdotool search --sync --onlyvisible --name '^couette$' | head -1)

click() { xdotool mousemove --window "$wid" "$1" "$2" click 1; }
# Pause: the button's centre, from the window's own account of its controls.
read -r bx by < <(q "'%d %d' % (s['widgets']['play_pause'][0] + s['widgets']['play_pause'][2] / 2, s['widgets']['play_pause'][1] + s['widgets']['play_pause'][3] / 2)")
click "$bx" "$by"
wait_for "s['paused']" 10 "Pause click pauses the simulation"
step=$(q "s['step']")
sleep 1
[[ "$(q "s['step']")" == "$step" ]] || { echo "FAIL: steps advance while paused" >&2; exit 1; }

# A grain: click where the window says the probe grain is drawn.
read -r gid gx gy < <(q "'%d %d %d' % (s['probe_grain']['id'], s['probe_grain']['x'], s['probe_grain']['y'])")
click "$gx" "$gy"
wait_for "s['pinned_grain'] == $gid" 10 "click on grain $gid pins it"

# Colouring by key, then a screenshot by key; quick taps are queued, not lost.
xdotool key --window "$wid" 2
wait_for "s['colouring'] == 'forces'" 10 "key 2 switches to force chains"
xdotool key --window "$wid" c
wait_for "'screenshot_000.png' in s['message']" 10 "key C writes a screenshot"
shot=$out/screenshot_000.png
python3 - "$shot" <<'PY'
import struct, sys, zlib
# Decode the PNG (8-bit RGB, as write_png makes it) and look for the force-chain colours:
# magma's pink-red middle (the weaker chains), which the velocity colouring (viridis: blue,
# green, yellow) never draws.
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
pos, idat, w, h = 8, b'', 0, 0
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR': w, h = struct.unpack('>II', body[:8])
    if kind == b'IDAT': idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride, rows, prev = 3 * w, [], bytearray(3 * w)
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - 3] if i >= 3 else 0
        b = prev[i]
        c = prev[i - 3] if i >= 3 else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(line); prev = line
# Middle third of the width: the grains' view between the controls and the plots.
pink = 0
for y in range(0, h, 2):
    line = rows[y]
    for x in range(w // 3, 2 * w // 3, 2):
        r, g, b = line[3 * x:3 * x + 3]
        if r > 150 and g < 110 and b > 60: pink += 1
print(f'{w}x{h}, force-chain pink samples: {pink}')
assert pink > 200, 'no force chains drawn in the grains view'
PY
echo "PASS: classroom window: pause, pin grain $gid, force chains by key, screenshot"
