add_library(ffd_io_json STATIC src/positioned.cpp)
target_include_directories(ffd_io_json PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ffd_io_json PUBLIC ffd_io_core nlohmann_json::nlohmann_json)
