#!/usr/bin/env bash
# Installs the Debian packages the project needs (idempotent, waits for the apt lock), then configures
# and builds Release into build/. Usage: scripts/setup.sh [extra apt packages...]; FFD_SETUP_NO_BUILD=1 stops after
# the packages.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libtbb-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libopenvdb-dev libboost-iostreams-dev python3-imath
  nlohmann-json3-dev libcli11-dev catch2 libbenchmark-dev libpng-dev lib3mf-dev libexpat1-dev
  libhwy-dev
  pybind11-dev python3-pybind11 python3-numpy python3-dev
  clang-14 libfuzzer-14-dev llvm-14 time
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get -o DPkg::Lock::Timeout=900 update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get -o DPkg::Lock::Timeout=900 install -y -qq --no-install-recommends "${missing[@]}"
fi

# FFD_SETUP_NO_BUILD=1: packages only (scripts/test.sh installs FreeCAD in the background while it builds).
[ "${FFD_SETUP_NO_BUILD:-0}" != 1 ] || exit 0
jobs="${FFD_JOBS:-$(nproc)}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFFD_REQUIRE_PYTHON=ON ${FFD_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "$jobs"
