#!/usr/bin/env bash
# Builds the WebAssembly version of the core into build-web/ with Debian's Emscripten
# (scripts/install-deps.sh installs it): sim/ and the trajectory check of ctest -L web
# (cmake/web.cmake). Usage: scripts/build-web.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-web}
# Debian's nodejs may not look in Debian's module folder, where Emscripten's own JavaScript
# dependencies (acorn) are installed.
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
mkdir -p "$dir"
emcmake cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release > "$dir/configure.log" 2>&1 ||
  { cat "$dir/configure.log"; exit 1; }
cmake --build "$dir" -j "${JOBS:-2}"
