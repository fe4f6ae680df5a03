# ffd_io: files, one library per kind. Every reader says what is wrong and where (file, line, element, field);
# every writer is atomic (core/atomic_file.hpp). `ffd_io` is the umbrella.
#   core/      ffd_io_core      typed file errors, atomic writes
#   json/      ffd_io_json      JSON with the position of every value, file slurping (the JSON formats share it)
#   stack/     ffd_io_stack     stack files (docs/stack-format.md; nlohmann_json)
#   text/      ffd_io_text      points files
#   implicit/  ffd_io_implicit  implicit-solid descriptions (docs/implicit-format.md)
#   levelset/  ffd_io_levelset  .vdb files (OpenVDB IO)
#   mesh/      ffd_io_mesh      STL, OFF, OBJ, PLY, 3MF in (CGAL soups, then the repair), STL/OFF/OBJ/PLY out
#   solid/     ffd_io_solid     load_solid: any solid file, by its extension
foreach(part core json stack text implicit levelset mesh solid)
  add_subdirectory(${part})
endforeach()

add_library(ffd_io INTERFACE)
target_link_libraries(ffd_io INTERFACE ffd_io_core ffd_io_json ffd_io_stack ffd_io_text ffd_io_implicit ffd_io_levelset
                                       ffd_io_mesh ffd_io_solid)
