# ffd_test_support: naive references (the paper's literal triple sum), random and bent lattices, and sample
# meshes with known volumes and moments. Shared by the tests and the benchmarks; never linked into the program.
add_library(ffd_test_support STATIC
  reference_ffd.cpp
  reference_cardinal.cpp
  random_lattice.cpp
  bent_lattices.cpp
  mesh_shapes.cpp
  reference_skin.cpp
)
target_include_directories(ffd_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(ffd_test_support PUBLIC ffd_kernel ffd_solids_core)
