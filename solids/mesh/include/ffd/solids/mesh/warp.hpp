// Warping a mesh solid through a deformation stack (docs/design.md §4): vertices are mapped forward and the mesh is
// refined adaptively so the piecewise-linear result stays within a chordal tolerance of the true curved image —
// large flat CAD triangles bend instead of staying flat. An edge is split at its source midpoint when the image
// of that midpoint is farther than the tolerance from the chord's midpoint; a triangle whose image of the
// centroid is farther than the tolerance from its flat image, or whose flat image faces away from the mapped
// normal, has its longest edge split. Splits are longest-edge bisections in the source (a triangle with a
// split edge always has its longest edge split, and 1, 2 or 3 split edges make 2, 3 or 4 triangles), so the
// result stays closed and 2-manifold and no triangle degenerates however often it is refined
// (docs/warp-refinement.md).
//
// The map must be certified valid (every stage's certificate Valid) and every global stage's box must contain
// the solid (check_solid_fits); otherwise nothing is produced and the status says why. The output is checked
// with CGAL Polygon Mesh Processing (closed, 2-manifold, outward, no self-intersections, no degenerate
// triangles); triangles that intersect are refined further (the piecewise-linear image of a valid map converges
// to an embedded surface) before the result is reported. The work is bounded by max_triangles and max_seconds.
#pragma once

#include "ffd/solids/core/validity.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <functional>
#include <string>
#include <string_view>

namespace ffd::solids {

/// What a refinement round did, for progress displays.
struct WarpRoundInfo {
  int round = 0;                 ///< rounds so far (chordal and intersection rounds together)
  std::size_t triangles = 0;     ///< triangles after the round
  std::size_t split_edges = 0;   ///< edges split by the round
  /// Intersecting pairs plus degenerate triangles left at the last solid check (0 before the first check).
  std::size_t pairs_left = 0;
  bool checked = false;          ///< this call follows a solid check (pairs_left is fresh)
};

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
  /// splits anything, so memory stays bounded (about 350 bytes per output triangle with the checks). The
  /// default is sized to a typical CAD part at the default tolerance (a few thousand to a few ten thousand
  /// triangles) with room to spare, and keeps the largest allowed run near 200 MB and a few seconds.
  std::size_t max_triangles = 500'000;
  /// Stop (status TimeLimit) once this many seconds have passed, checked between refinement rounds and
  /// before each solid check; <= 0: no limit.
  double max_seconds = 0.0;
  /// Round the output vertices to float32 before the checks (what a binary STL stores), so the checks see
  /// the mesh that is written.
  bool float32_vertices = false;
  /// Run CGAL's self-intersection test on the output (the expensive check; on by default).
  bool check_self_intersections = true;
  /// Compute the exact deformed volume (the mass-properties path) for the report.
  bool compute_exact_volume = true;
  ProgressFn progress;
  /// Called (from the calling thread) after each refinement round and each solid check; return false to cancel
  /// (warp_mesh then throws Cancelled). May be empty.
  std::function<bool(const WarpRoundInfo&)> on_round;
};

enum class WarpStatus {
  Ok,
  InvalidMap,           ///< a stage is not certified valid (fold, not injective or undecided)
  SolidOutsideLattice,  ///< the solid crosses the box of a global stage
  SelfIntersecting,     ///< the output still self-intersects after the extra refinement
  TooManyTriangles,     ///< refinement would exceed max_triangles
  TimeLimit             ///< max_seconds passed before the warp was done
};
/// "ok", "invalid_map", "solid_outside_lattice", "self_intersecting", "too_many_triangles", "time_limit".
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
  std::size_t degenerate_triangles = 0;  ///< output triangles with collinear corners
  double volume_exact = 0.0;           ///< volume of the true deformed solid (mesh_mass_properties)
  double volume_exact_error = 0.0;     ///< its relative error estimate
  double volume_mesh = 0.0;            ///< signed volume of the output mesh
  double max_chordal_error = 0.0;      ///< largest measured deviation (edge midpoints, centroids), world units
  double tolerance = 0.0;              ///< the chordal tolerance used, world units
  int rounds = 0;                      ///< refinement rounds
  int intersection_rounds = 0;         ///< extra rounds spent on self-intersections
  double seconds = 0.0;                ///< wall time of the warp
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
