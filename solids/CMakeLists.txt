# ffd_solids: the solids behind one concept (core/), one library per kind so that CGAL (compile-heavy,
# -frounding-math) and OpenVDB stay in their own translation units. `ffd_solids` is the umbrella.
#   core/      ffd_solids_core      Solid, TriangleMesh, deformed classification and mass through a stack
#   mesh/      ffd_solids_mesh      closed triangle meshes (CGAL): repair, checks, queries, exact mass, warp
#   implicit/  ffd_solids_implicit  analytic CSG solids and their adaptive mass
#   levelset/  ffd_solids_levelset  OpenVDB narrow-band level sets: solid, warp, conversions
add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(implicit)
add_subdirectory(levelset)

add_library(ffd_solids INTERFACE)
target_link_libraries(ffd_solids INTERFACE ffd_solids_core ffd_solids_mesh ffd_solids_implicit ffd_solids_levelset)
