add_library(ffd_io_implicit STATIC src/file.cpp)
target_include_directories(ffd_io_implicit PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_implicit PUBLIC ffd_io_core ffd_solids_implicit PRIVATE ffd_io_json)
