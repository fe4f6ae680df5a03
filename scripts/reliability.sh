#!/usr/bin/env bash
# The reliability part of CI (docs/reliability.md), run by scripts/test.sh after the Release tests:
# (a) tests under AddressSanitizer + UndefinedBehaviorSanitizer (GCC, build-asan/), (b) the multi-threaded
# tests under ThreadSanitizer (GCC, build-tsan/; with (c) they run beside the fuzz build), (c) the libFuzzer
# targets (clang-14, build-fuzz/) for FFD_FUZZ_SECONDS each (default 12). Prints the wall and CPU time of each part.
# Environment: FFD_JOBS (parallelism), FFD_RELIABILITY_PARTS (which parts, default "asan tsan fuzz"),
# FFD_FUZZ_SECONDS, FFD_SANITIZE_FULL=1 (every test binary under ASan; default the kernel and io tests),
# FFD_SANITIZE_TESTS (a ctest -R regex overriding the default), FFD_SANITIZE_EXCLUDE (a ctest -E regex),
# FFD_CERT_FAMILY_LATTICES (random lattices of the certificate family under ASan, default 210),
# FFD_CERT_RANDOM_LATTICES (random lattices of the certificate soundness test under ASan, default 400),
# FFD_TSAN_TESTS / FFD_TSAN_EXCLUDE (ctest -R / -E regexes for the TSan part), FFD_FUZZ_PARALLEL (default: FFD_JOBS).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${FFD_JOBS:-$(nproc)}
parts=" ${FFD_RELIABILITY_PARTS:-asan tsan fuzz} "
for p in $parts; do
  case $p in asan | tsan | fuzz) ;; *) echo "reliability.sh: unknown part '$p' (asan, tsan, fuzz)" >&2; exit 2 ;; esac
done
want() { [[ $parts == *" $1 "* ]]; }

# Wall seconds and CPU seconds (user+sys of every finished child of this shell) for the summary.
ticks_per_s=$(getconf CLK_TCK)
cpu_ticks() { awk '{print $14 + $15 + $16 + $17}' "/proc/$$/stat"; }
summary=()
t_wall=0 t_cpu=0
part_begin() { t_wall=$(date +%s); t_cpu=$(cpu_ticks); }
part_end() {  # label
  summary+=("$1 $(($(date +%s) - t_wall)) s wall, $((($(cpu_ticks) - t_cpu) / ticks_per_s)) s CPU")
}

# Sanitizer options: stop at the first report, with a stack trace; leaks count. UBSan is compiled with
# -fno-sanitize-recover, so undefined behaviour aborts the test. Suppressions cover third-party code only.
asan_options="halt_on_error=1:detect_leaks=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
lsan_options="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
ubsan_options="halt_on_error=1:print_stacktrace=1:suppressions=$root/scripts/sanitizers/ubsan.supp"
# ThreadSanitizer: the first report ends the test binary with exit code 66, so the ctest case fails.
tsan_options="halt_on_error=1:exitcode=66:second_deadlock_stack=1:print_suppressions=0:suppressions=$root/scripts/sanitizers/tsan.supp"

# With the ASan part, the TSan tree builds beside it from the start (build-tsan/build.log): each build alone leaves a
# core idle while make links or waits on its last translation units, and the ASan tests (a few long ones) use about
# one core; side by side the two keep both cores busy (docs/reliability.md "CI time"). FFD_TSAN_BESIDE=0: one after
# the other, as before.
tsan_configure() {
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFFD_TSAN=ON -DFFD_BUILD_BENCHMARKS=OFF >/dev/null
}
tsan_build_pid=""
if want tsan && want asan && [ "${FFD_TSAN_BESIDE:-1}" = 1 ]; then
  tsan_configure
  tsan_build_start=$(date +%s)
  cmake --build build-tsan -j "$jobs" --target ffd_test_tsan >build-tsan/build.log 2>&1 &
  tsan_build_pid=$!
  trap 'kill "$tsan_build_pid" 2>/dev/null || true' EXIT
fi

if want asan; then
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
    asan_targets=(ffd_sanitizer_tests)  # ffd_test_kernel and ffd_test_io, as one make goal (tests/CMakeLists.txt)
    default_tests="^ffd_test_(kernel|io):"
  fi
  tests=${FFD_SANITIZE_TESTS-$default_tests}

  part_begin
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFFD_SANITIZE=ON -DFFD_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build-asan -j "$jobs" --target "${asan_targets[@]}"
  part_end "sanitizer build"
  part_begin
  # The random certificate family at 210 lattices instead of 1050: the Release run does the full population;
  # here it is the same code under the sanitizers, and the 1050 took two minutes of the CI budget.
  # Likewise the random certificate lattices at 400 instead of 1200.
  (cd build-asan && FFD_CERT_FAMILY_LATTICES=${FFD_CERT_FAMILY_LATTICES:-210} \
    FFD_CERT_RANDOM_LATTICES=${FFD_CERT_RANDOM_LATTICES:-400} ASAN_OPTIONS=$asan_options \
    LSAN_OPTIONS=$lsan_options UBSAN_OPTIONS=$ubsan_options \
    ctest --no-tests=error --output-on-failure -j "$jobs" --timeout 1800 ${tests:+-R "$tests"} ${exclude:+-E "$exclude"})
  part_end "sanitizer tests"
fi

if want tsan; then
  # One test binary of the multi-threaded paths (tests/tsan/tests.cmake): kernel batches, level-set warp and
  # mass, mesh mass, the progress contract. TBB's handoffs are made visible to TSan by the annotation library
  # linked into it (tests/tsan/tbb_annotations.cpp); scripts/sanitizers/tsan.supp lists third-party reports.
  if [ -n "$tsan_build_pid" ]; then
    tsan_build_rc=0
    wait "$tsan_build_pid" || tsan_build_rc=$?
    trap - EXIT
    summary+=("tsan build $(($(date +%s) - tsan_build_start)) s wall, beside the sanitizer part")
    if [ "$tsan_build_rc" -ne 0 ]; then
      tail -50 build-tsan/build.log
      echo "reliability.sh: the ThreadSanitizer build failed (build-tsan/build.log)" >&2
      exit "$tsan_build_rc"
    fi
  else
    part_begin
    tsan_configure
    cmake --build build-tsan -j "$jobs" --target ffd_test_tsan
    part_end "tsan build"
  fi
  # Excluded by default: the two implicit/VDB/mesh agreement tests, which take over 10 minutes each under TSan
  # (dense classification sweeps); the other level-set tests run the same conversion, warp and mass code.
  tsan_exclude=${FFD_TSAN_EXCLUDE-agree}
  run_tsan_tests() {
    (cd build-tsan && TSAN_OPTIONS=$tsan_options \
      ctest --no-tests=error --output-on-failure -j "$jobs" --timeout 1800 -R "${FFD_TSAN_TESTS:-^ffd_test_tsan:}" \
      ${tsan_exclude:+-E "$tsan_exclude"})
  }
  if want fuzz; then
    # A few long tests keep the TSan run on about one core: it runs beside the fuzz build (which has the other),
    # its output kept in build-tsan/tsan-tests.log and printed when it ends, below.
    tsan_start=$(date +%s)
    run_tsan_tests >build-tsan/tsan-tests.log 2>&1 &
    tsan_pid=$!
    trap 'kill "$tsan_pid" 2>/dev/null || true' EXIT
  else
    part_begin
    run_tsan_tests
    part_end "tsan tests"
  fi
fi

if want fuzz; then
  # On a dedicated CI machine the targets run side by side, one per core. A fixed seed and run count bound the
  # work, but the run is not bit-reproducible (libFuzzer's coverage feedback varies with addresses and timing):
  # it is a short fuzzing run and can find a new bug on an unchanged tree (docs/reliability.md).
  part_begin
  FFD_FUZZ_DETERMINISTIC=${FFD_FUZZ_DETERMINISTIC-1} FFD_FUZZ_PARALLEL=${FFD_FUZZ_PARALLEL:-$jobs} \
    scripts/fuzz.sh "${FFD_FUZZ_SECONDS:-12}"
  part_end "fuzz build+runs"
fi
if [ -n "${tsan_pid:-}" ]; then
  tsan_rc=0
  wait "$tsan_pid" || tsan_rc=$?
  trap - EXIT
  cat build-tsan/tsan-tests.log
  summary+=("tsan tests $(($(date +%s) - tsan_start)) s wall, beside the fuzz build")
  if [ "$tsan_rc" -ne 0 ]; then
    echo "reliability.sh: the ThreadSanitizer tests failed (build-tsan/tsan-tests.log)" >&2
    exit "$tsan_rc"
  fi
fi
echo "reliability:"
for s in "${summary[@]}"; do echo "  $s"; done
