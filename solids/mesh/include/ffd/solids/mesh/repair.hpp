// Turning a polygon soup (what a mesh file holds) into a closed, oriented, 2-manifold triangle mesh, or saying
// why it cannot be one and where (docs/design.md §4, §6). The steps follow CGAL Polygon Mesh Processing:
// merge bit-identical points (STL and OFF exporters repeat every vertex), drop polygons that collapse to fewer
// than three distinct vertices, cancel pairs of coincident opposite polygons (an internal wall) and keep one of
// same-winding duplicates, orient the soup consistently (orient_polygon_soup), build a CGAL::Surface_mesh,
// triangulate polygons with more than three vertices (OFF keeps quads), remove zero-area triangles, then
// check closedness and self-intersections and orient every shell so the mesh bounds a volume
// (orient_to_bound_a_volume: outer shells outward, cavities inward). Several closed components are one solid
// with several shells.
//
// The CGAL types stay inside the library's translation unit; this header only sees plain arrays.
#pragma once

#include "ffd/solids/core/solid.hpp"  // format_point
#include "ffd/solids/core/triangle_mesh.hpp"
#include "ffd/solids/mesh/check.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ffd::solids {

/// Points (world units) and polygons (indices into points, any winding, three or more vertices each).
struct PolygonSoup {
  std::vector<kernel::Vec3> points;
  std::vector<std::vector<std::size_t>> polygons;
};

/// Largest |coordinate| a mesh may have, model units. Volumes grow as the cube and inertia as the fifth power
/// of the coordinates, and the divergence-theorem sums cancel terms of that size: beyond 1e12 a part of
/// millimetre size no longer has a meaningful volume in double precision (a fuzzed file at 1e21 came out at
/// -3e27). Far beyond any CAD model (the tested range is 1e-6 to 1e6).
inline constexpr double kMaxMeshCoordinate = 1e12;

struct MeshRepairOptions {
  /// Accept a self-intersecting mesh (with a warning) instead of refusing it. Shells are then oriented by the
  /// sign of their own volume, which cannot recognise cavities.
  bool allow_self_intersections = false;
};

enum class MeshRepairStatus {
  Ok,
  Empty,             ///< no points or no polygons
  BadIndex,          ///< a polygon refers to a point that does not exist, or has fewer than 3 vertices
  NonFinite,         ///< a coordinate is NaN, infinite or beyond kMaxMeshCoordinate
  NonManifold,       ///< an edge shared by more than two polygons, or a vertex where shells touch
  NotClosed,         ///< boundary edges remain
  SelfIntersecting,  ///< triangles intersect (and allow_self_intersections is off)
  Failed             ///< a CGAL step failed (triangulation of a polygon, orientation)
};
/// "ok", "empty", "bad_index", "non_finite", "non_manifold", "not_closed", "self_intersecting", "failed".
std::string_view to_string(MeshRepairStatus s);

/// What the repair did and found. Counts refer to the soup as given (points and polygons in input order).
struct MeshRepairReport {
  MeshRepairStatus status = MeshRepairStatus::Failed;
  std::size_t points_in = 0;
  std::size_t polygons_in = 0;
  std::size_t merged_vertices = 0;            ///< points removed as bit-identical duplicates
  std::size_t dropped_degenerate_faces = 0;   ///< polygons with < 3 distinct vertices, and zero-area triangles
  std::size_t dropped_duplicate_faces = 0;    ///< coincident polygons removed
  std::size_t removed_isolated_vertices = 0;  ///< points no polygon uses
  std::size_t triangulated_polygons = 0;      ///< polygons with more than three vertices split into triangles
  std::size_t reoriented_polygons = 0;        ///< polygons whose winding was reversed to agree with their neighbours
  std::size_t inverted_shells = 0;            ///< shells turned around so the mesh bounds a volume
  std::size_t boundary_edges = 0;
  std::size_t non_manifold_edges = 0;
  std::size_t non_manifold_vertices = 0;
  std::size_t self_intersections = 0;  ///< intersecting triangle pairs
  std::size_t shells = 0;              ///< connected components of the result
  /// For a failure: what and where, e.g. "12 boundary edges; the first joins (1, 2, 3) and (4, 5, 6)".
  std::string problem;
  /// Non-fatal findings (accepted self-intersections, dropped faces) for people.
  std::vector<std::string> warnings;
};

struct MeshRepairResult {
  TriangleMesh mesh;  ///< valid when report.status == Ok: closed, 2-manifold, bounding a volume
  MeshRepairReport report;
  bool ok() const { return report.status == MeshRepairStatus::Ok; }
};

/// Repairs and checks a soup (see the file comment). Never throws for bad geometry: the status and `problem`
/// say what is wrong; throws std::bad_alloc only.
MeshRepairResult repair_polygon_soup(PolygonSoup soup, const MeshRepairOptions& options = {});
/// The same for triangles that are not yet a solid (an extracted iso-surface, whose cells' points can coincide in
/// float and leave degenerate quads): merged, dropped, flipped and checked like a file's soup.
MeshRepairResult repair_triangle_soup(TriangleMesh triangles, const MeshRepairOptions& options = {});

/// The combinatorial checks of check_mesh() that need no CGAL: boundary edges (one triangle), non-manifold
/// edges (more than two), non-manifold vertices (incident triangles forming more than one fan), edges whose two
/// triangles wind the same way. Counts through the references; `first_problem` describes the first one found
/// ("" when none). check_mesh() adds self-intersections and orientation with CGAL.
void check_mesh_combinatorics(const TriangleMesh& mesh, std::size_t& boundary_edges, std::size_t& non_manifold_edges,
                              std::size_t& non_manifold_vertices, std::size_t& inconsistent_edges,
                              std::string& first_problem);

/// Indices of the triangles that intersect another one (sorted, unique), by CGAL's self-intersection test;
/// degenerate triangles count as intersecting (check_mesh(mesh, &list) gives the same list with the checks).
std::vector<std::uint32_t> self_intersecting_triangles(const TriangleMesh& mesh);

/// Slivers: needles (longest / shortest edge above kSliverNeedleRatio) and caps (an angle above
/// kSliverCapDegrees). Flat, they are harmless; under a curved map their piecewise-linear images cross their
/// neighbours (two needles 1e-9 apart bend by far more than that), and refining them only makes more needles.
inline constexpr double kSliverNeedleRatio = 1e3;
inline constexpr double kSliverCapDegrees = 179.0;
/// Number of triangles of `mesh` that are needles or caps in the sense above (no CGAL; a cheap pre-scan).
std::size_t count_slivers(const TriangleMesh& mesh);
/// Removes slivers with CGAL's PMP::experimental::remove_almost_degenerate_faces: collapses needle edges no
/// longer than `max_collapse_length` (so no vertex moves farther than that) and flips cap edges. Returns how
/// many triangles the mesh lost; the mesh stays closed and 2-manifold (CGAL collapses only edges that satisfy
/// the link condition). Slivers that cannot be removed within the bound stay.
std::size_t remove_slivers(TriangleMesh& mesh, double max_collapse_length);

}  // namespace ffd::solids
