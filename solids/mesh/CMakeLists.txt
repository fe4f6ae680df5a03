# ffd_solids_mesh: closed triangle-mesh solids. CGAL (and its -frounding-math) is confined to src/cgal/ (repair
# and checks, soup triangulation, AABB queries); the quadrature, mass properties and warp refinement are an
# object library without CGAL's flags.
add_library(ffd_solids_mesh_math OBJECT
  src/quadrature.cpp
  src/topology.cpp
  src/mass/mass.cpp
  src/mass/exact.cpp
  src/mass/adaptive.cpp
  src/mass/local_polynomial.cpp
  src/mass/majorant.cpp
  src/mass/clip.cpp
  src/mass/gradient.cpp
  src/solid.cpp
  src/grid.cpp
  src/warp.cpp
)
target_include_directories(ffd_solids_mesh_math PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ffd_solids_mesh_math PUBLIC ffd_solids_core TBB::tbb)
# The mass properties (src/mass/, one concern per file): the integrand loops are written as fixed-width lane loops for
# the vectoriser, and the batch and integrand loops stay in one translation unit (exact.cpp) so they inline.
set_source_files_properties(src/mass/mass.cpp src/mass/exact.cpp src/mass/adaptive.cpp src/mass/local_polynomial.cpp
                            src/mass/majorant.cpp src/mass/clip.cpp src/mass/gradient.cpp PROPERTIES COMPILE_OPTIONS "-O3")

include(CGAL_TBB_support)
add_library(ffd_solids_mesh STATIC
  src/cgal/repair.cpp
  src/cgal/triangulate.cpp
  src/cgal/query.cpp
  $<TARGET_OBJECTS:ffd_solids_mesh_math>
)
target_include_directories(ffd_solids_mesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ffd_solids_mesh PUBLIC ffd_solids_core TBB::tbb PRIVATE CGAL::CGAL CGAL::TBB_support)
