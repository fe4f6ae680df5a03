# Command sources per area (one line per file).
list(APPEND FFD_CLI_SOURCES cmd_kernel.cpp)
list(APPEND FFD_CLI_SOURCES cmd_mesh.cpp)
list(APPEND FFD_CLI_SOURCES cmd_volume.cpp)
