# Volume benchmarks: list(APPEND FFD_BENCH_SOLIDS_SOURCES volume_bench.cpp) etc.
list(APPEND FFD_BENCH_SOLIDS_SOURCES volume_bench.cpp)
list(APPEND FFD_BENCH_SOLIDS_LIBS ffd_solids_vdb ffd_solids_implicit ffd_test_support)
