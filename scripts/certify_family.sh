#!/usr/bin/env bash
# The full certificate family (docs/certificates.md): bends, twists, S-bends and bends past a full turn, and
# N random global lattices (default 10003, 1429 per amplitude; CI runs 1050) checked against dense sampling of
# det J and the inverse map's second-preimage search. Prints the decided-fraction table by amplitude, with and
# without the boundary-embedding rule. Needs a Release build in build/ (scripts/setup.sh).
# Usage: scripts/certify_family.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-10003}
[ -x build/bin/ffd_test_kernel ] || { echo "certify_family: build/bin/ffd_test_kernel missing: run scripts/setup.sh" >&2; exit 1; }
FFD_CERT_FAMILY_LATTICES=$n exec build/bin/ffd_test_kernel "[family]"
