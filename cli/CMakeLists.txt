# The `ffd` program: argument parsing (CLI11) and calls into the libraries, nothing else.
#   main.cpp, common.*   dispatch, exit codes, shared option handling
#   commands/            one file per area; each registers its subcommands (common.hpp)
#   the reports themselves are the ffd_report library (report/), shared with the Python module
add_executable(ffd
  main.cpp
  common.cpp
  commands/stack.cpp
  commands/solid.cpp
  commands/warp.cpp
  commands/convert.cpp
  commands/demo.cpp
  commands/render.cpp
  commands/edit.cpp
)
target_include_directories(ffd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffd PRIVATE ffd_report ffd_io ffd_solids ffd_demo CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(ffd PRIVATE FFD_VERSION="${PROJECT_VERSION}")
