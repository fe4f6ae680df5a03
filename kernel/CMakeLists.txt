# ffd_kernel: pure math (Eigen + TBB + Highway). It links neither CGAL nor OpenVDB and gets none of their include
# paths, so a stray include fails to build. No -frounding-math here.
#   include/ffd/kernel/   the stage interface, the stack, the generic Newton inverse, progress, the Bernstein basis
#                         and evaluation core, the axial frame and trim profile of the procedural stages
#   src/                  their code; src/bernstein/eval.cpp is the one evaluation core (docs/simd.md)
#   stages/<type>/        one folder per stage type, compiled into this library (stages/bernstein: the lattice;
#                         twist, taper, bend, stretch: the procedural stages; blend: lattice blend shapes;
#                         skin: two blended bones; shape_by_example: example lattices blended by cardinal bases)
add_library(ffd_kernel STATIC
  src/types.cpp
  src/stage.cpp
  src/stack.cpp
  src/newton.cpp
  src/quadrature.cpp
  src/axial.cpp
  src/bernstein/basis.cpp
  src/bernstein/eval.cpp
)
target_include_directories(ffd_kernel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_kernel PUBLIC Eigen3::Eigen TBB::tbb PRIVATE hwy::hwy)
# The evaluation core re-includes itself once per SIMD target (Highway's foreach_target): its path from src/.
target_include_directories(ffd_kernel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Targets the core is not compiled for: SSSE3 (processors with SSSE3 but not SSE4.1 are rare; they run the
# baseline) and SVE (Highway's scalable vectors cannot be held in the core's arrays; aarch64 runs NEON).
set(FFD_HWY_DEFINITIONS "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128${FFD_HWY_EXTRA_DISABLED})"
    CACHE INTERNAL "Highway target policy shared by the core and the benchmark reference")
# -O3 for the core, but not in GCC's instrumented trees (FFD_SANITIZE, FFD_TSAN), which compile it at their -O1:
# instrumented at -O3 it was by far the slowest translation unit of those builds (GCC ASan+UBSan, two SIMD targets:
# 467 CPU s against 156 at -O1, a typical kernel unit 12), alone at the end of ffd_kernel while everything waited for the
# library (docs/reliability.md "CI time"). Clang's fuzz tree keeps -O3: there -O1 is the slower one (234 CPU s at -O3,
# more than 378 at -O1). The Release build and its tests keep -O3.
if((FFD_SANITIZE OR FFD_FUZZ OR FFD_TSAN) AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(ffd_eval_options "")
else()
  set(ffd_eval_options "-O3")
endif()
set_source_files_properties(src/bernstein/eval.cpp PROPERTIES COMPILE_OPTIONS "${ffd_eval_options}"
                                                          COMPILE_DEFINITIONS "${FFD_HWY_DEFINITIONS}")

# Stage types: each folder adds its sources and public headers to ffd_kernel (a new type is one more line).
add_subdirectory(stages/bernstein)
add_subdirectory(stages/twist)
add_subdirectory(stages/taper)
add_subdirectory(stages/bend)
add_subdirectory(stages/stretch)
add_subdirectory(stages/blend)
add_subdirectory(stages/skin)
add_subdirectory(stages/shape_by_example)
