# The ThreadSanitizer test binary (FFD_TSAN=ON; scripts/reliability.sh, docs/reliability.md): the test files of
# the multi-threaded paths, linked against only the libraries they need, so the instrumented build skips the
# io libraries and the other test files. Kernel: batch forward map, binding, Jacobians and inverse (lattice,
# inverse, simd, stack, the Stage defaults); solids: level-set conversion, warp and mass (solids/levelset: level_set, progress) and mesh mass
# (mesh_mass, progress), and the mesh volume gradient of the lattice edits (edit).
add_library(ffd_tsan_tbb SHARED ${CMAKE_CURRENT_LIST_DIR}/tbb_annotations.cpp)
target_link_libraries(ffd_tsan_tbb PRIVATE ${CMAKE_DL_LIBS})

# ffd_tsan_tbb first: it interposes libtbb's small-object allocator, so it must come before libtbb.
ffd_add_test(ffd_test_tsan
  SOURCES kernel/lattice_test.cpp kernel/inverse_test.cpp kernel/simd_test.cpp kernel/stack_test.cpp
          kernel/stage_test.cpp solids/levelset/level_set_test.cpp solids/levelset/progress_test.cpp
          solids/mesh/mass_test.cpp solids/mesh/edit_test.cpp
  LIBS ffd_tsan_tbb ffd_solids_levelset ffd_solids_implicit ffd_solids_mesh OpenVDB::openvdb)
