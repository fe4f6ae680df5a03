# FFD kernel: solid-modeling free-form deformation (Sederberg & Parry 1986) with certified validity,
# exact mass properties and point classification through the inverse map.
cmake_minimum_required(VERSION 3.20)
project(ffd VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Off by default: the default build runs on any x86-64 and the evaluation core picks its SIMD target at run time
# (kernel/src/bernstein/eval.cpp, docs/simd.md). FFD_NATIVE compiles everything else for this machine as well.
option(FFD_NATIVE "Tune for this machine (-march=native, 512-bit vectors); the binaries then need its CPU" OFF)
option(FFD_BUILD_TESTS "Build the Catch2 tests" ON)
option(FFD_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(FFD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FFD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; instruments every library with ASan+UBSan)" OFF)
option(FFD_TSAN "Build with ThreadSanitizer (docs/reliability.md); excludes FFD_SANITIZE and FFD_FUZZ" OFF)
if(FFD_TSAN AND (FFD_SANITIZE OR FFD_FUZZ))
  message(FATAL_ERROR "FFD_TSAN cannot be combined with FFD_SANITIZE or FFD_FUZZ: ThreadSanitizer and AddressSanitizer "
                      "exclude each other; use separate build directories (scripts/reliability.sh)")
endif()
if(FFD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "FFD_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: no fuzz targets")
  set(FFD_FUZZ OFF)
endif()

# Every TU gets the same ISA flags: Eigen's fixed-size types must agree across translation units. The evaluation
# core's per-target code uses no Eigen (it is compiled per function, with Highway's target attributes), so the
# default build keeps one baseline for every Eigen type.
if(FFD_NATIVE)
  add_compile_options(-march=native -mprefer-vector-width=512)
  # GCC 12's SLP vectoriser miscompiles Eigen 2-vector code with AVX-512VL: (a.normalized() +
  # b.normalized()).normalized() of two Vector2d came out unnormalised and wrong at -O2 -march=native
  # (correct at -O1, with -mno-avx512vl, without SLP, and with clang). Found because the overlapping-bar test
  # lattice differed between the Release and the sanitizer builds. Our hot loops use explicit vector types
  # and the loop vectoriser, not SLP.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-tree-slp-vectorize)
  endif()
endif()
if(FFD_SANITIZE)
  # -fno-sanitize-recover: undefined behaviour aborts the test instead of printing and carrying on.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(FFD_FUZZ)
  # Coverage instrumentation and sanitizers in every library; libFuzzer's main is linked into fuzz/ only.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(FFD_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  # Debian's libtbb is not instrumented: TBB's headers then announce their task handoffs through ITT, and the
  # TSan test binary's tests/tsan/tbb_annotations.cpp turns those into happens-before edges (docs/reliability.md).
  add_compile_definitions(TBB_USE_PROFILING_TOOLS=2)
endif()
# The instrumented builds compile the evaluation core for AVX2 and the scalar baseline only (kernel/CMakeLists.txt):
# each SIMD target is another instrumented copy of the core, the slowest TU to build; the Release tests check
# every target.
if(FFD_SANITIZE OR FFD_FUZZ OR FFD_TSAN)
  set(FFD_HWY_EXTRA_DISABLED "|HWY_AVX3|HWY_AVX3_DL|HWY_SSE4")
  # Line tables only (after RelWithDebInfo's -g, so they win): sanitizer reports still name file and line, and
  # the evaluation core compiles about a third faster (CI builds three instrumented trees).
  add_compile_options($<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  # -O1 (after RelWithDebInfo's -O2, so it wins), the sanitizers' usual level: the instrumented trees compile about a
  # third faster, which CI needs (three of them in 45 minutes); files that ask for -O3 (the mass loops) keep it, but
  # the evaluation core does not in GCC's trees (kernel/CMakeLists.txt).
  add_compile_options(-O1)
  # Tests that bound a case's time (a Release property) scale the bound in these builds.
  add_compile_definitions(FFD_INSTRUMENTED_BUILD=1)
endif()
# -Wno-maybe-uninitialized: GCC 12 false positives inside avx512fintrin.h when Eigen is built with AVX-512.
add_compile_options(-Wall -Wextra -Wno-unused-parameter $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

# OpenVDB ships only a Find module on Debian; it flips BUILD_SHARED_LIBS, so every add_library below
# says STATIC or SHARED explicitly.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
set(CGAL_DATA_DIR "${CMAKE_SOURCE_DIR}/tests/data")

# CTest before CGAL: CGAL's config declares option(BUILD_TESTING ... OFF), which would otherwise be cached
# first and silently disable every test.
if(FFD_BUILD_TESTS)
  set(BUILD_TESTING ON CACHE BOOL "Build the tests (driven by FFD_BUILD_TESTS)" FORCE)
  include(CTest)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL 5.5 REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(PNG REQUIRED)
# expat (libexpat1-dev): the AMF reader's XML parser (io/mesh/src/read_amf.cpp).
find_package(EXPAT REQUIRED)
# Highway (libhwy-dev 1.0.3): the evaluation core's SIMD code for every target, chosen at run time.
find_package(hwy 1.0 REQUIRED)

add_subdirectory(kernel)
add_subdirectory(solids)
add_subdirectory(io)
add_subdirectory(demo)
add_subdirectory(report)
add_subdirectory(cli)
# The Python module, when pybind11 is installed (python/CMakeLists.txt).
add_subdirectory(python)

if(FFD_BUILD_TESTS OR FFD_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)
endif()
if(FFD_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  add_subdirectory(tests)
endif()
if(FFD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(FFD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# cmake --install: the program, the libraries, their headers and the CMake package find_package(ffd) (docs/install.md).
include(cmake/install.cmake)
