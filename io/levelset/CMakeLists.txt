# The one io library that includes OpenVDB (its IO); header.cpp checks a file's structure before OpenVDB reads it.
add_library(ffd_io_levelset STATIC src/file.cpp src/header.cpp)
target_include_directories(ffd_io_levelset PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_levelset PUBLIC ffd_io_core ffd_solids_levelset PRIVATE OpenVDB::openvdb)
