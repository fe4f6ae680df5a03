# Mesh-solid tests (ffd_add_test calls).
ffd_add_test(ffd_test_mesh
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/mesh_quadrature_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_read_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_mass_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_classify_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_warp_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_warp_local_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_edge_cases_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_cli_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_fuzz_regressions_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_triangulate_test.cpp
  LIBS ffd_io_mesh ffd_io_stack nlohmann_json::nlohmann_json
)
# The CLI tests run the built program.
add_dependencies(ffd_test_mesh ffd)
