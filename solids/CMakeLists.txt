# ffd_solids: implicit, VDB and mesh solids; warping, classification, mass properties.
# Split into libraries per solid kind so that CGAL (compile-heavy, -frounding-math) and OpenVDB stay in
# their own translation units; `ffd_solids` is the umbrella everything downstream links.
add_library(ffd_solids_core STATIC
  src/solid.cpp
)
target_include_directories(ffd_solids_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffd_solids_core PUBLIC ffd_kernel)

include(${CMAKE_CURRENT_SOURCE_DIR}/mesh.cmake)      # ffd_solids_mesh (CGAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/volume.cmake)    # ffd_solids_implicit, ffd_solids_vdb (OpenVDB)

add_library(ffd_solids INTERFACE)
target_link_libraries(ffd_solids INTERFACE ffd_solids_core ${FFD_SOLIDS_PARTS})
