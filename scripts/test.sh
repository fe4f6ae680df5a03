#!/usr/bin/env bash
# Sets up (packages + Release build) and runs every test with CTest. OpenSCAD is installed so the
# real-client test (our warped STL inside an OpenSCAD difference()) runs instead of being skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh openscad
cd build
ctest --no-tests=error --output-on-failure -j "${FFD_JOBS:-$(nproc)}" --timeout 900
