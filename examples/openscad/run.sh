#!/usr/bin/env bash
# The OpenSCAD workflow of the README: model a part in OpenSCAD, export it, twist it with ffd (certified, warped
# with refinement), import the result into an OpenSCAD difference() and render that. Each step's exit status is
# checked, and the result: the warp is valid and keeps the volume (a twist has det J = 1), OpenSCAD renders the
# difference without errors, and its output is a closed solid smaller than the warped part.
# Usage: examples/openscad/run.sh [--ffd PATH] [--out DIR]   (defaults: build/bin/ffd, out/openscad)
# Exit 0 on success, 1 on a failed check, 77 when openscad is not installed (CTest counts that as skipped).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
ffd=$root/build/bin/ffd out=$root/out/openscad
while [ $# -gt 0 ]; do
  case $1 in
    --ffd) ffd=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "usage: $0 [--ffd PATH] [--out DIR]" >&2; exit 2 ;;
  esac
done
fail() { echo "openscad example: FAIL: $*" >&2; exit 1; }
command -v openscad >/dev/null 2>&1 || { echo "openscad example: openscad is not installed (apt-get install openscad): skipped"; exit 77; }
[ -x "$ffd" ] || fail "no ffd program at $ffd (build it first: bash scripts/demo.sh, or pass --ffd)"
mkdir -p "$out"
rm -f "$out"/part.stl "$out"/warped.stl "$out"/result.stl

# OpenSCAD exits 0 on many problems (a non-manifold result exports with a warning): its log is checked as well.
scad() {  # log args...
  local log=$1 rc=0
  shift
  openscad "$@" >"$log" 2>&1 || rc=$?
  [ "$rc" -eq 0 ] || { cat "$log"; fail "openscad $* exited $rc"; }
  if grep -E "ERROR|CGAL error|valid 2-manifold|WARNING: (No top level|Ignoring)" "$log"; then fail "openscad $*: see $log"; fi
}
json_number() { sed -n "s/.*\"$1\": *\([-0-9.eE+]*\).*/\1/p" "$2" | head -1; }

# 1. The part, exported from OpenSCAD.
scad "$out/export.log" -o "$out/part.stl" --export-format binstl "$here/part.scad"
[ -s "$out/part.stl" ] || fail "OpenSCAD wrote no part.stl"
"$ffd" mass "$out/part.stl" --json >"$out/part_mass.json" || fail "ffd mass part.stl"
v_part=$(json_number volume "$out/part_mass.json")

# 2. The stack, certified for the part, and the warp.
"$ffd" check "$here/twist.json" --solid "$out/part.stl" || fail "ffd check: the twist is not certified valid for the part"
"$ffd" warp "$out/part.stl" "$out/warped.stl" --stack "$here/twist.json" --json >"$out/warp.json" ||
  { cat "$out/warp.json"; fail "ffd warp exited $?"; }
[ -s "$out/warped.stl" ] || fail "ffd warp wrote no warped.stl"
v_exact=$(json_number volume_exact "$out/warp.json")
v_warped=$(json_number volume_mesh "$out/warp.json")
# det J = 1: the exact deformed volume is the part's (adaptive quadrature: to its 1e-10 tolerance).
awk -v a="$v_exact" -v b="$v_part" 'BEGIN { r = (a - b) / b; if (r < 0) r = -r; exit !(r <= 1e-8) }' ||
  fail "the twist changed the exact volume: $v_part -> $v_exact"

# 3. The warped part imported into OpenSCAD's difference(), rendered and exported.
scad "$out/cut.log" -o "$out/result.stl" --export-format binstl -D "warped=\"$out/warped.stl\"" "$here/cut.scad"
[ -s "$out/result.stl" ] || fail "OpenSCAD wrote no result.stl"
# ffd reads it as a closed, oriented solid (or refuses it, saying why) and measures it.
"$ffd" mass "$out/result.stl" --json >"$out/result_mass.json" || fail "the OpenSCAD result is not a closed solid"
v_result=$(json_number volume "$out/result_mass.json")
awk -v r="$v_result" -v w="$v_warped" 'BEGIN { exit !(r > 0.8 * w && r < w) }' ||
  fail "the difference has volume $v_result; the warped part $v_warped (the cuts remove a few per cent)"
echo "openscad example: part $v_part, twisted (exact) $v_exact, warped mesh $v_warped, after difference() $v_result"
echo "openscad example: ok ($out/result.stl)"
