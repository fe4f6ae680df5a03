// The solid checks on a triangle mesh (CGAL Polygon Mesh Processing, in the mesh library's CGAL translation
// units): closed, 2-manifold, outward, free of self-intersections and degenerate triangles.
#pragma once

#include "ffd/solids/core/triangle_mesh.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ffd::solids {

/// Result of the solid checks on a triangle mesh (CGAL Polygon Mesh Processing).
struct MeshCheck {
  bool closed = false;
  bool manifold = false;
  bool outward = false;
  std::size_t boundary_edges = 0;
  std::size_t non_manifold_vertices = 0;
  std::size_t self_intersections = 0;  ///< number of intersecting pairs of distinct faces
  /// Faces whose corners are collinear (zero area; CGAL's test reports each as a pair (f, f)).
  std::size_t degenerate_triangles = 0;
  /// The test stopped collecting pairs at its memory bound: the two counts above are lower bounds.
  bool intersections_truncated = false;
  std::size_t shells = 0;              ///< connected components
  double volume = 0.0;                 ///< signed volume (positive when outward)
  /// First problem found, for messages ("boundary edge between vertices 3 and 7 at (x, y, z)"); empty when ok.
  std::string first_problem;
  bool ok() const { return closed && manifold && outward && self_intersections == 0 && degenerate_triangles == 0; }
};

/// Runs the checks above .
MeshCheck check_mesh(const TriangleMesh& mesh);
/// The same, also listing (sorted) the triangles that intersect another one or are degenerate, from the same
/// test (indices of `mesh`).
MeshCheck check_mesh(const TriangleMesh& mesh, std::vector<std::uint32_t>* intersecting);

}  // namespace ffd::solids
