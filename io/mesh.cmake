# io part: mesh. Appends its library to FFD_IO_PARTS.
# mesh_read.cpp is the one CGAL translation unit (CGAL's polygon-soup readers); the writers need no CGAL.
add_library(ffd_io_mesh STATIC
  src/mesh_read.cpp
  src/mesh_syntax.cpp
  src/mesh_write.cpp
)
target_link_libraries(ffd_io_mesh PUBLIC ffd_io_core ffd_solids_mesh PRIVATE CGAL::CGAL)
list(APPEND FFD_IO_PARTS ffd_io_mesh)
