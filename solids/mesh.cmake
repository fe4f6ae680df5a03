# Mesh solids (CGAL). Appends its library to FFD_SOLIDS_PARTS.
# CGAL (and its -frounding-math) is confined to the CGAL translation units (repair/checks, soup triangulation,
# AABB queries);
# the quadrature, mass properties and warp refinement are an object library without CGAL's flags.
add_library(ffd_solids_mesh_math OBJECT
  src/mesh_quadrature.cpp
  src/mesh_topology.cpp
  src/mesh_mass.cpp
  src/mesh_solid.cpp
  src/mesh_shapes.cpp
  src/mesh_grid.cpp
  src/mesh_warp.cpp
)
target_link_libraries(ffd_solids_mesh_math PUBLIC ffd_solids_core TBB::tbb)
# The integrand loops are written as fixed-width lane loops for the vectoriser.
set_source_files_properties(src/mesh_mass.cpp PROPERTIES COMPILE_OPTIONS "-O3")

include(CGAL_TBB_support)
add_library(ffd_solids_mesh STATIC
  src/mesh_cgal_repair.cpp
  src/mesh_cgal_triangulate.cpp
  src/mesh_cgal_query.cpp
  $<TARGET_OBJECTS:ffd_solids_mesh_math>
)
target_link_libraries(ffd_solids_mesh PUBLIC ffd_solids_core TBB::tbb PRIVATE CGAL::CGAL CGAL::TBB_support)
list(APPEND FFD_SOLIDS_PARTS ffd_solids_mesh)
