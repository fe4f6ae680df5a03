# Mesh benchmarks: list(APPEND FFD_BENCH_SOLIDS_SOURCES mesh_bench.cpp) etc.
