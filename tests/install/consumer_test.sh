#!/usr/bin/env bash
# The installed package end to end (docs/install.md), run by CTest (tests/CMakeLists.txt): `cmake --install` of this
# build into a prefix inside it, examples/cpp configured and built against that prefix alone, then run on a box
# through an affine lattice, whose exact deformed volume is the box's volume times det A (docs/design.md §5).
# Also: the consumer saw none of the source tree's include folders, a folding stack is refused (exit 3) and a
# missing file is named (exit 1).
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR CXX_COMPILER GENERATOR LIBDIR (CMAKE_INSTALL_LIBDIR)
set -euo pipefail
build=$1 src=$2 cxx=$3 generator=$4 libdir=$5
work=$build/test-tmp/install
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"
fail() { echo "consumer_test: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
for f in bin/ffd "$libdir"/cmake/ffd/ffdConfig.cmake "$libdir"/cmake/ffd/ffdConfigVersion.cmake \
         "$libdir"/cmake/ffd/ffdTargets.cmake "$libdir"/libffd_kernel.a "$libdir"/libffd_io_mesh.a include/ffd/kernel/stack.hpp include/ffd/kernel/stages/bernstein/lattice.hpp \
         include/ffd/solids/mesh/warp.hpp include/ffd/io/stack/file.hpp; do
  [ -e "$prefix/$f" ] || fail "the install lacks $f"
done

cmake -S "$src/examples/cpp" -B "$work/consumer" -G "$generator" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configuring examples/cpp"; }
ffd_dir=$(sed -n 's/^ffd_DIR:PATH=//p' "$work/consumer/CMakeCache.txt")
[ "$ffd_dir" = "$prefix/$libdir/cmake/ffd" ] || fail "find_package(ffd) found '$ffd_dir', not the install in $prefix"
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "building examples/cpp"; }
# Every include path of the consumer comes from the install (or the system), none from the source tree.
# The build tree, and so the prefix, may lie inside the source tree (CI's build/): paths under the prefix or the
# consumer's own build folder are the install's, not the sources'.
leaks=$(grep -Eo -- "-(I|isystem) *$src/[^ \"]*" "$work/consumer/compile_commands.json" |
        sed -E 's/^-(I|isystem) *//' | grep -v -e "^$prefix/" -e "^$work/consumer/" || true)
if [ -n "$leaks" ]; then
  echo "$leaks" >&2
  fail "the consumer was compiled with include folders of the source tree"
fi
exe=$work/consumer/warp_volume
[ -x "$exe" ] || fail "no $exe"

# A box [0,2] x [0,3] x [0,4] (volume 24) as OFF, outward.
cat >"$work/box.off" <<'END_OFF'
OFF
8 12 0
0 0 0
2 0 0
2 3 0
0 3 0
0 0 4
2 0 4
2 3 4
0 3 4
3 0 2 1
3 0 3 2
3 4 5 6
3 4 6 7
3 0 1 5
3 0 5 4
3 1 2 6
3 1 6 5
3 2 3 7
3 2 7 6
3 3 0 4
3 3 4 7
END_OFF

# A degree-(1,1,1) lattice on [-1,3] x [-1,4] x [-1,5] whose control points are A p + b: the affine map x -> A x + b
# inside the box (a global lattice; the box holds the solid strictly). Corner order: index = (i*2 + j)*2 + k.
affine_stack() {  # a11 a12 a13 a21 a22 a23 a31 a32 a33 > stack.json
  awk -v A="$*" 'BEGIN {
    split(A, a, " "); b[1] = 1; b[2] = 2; b[3] = 3
    printf "{ \"format\": \"ffd-stack\", \"version\": 1, \"stages\": [\n"
    printf "  { \"type\": \"bernstein\", \"name\": \"affine\", \"origin\": [-1, -1, -1],\n"
    printf "    \"axes\": [[4, 0, 0], [0, 5, 0], [0, 0, 6]], \"degree\": [1, 1, 1], \"control_points\": ["
    n = 0
    for (i = 0; i <= 1; i++) for (j = 0; j <= 1; j++) for (k = 0; k <= 1; k++) {
      p[1] = -1 + 4 * i; p[2] = -1 + 5 * j; p[3] = -1 + 6 * k
      for (r = 1; r <= 3; r++) q[r] = a[3 * r - 2] * p[1] + a[3 * r - 1] * p[2] + a[3 * r] * p[3] + b[r]
      printf "%s[%.17g, %.17g, %.17g]", (n++ ? ", " : ""), q[1], q[2], q[3]
    }
    printf "] } ] }\n"
  }'
}
det3() { awk -v A="$*" 'BEGIN { split(A, a, " ");
  printf "%.17g\n", a[1] * (a[5] * a[9] - a[6] * a[8]) - a[2] * (a[4] * a[9] - a[6] * a[7]) + a[3] * (a[4] * a[8] - a[5] * a[7]) }'; }

matrix="1.2 0.3 0 0 0.9 0.1 0.2 0 1.1"
affine_stack $matrix >"$work/affine.json"
rc=0
"$exe" "$work/affine.json" "$work/box.off" "$work/warped.stl" >"$work/run.txt" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { cat "$work/run.txt"; fail "warp_volume exited $rc on the affine stack"; }
cat "$work/run.txt"
grep -q '^certificate: valid$' "$work/run.txt" || fail "the affine stack was not certified valid"
volume=$(sed -n 's/^exact volume: //p' "$work/run.txt")
[ -n "$volume" ] || fail "no exact volume printed"
expected=$(awk -v d="$(det3 $matrix)" 'BEGIN { printf "%.17g\n", 24 * d }')
# The exact path integrates polynomials exactly: only rounding is left (about 1e-15 relative here).
awk -v v="$volume" -v e="$expected" 'BEGIN { r = (v - e) / e; if (r < 0) r = -r; exit !(r <= 1e-12) }' ||
  fail "exact volume $volume, closed form 24 det A = $expected"
echo "consumer_test: exact volume $volume = 24 det A = $expected"
[ -s "$work/warped.stl" ] || fail "no warped mesh written"

# A mirror (det A = -1) folds: refused with exit 3 and the certificate's message.
affine_stack 1 0 0 0 1 0 0 0 -1 >"$work/mirror.json"
rc=0
"$exe" "$work/mirror.json" "$work/box.off" >"$work/mirror.txt" 2>&1 || rc=$?
[ "$rc" -eq 3 ] || { cat "$work/mirror.txt"; fail "a folding stack gave exit $rc, not 3"; }
grep -q 'fold' "$work/mirror.txt" || { cat "$work/mirror.txt"; fail "the refusal does not say fold"; }
# A missing stack file: exit 1, the message names it.
rc=0
"$exe" "$work/missing.json" "$work/box.off" >"$work/missing.txt" 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q 'missing.json' "$work/missing.txt" || { cat "$work/missing.txt"; fail "missing file: exit $rc"; }
echo "consumer_test: ok"
