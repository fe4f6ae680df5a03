// Polygon soup repair and the solid checks of triangle meshes, with CGAL Polygon Mesh Processing
// (see ffd/solids/mesh/repair.hpp and check.hpp). One of the two CGAL translation units of ffd_solids_mesh.
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"
#include "triangulate.hpp"

#include <Eigen/Geometry>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Surface_mesh.h>
#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <unordered_map>

namespace ffd::solids {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Face = Mesh::Face_index;
using Polygon = std::vector<std::size_t>;

kernel::Vec3 to_vec(const Point& p) { return {p.x(), p.y(), p.z()}; }

std::string plural(std::size_t n, const std::string& word) {
  if (n == 1) return "1 " + word;
  if (word.size() >= 6 && word.compare(word.size() - 6, 6, "vertex") == 0)
    return std::to_string(n) + " " + word.substr(0, word.size() - 2) + "ices";
  return std::to_string(n) + " " + word + "s";
}

// Records what orient_polygon_soup did: reversed polygons, non-manifold edges and vertices.
struct OrientVisitor : PMP::Default_orientation_visitor {
  std::vector<unsigned char>* reversed = nullptr;
  std::size_t* non_manifold_edges = nullptr;
  std::size_t* non_manifold_vertices = nullptr;
  std::vector<std::size_t>* first_edge = nullptr;  // v1, v2 of the first non-manifold edge
  std::vector<std::size_t>* first_vertex = nullptr;
  void polygon_orientation_reversed(std::size_t i) { (*reversed)[i] ^= 1; }
  void non_manifold_edge(std::size_t a, std::size_t b, std::size_t) {
    if ((*non_manifold_edges)++ == 0) *first_edge = {a, b};
  }
  void non_manifold_vertex(std::size_t v, std::size_t) {
    if ((*non_manifold_vertices)++ == 0) *first_vertex = {v};
  }
};

// Coincident polygons (same vertex set): opposite pairs cancel (an internal wall between two touching parts),
// same-winding duplicates reduce to one. Returns the number of polygons removed.
std::size_t remove_duplicate_polygons(std::vector<Polygon>& polygons) {
  std::map<std::vector<std::size_t>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    std::vector<std::size_t> key = polygons[i];
    std::sort(key.begin(), key.end());
    groups[std::move(key)].push_back(i);
  }
  // Winding of polygon q relative to p (same vertex set): +1 same cyclic order, -1 reversed, 0 neither.
  auto relative = [&](const Polygon& p, const Polygon& q) {
    const std::size_t n = p.size();
    const auto it = std::find(q.begin(), q.end(), p[0]);
    const std::size_t off = static_cast<std::size_t>(it - q.begin());
    bool same = true, rev = true;
    for (std::size_t k = 0; k < n; ++k) {
      if (q[(off + k) % n] != p[k]) same = false;
      if (q[(off + n - k) % n] != p[k]) rev = false;
    }
    return same ? 1 : (rev ? -1 : 0);
  };
  std::vector<unsigned char> drop(polygons.size(), 0);
  std::size_t removed = 0;
  for (auto& [key, ids] : groups) {
    if (ids.size() < 2) continue;
    std::vector<std::size_t> plus, minus, other;
    for (std::size_t id : ids) {
      const int r = relative(polygons[ids[0]], polygons[id]);
      (r > 0 ? plus : (r < 0 ? minus : other)).push_back(id);
    }
    const std::size_t pairs = std::min(plus.size(), minus.size());
    std::vector<std::size_t> gone(plus.begin(), plus.begin() + pairs);
    gone.insert(gone.end(), minus.begin(), minus.begin() + pairs);
    // Keep one of the remaining same-winding copies.
    const std::vector<std::size_t>& rest = plus.size() > pairs ? plus : minus;
    for (std::size_t k = pairs + 1; k < rest.size(); ++k) gone.push_back(rest[k]);
    for (std::size_t id : gone) {
      drop[id] = 1;
      ++removed;
    }
  }
  if (removed) {
    std::size_t w = 0;
    for (std::size_t i = 0; i < polygons.size(); ++i)
      if (!drop[i]) {
        if (w != i) polygons[w] = std::move(polygons[i]);  // a self-move would empty the polygon
        ++w;
      }
    polygons.resize(w);
  }
  return removed;
}

TriangleMesh export_mesh(const Mesh& m) {
  TriangleMesh out;
  std::vector<std::uint32_t> index(m.number_of_vertices() + m.number_of_removed_vertices(), 0);
  out.vertices.reserve(m.number_of_vertices());
  for (auto v : m.vertices()) {
    index[v.idx()] = static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.push_back(to_vec(m.point(v)));
  }
  out.triangles.reserve(m.number_of_faces());
  for (auto f : m.faces()) {
    std::array<std::uint32_t, 3> t{};
    int c = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
      if (c < 3) t[c] = index[v.idx()];
      ++c;
    }
    out.triangles.push_back(t);
  }
  return out;
}

// Signed volume per connected component (sum of tetrahedra about a per-component reference point).
std::vector<double> component_volumes(const Mesh& m, const Mesh::Property_map<Face, std::size_t>& cc, std::size_t n) {
  std::vector<double> vol(n, 0.0);
  std::vector<int> have_ref(n, 0);
  std::vector<kernel::Vec3> ref(n, kernel::Vec3::Zero());
  for (auto f : m.faces()) {
    const std::size_t c = cc[f];
    kernel::Vec3 p[3];
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m))
      if (k < 3) p[k++] = to_vec(m.point(v));
    if (!have_ref[c]) {
      ref[c] = p[0];
      have_ref[c] = 1;
    }
    vol[c] += (p[0] - ref[c]).dot((p[1] - ref[c]).cross(p[2] - ref[c])) / 6.0;
  }
  return vol;
}

// `known_manifold`: the caller checked that the triangles form a consistently wound 2-manifold (skips CGAL's
// own, set-based, check).
Mesh to_cgal(const TriangleMesh& tm, bool known_manifold = false) {
  Mesh m;
  m.reserve(static_cast<Mesh::size_type>(tm.vertices.size()), static_cast<Mesh::size_type>(3 * tm.triangles.size() / 2),
            static_cast<Mesh::size_type>(tm.triangles.size()));
  std::vector<Point> points;
  points.reserve(tm.vertices.size());
  for (const auto& p : tm.vertices) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> tris;
  tris.reserve(tm.triangles.size());
  for (const auto& t : tm.triangles) tris.push_back({t[0], t[1], t[2]});
  if (!known_manifold && !PMP::is_polygon_soup_a_polygon_mesh(tris)) {
    // Not a valid face graph as is: let the orienter duplicate non-manifold vertices so CGAL can hold it.
    PMP::orient_polygon_soup(points, tris);
  }
  PMP::polygon_soup_to_polygon_mesh(points, tris, m);
  return m;
}

/// Intersecting pairs collected at most per test. CGAL's parallel test stores every pair before it returns them
/// (16 bytes each): an unbounded count made a 700-triangle part's warp use GBs once its refinement had gone
/// wrong. A million pairs (16 MB) says all there is to say; the count is then a lower bound.
constexpr unsigned kMaxCollectedPairs = 1'000'000;

// Intersecting face pairs and degenerate faces: counts, the first of each (face indices of `m`), and optionally
// a flag per face involved. CGAL reports a degenerate face f (collinear corners) as the pair (f, f), before any
// other pair; it is counted here as what it is, not as a triangle crossing itself.
struct Intersections {
  std::size_t count = 0;       ///< pairs of distinct faces
  std::size_t degenerate = 0;  ///< faces with collinear corners
  bool truncated = false;      ///< kMaxCollectedPairs reached: the counts are lower bounds
  std::size_t first_a = 0, first_b = 0, first_degenerate = 0;
};

Intersections find_self_intersections(const Mesh& m, std::vector<unsigned char>* flags = nullptr) {
  Intersections r;
  if (flags) flags->assign(m.number_of_faces() + m.number_of_removed_faces(), 0);
  std::size_t seen = 0;
  auto sink = boost::make_function_output_iterator([&](const std::pair<Face, Face>& p) {
    ++seen;
    if (flags) (*flags)[p.first.idx()] = (*flags)[p.second.idx()] = 1;
    if (p.first == p.second) {
      if (r.degenerate++ == 0) r.first_degenerate = p.first.idx();
      return;
    }
    if (r.count++ == 0) {
      r.first_a = std::min(p.first.idx(), p.second.idx());
      r.first_b = std::max(p.first.idx(), p.second.idx());
    }
  });
  PMP::self_intersections<CGAL::Parallel_if_available_tag>(faces(m), m, sink,
                                                             CGAL::parameters::maximum_number(kMaxCollectedPairs));
  r.truncated = seen >= kMaxCollectedPairs;
  return r;
}

kernel::Vec3 face_centroid(const Mesh& m, Face f) {
  kernel::Vec3 c = kernel::Vec3::Zero();
  int k = 0;
  for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) {
    c += to_vec(m.point(v));
    ++k;
  }
  return c / std::max(k, 1);
}

/// "3 intersecting triangle pairs; the first: triangles 4 and 9 near (x, y, z)", or for degenerate faces
/// "2 degenerate triangles (collinear corners); the first: triangle 7 near (x, y, z)".
std::string describe_intersections(const Mesh& m, const Intersections& r) {
  const std::string at_least = r.truncated ? "at least " : "";
  auto centroid_text = [&](std::size_t f) {
    return format_point(face_centroid(m, Face(static_cast<Mesh::size_type>(f))));
  };
  std::string out;
  if (r.degenerate > 0)
    out = at_least + plural(r.degenerate, "degenerate triangle") + " (collinear corners); the first: triangle " +
          std::to_string(r.first_degenerate) + " near " + centroid_text(r.first_degenerate);
  if (r.count > 0) {
    if (!out.empty()) out += "; and ";
    out += at_least + plural(r.count, "intersecting triangle pair") + "; the first: triangles " +
           std::to_string(r.first_a) + " and " + std::to_string(r.first_b) + " near " + centroid_text(r.first_a);
  }
  return out;
}

}  // namespace

std::string_view to_string(MeshRepairStatus s) {
  switch (s) {
    case MeshRepairStatus::Ok: return "ok";
    case MeshRepairStatus::Empty: return "empty";
    case MeshRepairStatus::BadIndex: return "bad_index";
    case MeshRepairStatus::NonFinite: return "non_finite";
    case MeshRepairStatus::NonManifold: return "non_manifold";
    case MeshRepairStatus::NotClosed: return "not_closed";
    case MeshRepairStatus::SelfIntersecting: return "self_intersecting";
    case MeshRepairStatus::Failed: return "failed";
  }
  return "failed";
}

MeshRepairResult repair_polygon_soup(PolygonSoup soup, const MeshRepairOptions& options) {
  MeshRepairResult result;
  MeshRepairReport& rep = result.report;
  rep.points_in = soup.points.size();
  rep.polygons_in = soup.polygons.size();
  auto fail = [&](MeshRepairStatus s, std::string what) {
    rep.status = s;
    rep.problem = std::move(what);
    return result;
  };
  if (soup.points.empty() || soup.polygons.empty())
    return fail(MeshRepairStatus::Empty, "no triangles (" + plural(soup.points.size(), "vertex") + ", " +
                                             plural(soup.polygons.size(), "face") + ")");
  for (std::size_t i = 0; i < soup.polygons.size(); ++i) {
    for (std::size_t v : soup.polygons[i]) {
      if (v >= soup.points.size())
        return fail(MeshRepairStatus::BadIndex, "face " + std::to_string(i) + " refers to vertex " + std::to_string(v) +
                                                    " but there are only " + plural(soup.points.size(), "vertex"));
    }
  }
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    if (!soup.points[i].allFinite())
      return fail(MeshRepairStatus::NonFinite, "vertex " + std::to_string(i) + " has a non-finite coordinate " +
                                                   format_point(soup.points[i]));
    if (soup.points[i].cwiseAbs().maxCoeff() > kMaxMeshCoordinate)
      return fail(MeshRepairStatus::NonFinite, "vertex " + std::to_string(i) + " at " + format_point(soup.points[i]) +
                                                   " is beyond the supported coordinate range of +-1e12 (wrong units?)");
  }

  std::vector<Point> points;
  points.reserve(soup.points.size());
  for (const auto& p : soup.points) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<Polygon> polygons = std::move(soup.polygons);
  soup.points.clear();

  rep.merged_vertices = PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  // Consecutive repeats, then polygons that are left with fewer than three vertices.
  PMP::internal::simplify_polygons_in_polygon_soup(points, polygons, K());
  PMP::internal::split_pinched_polygons_in_polygon_soup(points, polygons, K());
  rep.dropped_degenerate_faces += PMP::internal::remove_invalid_polygons_in_polygon_soup(points, polygons);
  rep.dropped_duplicate_faces = remove_duplicate_polygons(polygons);
  // Faces of more than three vertices become triangles here, in the soup, where a folded face can be
  // detected (CGAL's triangulate_faces on the halfedge mesh crashed on one; see mesh_triangulate.hpp).
  std::string triangulation_problem;
  rep.triangulated_polygons = detail::triangulate_soup_polygons(points, polygons, triangulation_problem);
  if (!triangulation_problem.empty()) return fail(MeshRepairStatus::Failed, triangulation_problem);
  if (rep.triangulated_polygons) rep.dropped_duplicate_faces += remove_duplicate_polygons(polygons);
  rep.removed_isolated_vertices = PMP::remove_isolated_points_in_polygon_soup(points, polygons);
  if (polygons.empty()) return fail(MeshRepairStatus::Empty, "no faces left after removing degenerate ones");

  // Consistent winding; the visitor reports non-manifold edges and vertices where the soup cannot be a surface.
  std::vector<unsigned char> reversed(polygons.size(), 0);
  std::vector<std::size_t> first_edge, first_vertex;
  OrientVisitor visitor;
  visitor.reversed = &reversed;
  visitor.non_manifold_edges = &rep.non_manifold_edges;
  visitor.non_manifold_vertices = &rep.non_manifold_vertices;
  visitor.first_edge = &first_edge;
  visitor.first_vertex = &first_vertex;
  const std::size_t points_before_orient = points.size();
  const bool oriented = PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(visitor));
  rep.reoriented_polygons = static_cast<std::size_t>(std::count(reversed.begin(), reversed.end(), 1));
  if (rep.non_manifold_edges > 0) {
    return fail(MeshRepairStatus::NonManifold,
                plural(rep.non_manifold_edges, "non-manifold edge") + " (shared by more than two faces); the first joins " +
                    format_point(to_vec(points[first_edge[0]])) + " and " + format_point(to_vec(points[first_edge[1]])));
  }
  if (!oriented || rep.non_manifold_vertices > 0) {
    std::string where = first_vertex.empty() ? std::string("unknown location")
                                             : format_point(to_vec(points[first_vertex[0]]));
    if (rep.non_manifold_vertices == 0) rep.non_manifold_vertices = points.size() - points_before_orient;
    return fail(MeshRepairStatus::NonManifold,
                plural(std::max<std::size_t>(rep.non_manifold_vertices, 1), "non-manifold vertex") +
                    " (surfaces touching at a point, or a non-orientable surface); the first at " + where);
  }

  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  polygons.clear();
  points.clear();

  // Zero-area triangles (collinear vertices): collapse them away; CGAL's self-intersection test would flag them.
  std::size_t degenerate = 0;
  for (auto f : mesh.faces()) degenerate += PMP::is_degenerate_triangle_face(f, mesh);
  // A soup of zero-area faces only has nothing left to repair into (and CGAL's removal crashes on it).
  if (degenerate == mesh.number_of_faces()) {
    rep.dropped_degenerate_faces += degenerate;
    return fail(MeshRepairStatus::Empty, "every face has zero area (" + plural(degenerate, "degenerate face") +
                                             "): the mesh encloses no volume");
  }
  if (degenerate) {
    const std::size_t before = mesh.number_of_faces();
    if (!PMP::remove_degenerate_faces(mesh))
      rep.warnings.push_back("could not remove every zero-area triangle");
    mesh.collect_garbage();
    rep.dropped_degenerate_faces += before - mesh.number_of_faces();
  }
  // A mesh with no faces left is trivially "closed", and CGAL's orient_to_bound_a_volume indexes its per-shell
  // arrays without checking for zero shells (found by fuzzing): refuse it here.
  if (mesh.number_of_faces() == 0) return fail(MeshRepairStatus::Empty, "no faces left after removing zero-area ones");

  if (!CGAL::is_closed(mesh)) {
    std::size_t border = 0;
    Mesh::Halfedge_index first;
    for (auto h : mesh.halfedges()) {
      if (mesh.is_border(h)) {
        if (border++ == 0) first = h;
      }
    }
    rep.boundary_edges = border;
    return fail(MeshRepairStatus::NotClosed,
                "not a closed surface: " + plural(border, "boundary edge") + "; the first joins " +
                    format_point(to_vec(mesh.point(mesh.source(first)))) + " and " +
                    format_point(to_vec(mesh.point(mesh.target(first)))));
  }

  const Intersections inter = find_self_intersections(mesh);
  rep.self_intersections = inter.count + inter.degenerate;
  if (rep.self_intersections > 0) {
    const std::string what = describe_intersections(mesh, inter);
    if (!options.allow_self_intersections) return fail(MeshRepairStatus::SelfIntersecting, "self-intersecting: " + what);
    rep.warnings.push_back("accepted a self-intersecting mesh: " + what);
  }

  auto cc = mesh.add_property_map<Face, std::size_t>("f:cc", 0).first;
  rep.shells = PMP::connected_components(mesh, cc);
  const std::vector<double> before = component_volumes(mesh, cc, rep.shells);
  if (rep.self_intersections == 0) {
    PMP::orient_to_bound_a_volume(mesh);
  } else {
    // Without a clean surface the nesting of shells is not defined: orient each shell by its own volume.
    for (std::size_t c = 0; c < rep.shells; ++c) {
      if (before[c] >= 0) continue;
      std::vector<Face> fs;
      for (auto f : mesh.faces())
        if (cc[f] == c) fs.push_back(f);
      PMP::reverse_face_orientations(fs, mesh);
    }
  }
  const std::vector<double> after = component_volumes(mesh, cc, rep.shells);
  for (std::size_t c = 0; c < rep.shells; ++c) rep.inverted_shells += (before[c] < 0) != (after[c] < 0);
  mesh.remove_property_map(cc);

  result.mesh = export_mesh(mesh);
  // Enclosed volume against the bounding box: a closed but flat surface (found by fuzzing: every vertex on one
  // plane, some a denormal away) has a volume of rounding noise, whose sign no orientation can be trusted with.
  kernel::Box3 box;
  for (const kernel::Vec3& v : result.mesh.vertices) box.extend(v);
  const double diagonal = box.diagonal();
  constexpr double kFlatVolume = 1e-12;  // of diagonal^3; a 1 mm plate 1 m across is 3.5e-4
  const double volume = signed_volume(result.mesh);
  if (!(volume > kFlatVolume * diagonal * diagonal * diagonal)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.3g for a bounding-box diagonal of %.3g", volume, diagonal);
    return fail(MeshRepairStatus::Failed,
                std::string("the surface encloses no volume (signed volume ") + buf + ": flat or degenerate)");
  }
  rep.status = MeshRepairStatus::Ok;
  return result;
}

MeshCheck check_mesh(const TriangleMesh& tm) { return check_mesh(tm, nullptr); }

MeshCheck check_mesh(const TriangleMesh& tm, std::vector<std::uint32_t>* intersecting) {
  MeshCheck c;
  if (intersecting) intersecting->clear();
  std::size_t non_manifold_edges = 0, inconsistent = 0;
  std::string problem;
  check_mesh_combinatorics(tm, c.boundary_edges, non_manifold_edges, c.non_manifold_vertices, inconsistent, problem);
  c.closed = c.boundary_edges == 0 && !tm.triangles.empty();
  c.manifold = non_manifold_edges == 0 && c.non_manifold_vertices == 0;
  c.volume = signed_volume(tm);
  if (tm.triangles.empty()) {
    c.first_problem = "no triangles";
    return c;
  }
  for (const auto& t : tm.triangles) {
    if (t[0] >= tm.vertices.size() || t[1] >= tm.vertices.size() || t[2] >= tm.vertices.size()) {
      c.first_problem = problem;
      return c;
    }
  }
  // Face i of the CGAL mesh is triangle i (the soup's polygons keep their order through the orienter).
  Mesh m = to_cgal(tm, c.manifold && inconsistent == 0);
  std::vector<unsigned char> flags;
  const Intersections inter = find_self_intersections(m, intersecting ? &flags : nullptr);
  if (intersecting)
    for (std::size_t f = 0; f < flags.size(); ++f)
      if (flags[f]) intersecting->push_back(static_cast<std::uint32_t>(f));
  c.self_intersections = inter.count;
  c.degenerate_triangles = inter.degenerate;
  c.intersections_truncated = inter.truncated;
  {
    auto map = m.add_property_map<Face, std::size_t>("f:cc", 0).first;
    c.shells = PMP::connected_components(m, map);
    m.remove_property_map(map);
  }
  const bool clean = inter.count == 0 && inter.degenerate == 0;
  if (c.closed && c.manifold && inconsistent == 0) c.outward = clean ? PMP::does_bound_a_volume(m) : c.volume > 0.0;
  if (!problem.empty()) {
    c.first_problem = problem;
  } else if (!clean) {
    c.first_problem = describe_intersections(m, inter);
  } else if (!c.outward) {
    c.first_problem = "the surface does not bound a volume with outward normals (signed volume " +
                      std::to_string(c.volume) + ")";
  }
  return c;
}

std::size_t count_slivers(const TriangleMesh& tm) {
  const double cap_cos = std::cos(kSliverCapDegrees * M_PI / 180.0);
  std::size_t n = 0;
  for (const auto& t : tm.triangles) {
    const kernel::Vec3 p[3] = {tm.vertices[t[0]], tm.vertices[t[1]], tm.vertices[t[2]]};
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    bool cap = false;
    for (int k = 0; k < 3; ++k) {
      const kernel::Vec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      const double la = a.norm();
      lo = std::min(lo, la);
      hi = std::max(hi, la);
      const double den = la * b.norm();
      cap = cap || (den > 0.0 && a.dot(b) / den < cap_cos);
    }
    n += cap || !(hi <= kSliverNeedleRatio * lo);
  }
  return n;
}

std::size_t remove_slivers(TriangleMesh& tm, double max_collapse_length) {
  Mesh m = to_cgal(tm);
  const std::size_t before = m.number_of_faces();
  PMP::experimental::remove_almost_degenerate_faces(m, std::cos(kSliverCapDegrees * M_PI / 180.0), kSliverNeedleRatio,
                                                    max_collapse_length);
  m.collect_garbage();
  tm = export_mesh(m);
  return before - std::min(before, static_cast<std::size_t>(m.number_of_faces()));
}

std::vector<std::uint32_t> self_intersecting_triangles(const TriangleMesh& tm) {
  std::vector<std::uint32_t> out;
  check_mesh(tm, &out);
  return out;
}

MeshRepairResult repair_triangle_soup(TriangleMesh triangles, const MeshRepairOptions& options) {
  PolygonSoup soup;
  soup.points = std::move(triangles.vertices);
  soup.polygons.reserve(triangles.triangles.size());
  for (const auto& t : triangles.triangles) soup.polygons.push_back({t[0], t[1], t[2]});
  triangles.triangles.clear();
  triangles.triangles.shrink_to_fit();
  return repair_polygon_soup(std::move(soup), options);
}

}  // namespace ffd::solids
