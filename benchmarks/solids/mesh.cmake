# Mesh benchmarks: list(APPEND FFD_BENCH_SOLIDS_SOURCES mesh_bench.cpp) etc.
list(APPEND FFD_BENCH_SOLIDS_SOURCES mesh_bench.cpp)
list(APPEND FFD_BENCH_SOLIDS_LIBS ffd_solids_mesh ffd_test_support ffd_bench_reference)
