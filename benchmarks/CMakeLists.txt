# Google Benchmark binaries (build/bin/bench_*); each also has a smoke run in CTest. They link
# benchmark_main: sources must not define BENCHMARK_MAIN().
function(ffd_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/heap_policy.cpp)
  target_link_libraries(${name} PRIVATE benchmark::benchmark benchmark::benchmark_main ${B_LIBS})
  if(FFD_BUILD_TESTS)
    add_test(NAME ${name}:smoke COMMAND ${name} --benchmark_min_time=0.001)
    set_tests_properties(${name}:smoke PROPERTIES ENVIRONMENT "FFD_BENCH_SMOKE=1" TIMEOUT 300)
  endif()
endfunction()
include(${CMAKE_CURRENT_SOURCE_DIR}/kernel/bench.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/reference/reference.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/solids/bench.cmake)
