#!/usr/bin/env bash
# The real window under Xvfb: `couette gui SCENE --screenshot F --exit-after N` exits 0 and
# writes a PNG of the window size (ffprobe reads PNG dimensions).
set -euo pipefail
couette=$1 scene=$2 out=$3
rm -f "$out"
xvfb-run -a -s "-screen 0 1920x1080x24" "$couette" gui "$scene" --screenshot "$out" --exit-after 5
size=$(ffprobe -v error -show_entries stream=width,height -of csv=p=0 "$out")
[ "$size" = "1600,900" ] || { echo "screenshot is $size, expected 1600,900"; exit 1; }
