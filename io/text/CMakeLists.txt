add_library(ffd_io_text STATIC src/points.cpp)
target_include_directories(ffd_io_text PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_text PUBLIC ffd_io_core ffd_kernel)
