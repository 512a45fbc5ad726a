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
  python3-vtk9 python3-numpy clang-format ccache
  # The campaign's Slurm test (scripts/slurm-local.sh): a one-node cluster on localhost. About
  # 80 s to install on a loaded 2-core machine; the packages start nothing in a container
  # (no init), and the test starts and stops its own daemons under a temporary folder.
  slurm-wlm munge
  # The browser build (scripts/build-web.sh) and its tests (ctest -L web): Debian's Emscripten,
  # which brings its clang, binaryen and node.
  emscripten
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
echo "installing: ${missing[*]}"
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
