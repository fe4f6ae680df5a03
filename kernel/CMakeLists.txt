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
)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_kernel PUBLIC Eigen3::Eigen TBB::tbb)
# The batch kernels are written as fixed-width lane loops for the vectoriser.
set_source_files_properties(src/lattice_batch.cpp src/inverse.cpp PROPERTIES COMPILE_OPTIONS "-O3")
