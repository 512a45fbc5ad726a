#!/usr/bin/env bash
# The real window under Xvfb on the R25 cell:
#   gui_screenshot.sh COUETTE CHECKER SCENE OUT.png CACHE_DIR
# `couette gui SCENE --screenshot OUT --exit-after N` prepares the cell (or loads it from
# CACHE_DIR: seconds the first time, under one the next), shears N frames, writes the window and
# exits 0; CHECKER then asserts what the picture holds (wall grains, coloured grains, plots).
set -euo pipefail
couette=$1 checker=$2 scene=$3 out=$4 cache=$5
rm -f "$out"
xvfb-run -a -s "-screen 0 1920x1080x24" "$couette" gui "$scene" --cache "$cache" --out "$(dirname "$out")" \
  --screenshot "$out" --exit-after 20
"$checker" "$out" 1600 900
