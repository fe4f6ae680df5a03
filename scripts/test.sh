#!/usr/bin/env bash
# Sets up (packages + Release build) and runs every test with CTest. OpenSCAD is installed so the
# real-client test (our warped STL inside an OpenSCAD difference()) runs instead of being skipped.
# Then scripts/reliability.sh: the tests again under ASan+UBSan, and each fuzz target for FFD_FUZZ_SECONDS
# (default 12). FFD_SKIP_RELIABILITY=1 runs the Release tests only.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh openscad
(cd build && ctest --no-tests=error --output-on-failure -j "${FFD_JOBS:-$(nproc)}" --timeout 900)
if [ "${FFD_SKIP_RELIABILITY:-0}" != 1 ]; then
  scripts/reliability.sh
fi
