#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan+UBSan, build-fuzz/) and runs each for a bounded time, one
# process on one core per target (the targets also pin TBB to one thread).
# Usage: scripts/fuzz.sh [seconds-per-target] [target...]  (default 60 s, all targets).
# Seeds: fuzz/seeds/<kind>/ plus the matching files of tests/data/ (assembled here at run time, nothing
# copied into git). The corpus grows in build-fuzz/fuzz-corpus/<target>/ across runs; crashes, leaks,
# timeouts and out-of-memory inputs land in build-fuzz/fuzz-artifacts/<target>/ (see docs/reliability.md).
# Prints per target: runs, CPU seconds, coverage (cov = edges, ft = features), findings. Exit 1 on any finding.
# Environment: FFD_FUZZ_BUILD (build dir), FFD_JOBS (build parallelism), FFD_FUZZ_RSS_MB (default 2048),
# FFD_FUZZ_TIMEOUT (seconds per input, default 10), FFD_FUZZ_PARALLEL (targets run at once, default 1),
# FFD_FUZZ_DETERMINISTIC=1 (CI: a fixed seed and a fixed number of runs per target, still capped by the time;
# not bit-reproducible, since the coverage feedback varies with addresses and timing),
# CC/CXX (default clang-14/clang++-14).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seconds=${1:-60}
shift || true
build=${FFD_FUZZ_BUILD:-$root/build-fuzz}
jobs=${FFD_JOBS:-$(nproc)}
rss_mb=${FFD_FUZZ_RSS_MB:-2048}
timeout_s=${FFD_FUZZ_TIMEOUT:-10}

all_targets=(fuzz_stack_json fuzz_implicit_json fuzz_points fuzz_mesh_stl fuzz_mesh_stl_binary fuzz_mesh_off
             fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_amf)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

CC=${CC:-clang-14} CXX=${CXX:-clang++-14} cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFFD_FUZZ=ON \
  -DFFD_BUILD_TESTS=OFF -DFFD_BUILD_BENCHMARKS=OFF >/dev/null
# All targets: the one custom target that depends on them, so that make builds them in parallel (several --target
# goals are built one after another, each ending in a one-core compile and link).
if [ $# -eq 0 ]; then
  cmake --build "$build" -j "$jobs" --target ffd_fuzzers
else
  cmake --build "$build" -j "$jobs" --target "${targets[@]}"
fi

# Per target: seed kind, tests/data file pattern, -max_len (bytes) and dictionary.
# max_len: the hand-made seeds and most real exports in tests/data fit; longer inputs only slow each run
# (the mesh repair and mass are O(faces)), and a truncated export is itself a useful malformed seed.
kind_of() { case $1 in
  fuzz_stack_json) echo stack ;; fuzz_implicit_json) echo implicit ;; fuzz_points) echo points ;;
  fuzz_mesh_stl | fuzz_mesh_stl_binary) echo stl ;; fuzz_mesh_off) echo off ;; fuzz_mesh_obj) echo obj ;;
  fuzz_mesh_ply) echo ply ;; fuzz_mesh_amf) echo amf ;; *) echo "fuzz.sh: unknown target $1" >&2; exit 2 ;; esac; }
max_len_of() { case $1 in
  fuzz_stack_json | fuzz_implicit_json) echo 16384 ;; fuzz_points) echo 4096 ;;
  fuzz_mesh_stl_binary) echo 20000 ;; *) echo 8192 ;; esac; }
# Runs per target in deterministic mode: about 30 s of a 2.1 GHz core each (mesh inputs run at 400-700/s).
runs_of() { case $1 in
  fuzz_stack_json | fuzz_implicit_json | fuzz_points) echo 100000 ;; *) echo 12000 ;; esac; }
dict_of() { case $1 in
  fuzz_stack_json) echo stack_json ;; fuzz_implicit_json) echo implicit_json ;; *) kind_of "$1" ;; esac; }

collect_seeds() {  # kind dir
  local kind=$1 dir=$2
  rm -rf "$dir"; mkdir -p "$dir"
  cp fuzz/seeds/"$kind"/* "$dir"/
  case $kind in
    stack) grep -rlZ --include='*.json' '"ffd-stack"' tests/data 2>/dev/null | xargs -0 -r cp --backup=numbered -t "$dir" || true ;;
    implicit) grep -rlZ --include='*.json' '"ffd-implicit"' tests/data 2>/dev/null | xargs -0 -r cp --backup=numbered -t "$dir" || true ;;
    points) find tests/data \( -name '*.xyz' -o -name '*.pts' -o -name '*points*.txt' \) -print0 | xargs -0 -r cp --backup=numbered -t "$dir" ;;
    *) find tests/data -iname "*.$kind" -print0 | xargs -0 -r cp --backup=numbered -t "$dir" ;;
  esac
}

# Symbolized stack traces without the unversioned `llvm` package.
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi
# The fuzz runs' own sanitizer options (not inherited: the suppressions are those of the fuzz build).
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:print_stacktrace=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=$root/fuzz/ubsan.supp
export LSAN_OPTIONS=suppressions=$root/fuzz/lsan.supp:print_suppressions=0
# One target: fuzz it, then write its summary line to $build/fuzz-logs/<target>.summary; returns 1 on a finding.
run_target() {
  local t=$1 kind seeds corpus artifacts before log rc runs cov cpu after found status
  kind=$(kind_of "$t")
  seeds=$build/fuzz-seeds/$t corpus=$build/fuzz-corpus/$t artifacts=$build/fuzz-artifacts/$t
  collect_seeds "$kind" "$seeds"
  mkdir -p "$corpus" "$artifacts"
  before=$(find "$artifacts" -type f | wc -l)
  log=$build/fuzz-logs/$t.log
  mkdir -p "$(dirname "$log")"
  echo "fuzz: $t for ${seconds}s (max_len $(max_len_of "$t"), $(find "$seeds" -type f | wc -l) seeds)" >&2
  set +e
  /usr/bin/time -f '%U %S' -o "$log.time" "$build/fuzz/$t" "$corpus" "$seeds" \
    -max_total_time="$seconds" -max_len="$(max_len_of "$t")" -rss_limit_mb="$rss_mb" -timeout="$timeout_s" \
    -dict="fuzz/dict/$(dict_of "$t").dict" -artifact_prefix="$artifacts/" \
    -print_final_stats=1 -detect_leaks=1 \
    ${FFD_FUZZ_DETERMINISTIC:+-seed=1 -runs=$(runs_of "$t")} >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  # time -o starts with "Command exited with non-zero status N" when the fuzzer failed: the figures are last.
  cpu=$(tail -n 1 "$log.time" | awk '{printf "%.0f", $1 + $2}' 2>/dev/null || echo "?")
  after=$(find "$artifacts" -type f | wc -l)
  found=$((after - before))
  status=ok
  if [ "$found" -gt 0 ] || [ "$rc" -ne 0 ]; then
    status="FOUND $found (exit $rc; see $log and $artifacts)"
  fi
  printf '%-22s runs %-9s cpu %5ss  %-20s %s\n' "$t" "${runs:-?}" "$cpu" "${cov:-cov: ?}" "$status" \
    >"$build/fuzz-logs/$t.summary"
  [ "$status" = ok ]
}

# FFD_FUZZ_PARALLEL targets at a time (default 1), each on one core.
lanes=${FFD_FUZZ_PARALLEL:-1}
failed=0
pids=()
for t in "${targets[@]}"; do
  run_target "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$lanes" ]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || failed=1; done
echo "fuzz summary (${seconds}s per target):"
for t in "${targets[@]}"; do printf '  %s' "$(cat "$build/fuzz-logs/$t.summary")"; echo; done
exit $failed
