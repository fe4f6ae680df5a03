# The ThreadSanitizer test binary (FFD_TSAN=ON; scripts/reliability.sh, docs/reliability.md): the test files of
# the multi-threaded paths, linked against only the libraries they need, so the instrumented build skips the
# io libraries and the other test files. Kernel: batch forward map, binding, Jacobians and inverse (lattice,
# inverse, simd, stack); solids: level-set conversion, warp and mass (vdb_level_set, progress) and mesh mass
# (mesh_mass, progress).
add_library(ffd_tsan_tbb SHARED ${CMAKE_CURRENT_LIST_DIR}/tbb_annotations.cpp)
target_link_libraries(ffd_tsan_tbb PRIVATE ${CMAKE_DL_LIBS})

# ffd_tsan_tbb first: it interposes libtbb's small-object allocator, so it must come before libtbb.
ffd_add_test(ffd_test_tsan
  SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/kernel/lattice_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/kernel/inverse_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/kernel/simd_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/kernel/stack_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/solids/vdb_level_set_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/solids/progress_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/solids/mesh_mass_test.cpp
  LIBS ffd_tsan_tbb ffd_solids_vdb ffd_solids_implicit ffd_solids_mesh OpenVDB::openvdb)
