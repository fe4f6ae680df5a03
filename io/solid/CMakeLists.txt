# load_solid: the dispatcher over every kind of solid file.
add_library(ffd_io_solid STATIC src/file.cpp)
target_include_directories(ffd_io_solid PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_solid PUBLIC ffd_io_core ffd_solids_core
                                   PRIVATE ffd_io_mesh ffd_io_levelset ffd_io_implicit ffd_solids)
