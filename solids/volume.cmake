# Implicit and OpenVDB solids. Appends its libraries to FFD_SOLIDS_PARTS.
# ffd_solids_implicit needs only the kernel; OpenVDB stays PRIVATE to ffd_solids_vdb (its public headers are
# OpenVDB-free, except vdb_grid.hpp which the few TUs that touch grids include and link OpenVDB themselves).
add_library(ffd_solids_implicit STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/implicit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/implicit_mass.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/implicit_handset.cpp
)
target_include_directories(ffd_solids_implicit PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(ffd_solids_implicit PUBLIC ffd_solids_core)
list(APPEND FFD_SOLIDS_PARTS ffd_solids_implicit)

add_library(ffd_solids_vdb STATIC
  ${CMAKE_CURRENT_LIST_DIR}/src/vdb_solid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/vdb_warp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/vdb_convert.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/render.cpp
)
target_include_directories(ffd_solids_vdb PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
target_link_libraries(ffd_solids_vdb PUBLIC ffd_solids_implicit ffd_solids_core PRIVATE OpenVDB::openvdb)
list(APPEND FFD_SOLIDS_PARTS ffd_solids_vdb)
