# Mesh-solid tests (ffd_add_test calls).
ffd_add_test(ffd_test_mesh
  SOURCES
    ${CMAKE_CURRENT_LIST_DIR}/mesh_quadrature_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_read_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_mass_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_classify_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/mesh_warp_test.cpp
  LIBS ffd_io_mesh ffd_solids_mesh
)
