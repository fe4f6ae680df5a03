# The `ffd` program: argument parsing (CLI11) and calls into the libraries, nothing else.
# Each command file registers its subcommands (command_registry.hpp); the lists below are per area.
set(FFD_CLI_SOURCES main.cpp common.cpp)
include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
add_executable(ffd ${FFD_CLI_SOURCES})
target_link_libraries(ffd PRIVATE ffd_io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(ffd PRIVATE FFD_VERSION="${PROJECT_VERSION}")
