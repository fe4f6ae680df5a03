# ffd_solids_core: the Solid concept and the plain triangle mesh exchanged between libraries (no CGAL, no OpenVDB).
add_library(ffd_solids_core STATIC src/solid.cpp src/triangle_mesh.cpp src/validity.cpp)
target_include_directories(ffd_solids_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_solids_core PUBLIC ffd_kernel)
