// Triangulation of soup polygons (see mesh_triangulate.hpp). A CGAL translation unit of ffd_solids_mesh.
#include "triangulate.hpp"

#include "ffd/solids/mesh/repair.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>

namespace ffd::solids::detail {
namespace {

using K = SoupKernel;
using Point = K::Point_3;
using Point2 = K::Point_2;
using Polygon = std::vector<std::size_t>;
using Triangle = std::array<std::size_t, 3>;  // local indices into the polygon

std::string format(const Point& p) { return format_point(kernel::Vec3(p.x(), p.y(), p.z())); }

/// The quadrilateral's diagonal as CGAL's triangulate_faces chooses it: the one whose two triangles' normals
/// have the larger dot product (favours planar, well-shaped halves; a fold gives a negative product).
std::vector<Triangle> split_quad(const std::array<Point, 4>& p) {
  const auto p1p3 = CGAL::cross_product(p[2] - p[1], p[3] - p[2]) * CGAL::cross_product(p[0] - p[3], p[1] - p[0]);
  const auto p0p2 = CGAL::cross_product(p[1] - p[0], p[1] - p[2]) * CGAL::cross_product(p[3] - p[2], p[3] - p[0]);
  if (p0p2 > p1p3) return {{0, 1, 2}, {0, 2, 3}};
  return {{1, 2, 3}, {0, 1, 3}};
}

/// The polygon projected along the dominant axis of its Newell normal (exact: a coordinate is dropped).
/// Returns false when the normal is zero (no projected area anywhere).
bool project(const std::vector<Point>& p, std::vector<Point2>& q) {
  double n[3] = {0, 0, 0};
  const std::size_t k = p.size();
  for (std::size_t i = 0; i < k; ++i) {
    const Point& a = p[i];
    const Point& b = p[(i + 1) % k];
    n[0] += (a.y() - b.y()) * (a.z() + b.z());
    n[1] += (a.z() - b.z()) * (a.x() + b.x());
    n[2] += (a.x() - b.x()) * (a.y() + b.y());
  }
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(n[i]) > std::abs(n[axis])) axis = i;
  if (!(std::abs(n[axis]) > 0.0) || !std::isfinite(n[axis])) return false;
  q.clear();
  q.reserve(k);
  for (const Point& a : p) {
    // Cyclic order (y,z), (z,x), (x,y) keeps the winding for a positive normal component.
    if (axis == 0) q.emplace_back(a.y(), a.z());
    if (axis == 1) q.emplace_back(a.z(), a.x());
    if (axis == 2) q.emplace_back(a.x(), a.y());
  }
  return true;
}

/// Whether the closed 2D polyline is a simple polygon: distinct vertices, no two edges meeting except
/// consecutive ones at their shared vertex, and no edge folding back onto its predecessor. Exact predicates;
/// edges are swept in order of their lowest x, so the cost is near n log n for ordinary faces.
bool is_simple(const std::vector<Point2>& q) {
  const std::size_t n = q.size();
  std::vector<Point2> sorted = q;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Point2& a = q[(i + n - 1) % n];
    const Point2& b = q[i];
    const Point2& c = q[(i + 1) % n];
    // Collinear consecutive edges are fine when they continue; they overlap when c lies back towards a.
    if (CGAL::orientation(a, b, c) == CGAL::COLLINEAR && (a - b) * (c - b) > 0) return false;
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto lo_x = [&](std::size_t e) { return std::min(q[e].x(), q[(e + 1) % n].x()); };
  auto hi_x = [&](std::size_t e) { return std::max(q[e].x(), q[(e + 1) % n].x()); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return lo_x(a) < lo_x(b); });
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t e = order[s];
    const K::Segment_2 se(q[e], q[(e + 1) % n]);
    for (std::size_t t = s + 1; t < n && lo_x(order[t]) <= hi_x(e); ++t) {
      const std::size_t f = order[t];
      if (f == (e + 1) % n || e == (f + 1) % n) continue;  // consecutive: checked above
      if (CGAL::do_intersect(se, K::Segment_2(q[f], q[(f + 1) % n]))) return false;
    }
  }
  return true;
}

/// Constrained Delaunay triangulation of a simple polygon; false if it does not give n - 2 triangles.
bool triangulate_simple(const std::vector<Point2>& q, std::vector<Triangle>& out) {
  struct FaceInfo {
    bool outside = false;
  };
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, K>;
  using Fbi = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
  using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbi>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
  const std::size_t n = q.size();
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = cdt.insert(q[i]);
    v[i]->info() = i;
  }
  if (cdt.number_of_vertices() != n || cdt.dimension() != 2) return false;
  for (std::size_t i = 0; i < n; ++i) cdt.insert_constraint(v[i], v[(i + 1) % n]);
  if (cdt.number_of_vertices() != n) return false;  // a constraint crossed another (not simple after all)
  // Outside: reachable from the infinite face without crossing a polygon edge.
  std::queue<Cdt::Face_handle> todo;
  todo.push(cdt.infinite_face());
  cdt.infinite_face()->info().outside = true;
  while (!todo.empty()) {
    const Cdt::Face_handle fh = todo.front();
    todo.pop();
    for (int i = 0; i < 3; ++i) {
      const Cdt::Face_handle nb = fh->neighbor(i);
      if (nb->info().outside || cdt.is_constrained(Cdt::Edge(fh, i))) continue;
      nb->info().outside = true;
      todo.push(nb);
    }
  }
  out.clear();
  for (auto fit = cdt.finite_faces_begin(); fit != cdt.finite_faces_end(); ++fit) {
    if (fit->info().outside) continue;
    out.push_back({fit->vertex(0)->info(), fit->vertex(1)->info(), fit->vertex(2)->info()});
  }
  return out.size() == n - 2;
}

/// CGAL's hole filling of the 3D polyline (any polygon; the result may fold, which the solid checks report).
bool triangulate_folded(const std::vector<Point>& p, std::vector<Triangle>& out) {
  std::vector<CGAL::Triple<int, int, int>> patch;
  CGAL::Polygon_mesh_processing::triangulate_hole_polyline(p, std::back_inserter(patch));
  out.clear();
  for (const auto& t : patch) {
    if (t.first < 0 || t.second < 0 || t.third < 0) return false;
    out.push_back({static_cast<std::size_t>(t.first), static_cast<std::size_t>(t.second),
                   static_cast<std::size_t>(t.third)});
  }
  return out.size() == p.size() - 2;
}

}  // namespace

std::size_t triangulate_soup_polygons(const std::vector<Point>& points, std::vector<Polygon>& polygons,
                                      std::string& problem) {
  std::vector<Polygon> out;
  out.reserve(polygons.size());
  std::size_t triangulated = 0;
  std::vector<Point> corners;
  std::vector<Point2> flat;
  std::vector<Triangle> triangles;
  for (Polygon& poly : polygons) {
    const std::size_t n = poly.size();
    if (n <= 3) {
      out.push_back(std::move(poly));
      continue;
    }
    ++triangulated;
    corners.clear();
    for (std::size_t i : poly) corners.push_back(points[i]);
    bool ok = false;
    if (n == 4) {
      triangles = split_quad({corners[0], corners[1], corners[2], corners[3]});
      ok = true;
    } else if (project(corners, flat) && is_simple(flat)) {
      try {
        ok = triangulate_simple(flat, triangles);
      } catch (const std::exception&) {  // CGAL precondition on a degenerate configuration
        ok = false;
      }
    }
    if (!ok && n > 4) {
      if (n > kMaxFoldedPolygonVertices) {
        problem = "a face of " + std::to_string(n) + " vertices starting at " + format(corners[0]) +
                  " folds over itself when flattened, and faces above " + std::to_string(kMaxFoldedPolygonVertices) +
                  " vertices are only triangulated when they do not (split it into simpler faces)";
        return triangulated;
      }
      ok = triangulate_folded(corners, triangles);
    }
    if (!ok) {
      problem = "could not triangulate a face of " + std::to_string(n) + " vertices starting at " + format(corners[0]);
      return triangulated;
    }
    // A triangle of a triangulated disk listed in increasing boundary order runs the polygon's way round.
    for (Triangle t : triangles) {
      std::sort(t.begin(), t.end());
      out.push_back({poly[t[0]], poly[t[1]], poly[t[2]]});
    }
  }
  polygons = std::move(out);
  return triangulated;
}

}  // namespace ffd::solids::detail
