#!/usr/bin/env bash
# The reliability part of CI (docs/reliability.md), run by scripts/test.sh after the Release tests:
# (a) tests under AddressSanitizer + UndefinedBehaviorSanitizer (GCC, build-asan/), (b) the libFuzzer
# targets (clang-14, build-fuzz/) for FFD_FUZZ_SECONDS each (default 60). Prints the wall time of each part.
# Environment: FFD_JOBS (parallelism), FFD_FUZZ_SECONDS, FFD_SANITIZE_FULL=1 (every test binary; default the
# kernel and io tests), FFD_SANITIZE_TESTS (a ctest -R regex overriding the default),
# FFD_SANITIZE_EXCLUDE (a ctest -E regex), FFD_FUZZ_PARALLEL (default: FFD_JOBS).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${FFD_JOBS:-$(nproc)}

# Sanitizer options: stop at the first report, with a stack trace; leaks count. UBSan is compiled with
# -fno-sanitize-recover, so undefined behaviour aborts the test. Suppressions cover third-party code only.
asan_options="halt_on_error=1:detect_leaks=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
lsan_options="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
ubsan_options="halt_on_error=1:print_stacktrace=1:suppressions=$root/scripts/sanitizers/ubsan.supp"

# Nothing is excluded: the certificate test that once failed only in this build did so because GCC's SLP
# vectoriser miscompiled the Release build's test lattice (CMakeLists.txt); FFD_SANITIZE_EXCLUDE (ctest -E).
exclude=${FFD_SANITIZE_EXCLUDE-}

# What runs under the sanitizers. A GCC ASan+UBSan build of everything takes about 30 minutes on 2 cores (the
# CGAL and OpenVDB translation units), too long for CI next to the Release tests: CI builds and runs the
# kernel and io test binaries (every reader of JSON and points files); the mesh readers run instrumented
# in the fuzz targets below. FFD_SANITIZE_FULL=1 builds and runs the whole suite (docs/reliability.md).
if [ "${FFD_SANITIZE_FULL:-0}" = 1 ]; then
  asan_targets=(all)
  default_tests=""
else
  asan_targets=(ffd_test_kernel ffd_test_io)
  default_tests="^ffd_test_(kernel|io):"
fi
tests=${FFD_SANITIZE_TESTS-$default_tests}

t0=$(date +%s)
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFFD_SANITIZE=ON -DFFD_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j "$jobs" --target "${asan_targets[@]}"
t1=$(date +%s)
(cd build-asan && ASAN_OPTIONS=$asan_options LSAN_OPTIONS=$lsan_options UBSAN_OPTIONS=$ubsan_options ctest --no-tests=error --output-on-failure -j "$jobs" --timeout 1800 \
  ${tests:+-R "$tests"} ${exclude:+-E "$exclude"})
t2=$(date +%s)
# On a dedicated CI machine the targets run side by side, one per core. A fixed seed and run count bound the
# work, but the run is not bit-reproducible (libFuzzer's coverage feedback varies with addresses and timing):
# it is a short fuzzing run and can find a new bug on an unchanged tree (docs/reliability.md).
FFD_FUZZ_DETERMINISTIC=${FFD_FUZZ_DETERMINISTIC-1} FFD_FUZZ_PARALLEL=${FFD_FUZZ_PARALLEL:-$jobs} \
  scripts/fuzz.sh "${FFD_FUZZ_SECONDS:-60}"
t3=$(date +%s)
echo "reliability: sanitizer build $((t1 - t0)) s, sanitizer tests $((t2 - t1)) s, fuzz build+runs $((t3 - t2)) s"
