# Benchmarks of kernel (ffd_add_benchmark calls). bench_kernel compares the kernel with the naive reference
# FFD of tests/support; when the tests are not configured, that support library is built here.
if(NOT TARGET ffd_test_support)
  add_library(ffd_test_support STATIC ${PROJECT_SOURCE_DIR}/tests/support/reference_ffd.cpp
                                      ${PROJECT_SOURCE_DIR}/tests/support/random_lattice.cpp
                                      ${PROJECT_SOURCE_DIR}/tests/support/bent_lattices.cpp)
  target_include_directories(ffd_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(ffd_test_support PUBLIC ffd_kernel)
endif()
ffd_add_benchmark(bench_kernel SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_kernel.cpp
                                        ${CMAKE_CURRENT_LIST_DIR}/bench_certify.cpp
                  LIBS ffd_kernel ffd_test_support ffd_bench_reference TBB::tbb)
