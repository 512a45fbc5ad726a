#!/usr/bin/env bash
# Installs every Debian package that the build, the tests and the app need.
# Idempotent: asks apt only for what is missing, so a second run does nothing.
set -euo pipefail
pkgs=(
  cmake g++ make pkg-config
  libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  libosmesa6-dev libglfw3-dev libimgui-dev libpng-dev python3-glad
  ffmpeg xvfb xauth xdotool
  # numpy: vtk_readback.py reads the VTK arrays through vtkmodules.util.numpy_support, and
  # Debian's python3-vtk9 does not depend on it. ccache: rebuilds of a second tree (CI's clone).
  python3 python3-vtk9 python3-numpy clang-format ccache
  # The campaign's Slurm test (scripts/slurm-local.sh): a one-node cluster on localhost. About
  # 80 s to install on a loaded 2-core machine; the packages start nothing in a container
  # (no init), and the test starts and stops its own daemons under a temporary folder.
  slurm-wlm munge
  # The browser build (scripts/build-web.sh) and its tests (ctest -L web): Debian's Emscripten,
  # which brings its clang, binaryen and node, and the Chromium that tests/web/ drives headless.
  emscripten chromium
)
root=$(cd "$(dirname "$0")/.." && pwd)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm comes with NodeSource's nodejs but is a package of its own in Debian: ask for it only where
# no npm exists, so that a NodeSource node is not replaced by Debian's.
command -v npm > /dev/null || missing+=(npm)
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Dear ImGui's core for the browser build. Debian ships ImGui as a native library only
# (libimgui-dev holds the headers and the backends' sources, not imgui.cpp), so the source
# package of the same version is unpacked into .deps/ (git-ignored): here, never at build time.
imgui_version=$(dpkg-query -W -f='${source:Version}' libimgui-dev)
imgui_dir="$root/.deps/imgui-$imgui_version"
if [ ! -f "$imgui_dir/imgui.cpp" ]; then
  if ! apt-get source -qq --print-uris "imgui=$imgui_version" > /dev/null 2>&1; then
    # No deb-src entry on this machine: one for the same archive, main only.
    codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      "$codename" | $SUDO tee /etc/apt/sources.list.d/couette-deb-src.sources > /dev/null
    $SUDO apt-get update -qq
  fi
  tmp=$(mktemp -d)
  # apt downloads as its own user, which must be able to write there.
  if [ "$(id -u)" -eq 0 ] && id _apt > /dev/null 2>&1; then chown _apt "$tmp"; fi
  (cd "$tmp" && apt-get source -qq --download-only "imgui=$imgui_version" &&
    tar xf imgui_*.orig.tar.*)
  mkdir -p "$root/.deps"
  rm -rf "$imgui_dir"
  mv "$tmp"/imgui-*/ "$imgui_dir"
  rm -rf "$tmp"
  echo "unpacked Dear ImGui $imgui_version's sources into .deps/"
fi

# puppeteer-core, which drives Chromium in the browser tests, at the versions of its lock file.
if [ ! -f "$root/tests/web/node_modules/puppeteer-core/package.json" ]; then
  npm ci --prefix "$root/tests/web" --no-audit --no-fund --loglevel=error
fi
