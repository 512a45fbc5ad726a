#!/usr/bin/env bash
# install_check.sh BUILD_DIR WORK_DIR RENDER(0|1): installs BUILD_DIR into WORK_DIR/prefix, then,
# from an empty working directory, checks that the installed couette finds its default scene
# under the prefix and runs a shipped scene from there (with frames where rendering is built:
# the shaders are compiled into the binary, so frames prove it needs nothing from the tree).
set -euo pipefail
build=$1 work=$2 render=$3
rm -rf "$work"; mkdir -p "$work/empty"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
exe=$prefix/bin/couette
scenes=$prefix/share/couette/assets/scenes
for f in "$exe" "$scenes/couette_R25.toml" "$scenes/collision.toml"; do
  [ -e "$f" ] || { echo "not installed: $f"; exit 1; }
done
cd "$work/empty"
help=$("$exe" --help)
grep -qF "$scenes/couette_R25.toml" <<< "$help" || { echo "the installed couette does not name its installed default scene:"; echo "$help"; exit 1; }
frames=(); [ "$render" = 1 ] && frames=(--frames 100 --size 64x48)
"$exe" run "$scenes/collision.toml" --quiet --out run "${frames[@]}"
grep -q '"status": "ok"' run/summary.json || { echo "run from the prefix failed:"; cat run/summary.json; exit 1; }
if [ "$render" = 1 ]; then [ -s run/frames/frame_000000.png ] || { echo "no frame drawn"; exit 1; }; fi
[ -z "$(ls -A "$work/empty" | grep -v '^run$')" ] || { echo "wrote outside --out:"; ls -A; exit 1; }
echo "installed to $prefix and ran $scenes/collision.toml from there"
