# Implicit/VDB-solid tests (ffd_add_test calls).
ffd_add_test(ffd_test_volume
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/implicit_solid_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/implicit_json_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/vdb_level_set_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/vdb_file_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/demo_handset_test.cpp
          ${CMAKE_CURRENT_LIST_DIR}/progress_test.cpp
  LIBS ffd_solids_implicit ffd_solids_vdb ffd_solids_mesh ffd_io_implicit ffd_io_vdb ffd_io_png ffd_io_mesh
       OpenVDB::openvdb nlohmann_json::nlohmann_json)
# The demo and convert cases run the ffd program.
add_dependencies(ffd_test_volume ffd)
