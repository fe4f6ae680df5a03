// Triangulation of the polygons of a polygon soup (faces of more than three vertices), in soup form, before
// a halfedge mesh exists. Internal to ffd_solids_mesh (included by its CGAL translation units only).
//
// Why not CGAL's triangulate_faces on the built Surface_mesh: its CDT path assumes the face, projected on
// its plane, is a simple polygon; a folded or self-overlapping face left halfedges unset and it wrote through
// them (a SEGV found by fuzz_mesh_obj). Here each polygon is checked first: a simple polygon (in the
// projection along the dominant axis of its Newell normal; dropping a coordinate is exact) is triangulated
// by a 2D constrained Delaunay triangulation, a quadrilateral by the better of its two diagonals (the rule
// CGAL uses), anything else by CGAL's 3D hole filling (triangulate_hole_polyline), whose output is index
// triples and cannot corrupt a mesh. Every triangle keeps the polygon's winding.
#pragma once

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstddef>
#include <string>
#include <vector>

namespace ffd::solids::detail {

using SoupKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// Faces above this many vertices that are not simple polygons are refused (3D hole filling is cubic).
constexpr std::size_t kMaxFoldedPolygonVertices = 1000;

/// Replaces every polygon of more than three vertices by triangles (same winding). Returns the number of
/// polygons triangulated. On a polygon that cannot be triangulated, sets `problem` (what and where) and
/// returns; `polygons` is then unspecified.
std::size_t triangulate_soup_polygons(const std::vector<SoupKernel::Point_3>& points,
                                      std::vector<std::vector<std::size_t>>& polygons, std::string& problem);

}  // namespace ffd::solids::detail
