# The shape_by_example stage (Sloan, Rose & Cohen 2001): example lattices placed in an abstract parameter space,
# blended by cardinal radial bases; the stage is the lattice at its `at`, and adds the certificate over a box of
# parameters.
target_sources(ffd_kernel PRIVATE
  src/cardinal_bases.cpp
  src/shape_by_example.cpp
)
target_include_directories(ffd_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
