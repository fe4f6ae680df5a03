// Warping a mesh solid through a deformation stack (DESIGN.md §4): vertices are mapped forward and the mesh is
// refined adaptively so the piecewise-linear result stays within a chordal tolerance of the true curved image —
// large flat CAD triangles bend instead of staying flat. An edge is split at its source midpoint when the image
// of that midpoint is farther than the tolerance from the chord's midpoint; a triangle whose image of the
// centroid is farther than the tolerance from its flat image has its longest edge split. Splits are conforming
// (a triangle with 1, 2 or 3 split edges becomes 2, 3 or 4 triangles), so the result stays closed and 2-manifold.
//
// The map must be certified valid (every stage's certificate Valid) and every global stage's box must contain
// the solid (check_solid_fits); otherwise nothing is produced and the status says why. The output is checked
// with CGAL Polygon Mesh Processing (closed, 2-manifold, outward, no self-intersections); triangles that
// intersect are refined further (the piecewise-linear image of a valid map converges to an embedded surface)
// before the result is reported.
#pragma once

#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh_solid.hpp"
#include "ffd/solids/triangle_mesh.hpp"

#include <string>
#include <string_view>

namespace ffd::solids {

struct WarpOptions {
  /// Chordal tolerance in world units of the deformed space; <= 0: kDefaultRelativeTolerance times the
  /// diagonal of the deformed vertices' bounding box.
  double tolerance = 0.0;
  static constexpr double kDefaultRelativeTolerance = 1e-3;
  /// Refinement rounds at most (each splits the edges that still deviate).
  int max_rounds = 40;
  /// Extra rounds that refine self-intersecting triangles before giving up.
  int max_intersection_rounds = 6;
  /// Stop (status TooManyTriangles) rather than produce more triangles than this: checked before each round
  /// splits anything, so memory stays bounded (about 350 bytes per output triangle with the checks: 10M ~ 3.5 GB).
  std::size_t max_triangles = 10'000'000;
  /// Round the output vertices to float32 before the checks (what a binary STL stores), so the checks see
  /// the mesh that is written.
  bool float32_vertices = false;
  /// Run CGAL's self-intersection test on the output (the expensive check; on by default).
  bool check_self_intersections = true;
  /// Compute the exact deformed volume (the mass-properties path) for the report.
  bool compute_exact_volume = true;
  ProgressFn progress;
};

enum class WarpStatus {
  Ok,
  InvalidMap,           ///< a stage is not certified valid (fold, not injective or undecided)
  SolidOutsideLattice,  ///< the solid crosses the box of a global stage
  SelfIntersecting,     ///< the output still self-intersects after the extra refinement
  TooManyTriangles      ///< refinement would exceed max_triangles
};
/// "ok", "invalid_map", "solid_outside_lattice", "self_intersecting", "too_many_triangles".
std::string_view to_string(WarpStatus s);

struct WarpReport {
  WarpStatus status = WarpStatus::Ok;
  /// For a failure: what and where ("stage 0 (mouthpiece): fold at (1, 2, 3), det J = -0.2").
  std::string message;
  kernel::Verdict verdict = kernel::Verdict::Undecided;  ///< combined certificate verdict
  std::size_t triangles_in = 0;
  std::size_t triangles_out = 0;
  /// Input triangles removed as slivers before the warp (needles collapsed, caps flipped; see remove_slivers).
  std::size_t slivers_removed = 0;
  std::size_t vertices_out = 0;
  bool closed = false;
  bool manifold = false;
  bool outward = false;
  std::size_t self_intersections = 0;  ///< intersecting triangle pairs of the output
  double volume_exact = 0.0;           ///< volume of the true deformed solid (mesh_mass_properties)
  double volume_exact_error = 0.0;     ///< its relative error estimate
  double volume_mesh = 0.0;            ///< signed volume of the output mesh
  double max_chordal_error = 0.0;      ///< largest measured deviation (edge midpoints, centroids), world units
  double tolerance = 0.0;              ///< the chordal tolerance used, world units
  int rounds = 0;                      ///< refinement rounds
  int intersection_rounds = 0;         ///< extra rounds spent on self-intersections
  bool ok() const { return status == WarpStatus::Ok; }
};

struct WarpResult {
  TriangleMesh mesh;  ///< empty unless report.ok() (or SelfIntersecting: the last attempt, for inspection)
  WarpReport report;
};

/// Warps the solid's mesh through the stack (see the file comment). Throws kernel::InvalidArgument for bad
/// options (negative max_rounds), Cancelled when options.progress returns false.
WarpResult warp_mesh(const MeshSolid& solid, const kernel::DeformationStack& stack, const WarpOptions& options = {});

}  // namespace ffd::solids
