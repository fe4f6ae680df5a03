#!/usr/bin/env bash
# Sets up (packages + Release build) and runs every test with CTest. OpenSCAD is installed so the
# real-client test (our warped STL inside an OpenSCAD difference()) runs instead of being skipped, and FreeCAD so
# the macro test (integrations/freecad) runs under freecadcmd.
# Then scripts/reliability.sh: the tests again under ASan+UBSan, and each fuzz target for FFD_FUZZ_SECONDS
# (default 12). FFD_SKIP_RELIABILITY=1 runs the Release tests only.
set -euo pipefail
cd "$(dirname "$0")/.."
FFD_SETUP_NO_BUILD=1 scripts/setup.sh openscad
# FreeCAD (freecad-python3, about 740 MB; about 2 minutes to install here) for the FreeCAD macro test: a second apt
# run, in the background while the build runs. setup's packages are installed by now, so the two never wait for
# each other's apt lock; the tests wait for it.
freecad_log="$(mktemp)"
(
  if ! dpkg-query -W -f='${Status}' freecad-python3 2>/dev/null | grep -q "install ok installed"; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get -o DPkg::Lock::Timeout=900 update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get -o DPkg::Lock::Timeout=900 install -y -qq --no-install-recommends freecad-python3
  fi
) >"$freecad_log" 2>&1 &
freecad_pid=$!
scripts/setup.sh openscad
if ! wait "$freecad_pid"; then
  cat "$freecad_log" >&2
  echo "test: installing freecad-python3 failed" >&2
  exit 1
fi
(cd build && ctest --no-tests=error --output-on-failure -j "${FFD_JOBS:-$(nproc)}" --timeout 900)
if [ "${FFD_SKIP_RELIABILITY:-0}" != 1 ]; then
  scripts/reliability.sh
fi
