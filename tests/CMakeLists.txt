# Catch2 v2: one main TU compiled once, linked into every test binary.
add_library(ffd_catch_main OBJECT main.cpp)
target_link_libraries(ffd_catch_main PUBLIC Catch2::Catch2)

add_library(ffd_test_support STATIC support/reference_ffd.cpp support/random_lattice.cpp support/bent_lattices.cpp)
target_include_directories(ffd_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffd_test_support PUBLIC ffd_kernel)

# Helper: ffd_add_test(name SOURCES... LIBS ...)
function(ffd_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:ffd_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ffd_test_support ${T_LIBS})
  target_compile_definitions(${name} PRIVATE FFD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             FFD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # The instrumented builds compile fewer SIMD targets (CMakeLists.txt): simd_test.cpp checks the list accordingly.
  if(FFD_HWY_EXTRA_DISABLED)
    target_compile_definitions(${name} PRIVATE FFD_SIMD_FEWER_TARGETS)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endfunction()

# A ThreadSanitizer build has one test binary of its own: the multi-threaded paths only (tests/tsan/tests.cmake).
if(FFD_TSAN)
  include(${CMAKE_CURRENT_SOURCE_DIR}/tsan/tests.cmake)
  return()
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/kernel/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/io/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/solids/tests.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/cli/tests.cmake)
