# Benchmarks of kernel (ffd_add_benchmark calls). bench_kernel compares the kernel with the naive reference
# FFD of tests/support; when the tests are not configured, that support library is built here.
ffd_add_benchmark(bench_kernel SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_kernel.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_certify.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_procedural.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_skin.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_edit.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_blend.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_shape_by_example.cpp
                  LIBS ffd_kernel ffd_test_support ffd_bench_reference TBB::tbb)
