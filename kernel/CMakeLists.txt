# ffd_kernel: pure math (Eigen + TBB). It links neither CGAL nor OpenVDB and gets none of their include
# paths, so a stray include fails to build. No -frounding-math here.
add_library(ffd_kernel STATIC
  src/types.cpp
  src/bernstein.cpp
  src/lattice.cpp
  src/lattice_batch.cpp
  src/certificate.cpp
  src/boundary_embedding.cpp
  src/inverse.cpp
  src/stack.cpp
  src/bernstein/eval.cpp
)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_kernel PUBLIC Eigen3::Eigen TBB::tbb PRIVATE hwy::hwy)
# The evaluation core re-includes itself once per SIMD target (Highway's foreach_target): its path from src/.
target_include_directories(ffd_kernel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Targets the core is not compiled for: SSSE3 (processors with SSSE3 but not SSE4.1 are rare; they run the
# baseline) and SVE (Highway's scalable vectors cannot be held in the core's arrays; aarch64 runs NEON).
set(FFD_HWY_DEFINITIONS "HWY_DISABLED_TARGETS=(HWY_SSSE3|HWY_SVE|HWY_SVE2|HWY_SVE_256|HWY_SVE2_128${FFD_HWY_EXTRA_DISABLED})"
    CACHE INTERNAL "Highway target policy shared by the core and the benchmark reference")
set_source_files_properties(src/bernstein/eval.cpp PROPERTIES COMPILE_OPTIONS "-O3" COMPILE_DEFINITIONS "${FFD_HWY_DEFINITIONS}")
