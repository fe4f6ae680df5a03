# The tricubic reference of the benchmarks (tricubic_reference.hpp), compiled per SIMD target like the kernel's
# evaluation core.
add_library(ffd_bench_reference STATIC ${CMAKE_CURRENT_LIST_DIR}/tricubic_reference.cpp)
target_include_directories(ffd_bench_reference PUBLIC ${CMAKE_CURRENT_LIST_DIR} PRIVATE ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(ffd_bench_reference PUBLIC ffd_kernel ffd_test_support benchmark::benchmark TBB::tbb
                      PRIVATE hwy::hwy)
target_compile_options(ffd_bench_reference PRIVATE -O3)
target_compile_definitions(ffd_bench_reference PRIVATE ${FFD_HWY_DEFINITIONS})
