# Volume benchmarks: list(APPEND FFD_BENCH_SOLIDS_SOURCES volume_bench.cpp) etc.
