# io part: stack. Appends its library to FFD_IO_PARTS.
# ffd_io_stack: stack files (lattice-format.md, JSON via nlohmann_json) and points files. include()d from
# io/CMakeLists.txt, so relative paths and FFD_IO_PARTS are that directory's.
add_library(ffd_io_stack STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src/stack_json.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/points_file.cpp
)
target_link_libraries(ffd_io_stack PUBLIC ffd_io_core ffd_kernel PRIVATE nlohmann_json::nlohmann_json)
list(APPEND FFD_IO_PARTS ffd_io_stack)
