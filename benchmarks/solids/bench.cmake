# bench_solids: mesh (mass, classification, warp) and volume (level-set and implicit) benchmarks in one binary.
ffd_add_benchmark(bench_solids
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/mesh_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/volume_bench.cpp
  LIBS ffd_solids ffd_test_support ffd_bench_reference)
