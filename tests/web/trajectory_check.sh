#!/usr/bin/env bash
# web.trajectory_matches_native: the same starting state stepped by the native and the
# WebAssembly build of the core must give the same digest (tests/web/trajectory.cpp).
# Usage: trajectory_check.sh NATIVE_TRAJECTORY WEB_BUILD_DIR WORK_DIR SCENE STEPS
# Exit 77 (skipped) when the web build is absent, unless COUETTE_REQUIRE_WEB=1 (.ci/run).
set -euo pipefail
native=$1 web=$2/couette_trajectory.js work=$3 scene=$4 steps=$5
if [ ! -f "$web" ]; then
  echo "no web build at $2 (scripts/build-web.sh)"
  [ "${COUETTE_REQUIRE_WEB:-0}" = 1 ] && exit 1
  exit 77
fi
mkdir -p "$work"
"$native" --save "$scene" "$work/start.ckpt"
a=$("$native" "$work/start.ckpt" "$steps")
b=$(node --no-experimental-fetch "$web" "$work/start.ckpt" "$steps")
echo "native: $a"
echo "wasm:   $b"
[ "$(echo "$a" | grep '^digest')" = "$(echo "$b" | grep '^digest')" ] || { echo "digests differ"; exit 1; }
echo "same digest after $steps steps"
