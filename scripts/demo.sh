#!/usr/bin/env bash
# Sets up (packages + Release build) and runs the main job: `ffd demo` writing into out/demo.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build/bin/ffd demo --out "${1:-out/demo}"
