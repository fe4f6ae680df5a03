add_library(ffd_io_core STATIC src/errors.cpp src/atomic_file.cpp src/paths.cpp src/text.cpp)
target_include_directories(ffd_io_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
