# Tests of io (ffd_add_test calls).
ffd_add_test(ffd_test_io
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/io/stack_json_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/io/points_file_test.cpp
  LIBS ffd_io_stack nlohmann_json::nlohmann_json)

# End-to-end tests of the ffd program (tests/cli): they run build/bin/ffd, so it must be built first.
ffd_add_test(ffd_test_cli
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cli/ffd_cli_test.cpp
  LIBS ffd_io_stack nlohmann_json::nlohmann_json)
add_dependencies(ffd_test_cli ffd)
