# Tests of solids, per area.
include(${CMAKE_CURRENT_LIST_DIR}/mesh.cmake)
include(${CMAKE_CURRENT_LIST_DIR}/volume.cmake)
