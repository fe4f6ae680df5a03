# io part: volume. Appends its libraries to FFD_IO_PARTS.
# ffd_io_implicit: implicit-solid JSON (nlohmann_json). ffd_io_vdb: .vdb files (OpenVDB IO, the one io TU that
# includes OpenVDB). ffd_io_png: PNG pictures (libpng).
add_library(ffd_io_implicit STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit_json.cpp)
target_link_libraries(ffd_io_implicit PUBLIC ffd_io_core ffd_solids_implicit PRIVATE nlohmann_json::nlohmann_json)
list(APPEND FFD_IO_PARTS ffd_io_implicit)

add_library(ffd_io_vdb STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/vdb_file.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/vdb_header.cpp)
target_link_libraries(ffd_io_vdb PUBLIC ffd_io_core ffd_solids_vdb PRIVATE OpenVDB::openvdb)
list(APPEND FFD_IO_PARTS ffd_io_vdb)

add_library(ffd_io_png STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/png.cpp)
target_link_libraries(ffd_io_png PUBLIC ffd_io_core ffd_solids_vdb PRIVATE PNG::PNG)
list(APPEND FFD_IO_PARTS ffd_io_png)
