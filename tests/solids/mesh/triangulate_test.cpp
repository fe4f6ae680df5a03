// Faces of more than three vertices are triangulated in the soup (solids/mesh/src/triangulate.hpp): checked
// against closed-form prism volumes for non-convex, star-shaped and collinear-vertex caps (a fan from the first
// vertex would overlap itself on all of them), with the winding kept; a face folded over itself must not crash.
#include "ffd/solids/mesh/repair.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using ffd::kernel::Vec3;
using ffd::solids::PolygonSoup;
using ffd::solids::repair_polygon_soup;
using ffd::solids::signed_volume;

namespace {

struct P2 {
  double x, y;
};

double shoelace(const std::vector<P2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const P2& u = p[i];
    const P2& v = p[(i + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

/// A prism of height h over the counter-clockwise polygon `cap`: two n-gon caps, n quadrilateral sides.
PolygonSoup prism(const std::vector<P2>& cap, double h) {
  PolygonSoup s;
  const std::size_t n = cap.size();
  for (const P2& p : cap) s.points.emplace_back(p.x, p.y, 0.0);
  for (const P2& p : cap) s.points.emplace_back(p.x, p.y, h);
  std::vector<std::size_t> bottom, top;
  for (std::size_t i = 0; i < n; ++i) {
    bottom.push_back(n - 1 - i);  // clockwise seen from above: outward is down
    top.push_back(n + i);
  }
  s.polygons.push_back(bottom);
  s.polygons.push_back(top);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    s.polygons.push_back({i, j, n + j, n + i});
  }
  return s;
}

std::vector<P2> rotate_start(std::vector<P2> p, std::size_t k) {
  std::vector<P2> out;
  for (std::size_t i = 0; i < p.size(); ++i) out.push_back(p[(i + k) % p.size()]);
  return out;
}

void check_prism(const std::vector<P2>& cap, double h) {
  const auto r = repair_polygon_soup(prism(cap, h));
  INFO(r.report.problem);
  REQUIRE(r.ok());
  const double expected = shoelace(cap) * h;
  CHECK(std::abs(signed_volume(r.mesh) - expected) <= 1e-12 * expected);
  // n-2 triangles per cap, two per side: nothing overlaps, nothing is missing.
  const std::size_t n = cap.size();
  CHECK(r.mesh.triangles.size() == 2 * (n - 2) + 2 * n);
  CHECK(r.report.triangulated_polygons == n + 2);
  CHECK(r.report.reoriented_polygons == 0);
  // Every cap triangle faces out (a fan over a non-convex cap has some facing in, cancelling area outside it).
  for (const auto& t : r.mesh.triangles) {
    const Vec3& a = r.mesh.vertices[t[0]];
    const Vec3& b = r.mesh.vertices[t[1]];
    const Vec3& c = r.mesh.vertices[t[2]];
    const double nz = (b - a).cross(c - a).z();
    if (a.z() == h && b.z() == h && c.z() == h) CHECK(nz > 0);
    if (a.z() == 0 && b.z() == 0 && c.z() == 0) CHECK(nz < 0);
  }
}

}  // namespace

TEST_CASE("mesh_triangulate: non-convex caps give the exact prism volume", "[solids][mesh_repair][triangulate]") {
  // An L, started at its reflex corner (1, 1): a fan from there covers area outside the L.
  const std::vector<P2> L{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  for (std::size_t k = 0; k < L.size(); ++k) check_prism(rotate_start(L, k), 0.75);

  std::vector<P2> star;
  for (int i = 0; i < 10; ++i) {
    const double a = M_PI / 2 + i * M_PI / 5;
    const double r = i % 2 ? 0.4 : 2.0;
    star.push_back({r * std::cos(a), r * std::sin(a)});
  }
  for (std::size_t k = 0; k < 2; ++k) check_prism(rotate_start(star, k), 1.5);

  // A comb with collinear runs of vertices along its base (as OpenSCAD writes T-junctions into faces).
  std::vector<P2> comb{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}};
  for (int t = 5; t >= 0; --t) {
    comb.push_back({double(t), t % 2 ? 3.0 : 1.0});
  }
  check_prism(comb, 2.0);
}

TEST_CASE("mesh_triangulate: a 360-gon cylinder cap and a tiny offset model", "[solids][mesh_repair][triangulate]") {
  std::vector<P2> circle;
  for (int i = 0; i < 360; ++i) circle.push_back({std::cos(i * M_PI / 180), std::sin(i * M_PI / 180)});
  check_prism(circle, 3.0);
  // Far from the origin and small (1e6 times its size away): the projection drops a coordinate, it does not
  // round any, so the triangulation is the one of the same shape at the origin.
  const Vec3 offset(1e3, -3e2, 7e2);
  const double size = 1e-3;
  std::vector<P2> far;
  for (const P2& p : std::vector<P2>{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}) far.push_back({size * p.x, size * p.y});
  PolygonSoup s = prism(far, size);
  for (Vec3& p : s.points) p += offset;
  auto r = repair_polygon_soup(s);
  INFO(r.report.problem);
  REQUIRE(r.ok());
  CHECK(r.mesh.triangles.size() == 2 * 4 + 2 * 6);
  for (Vec3& p : r.mesh.vertices) p -= offset;  // the volume sum about the origin needs the shape near it
  const double expected = 3.0 * size * size * size;
  CHECK(std::abs(signed_volume(r.mesh) - expected) <= 1e-9 * expected);
}

TEST_CASE("mesh_triangulate: a face folded over itself is triangulated in 3D or refused, never a crash",
          "[solids][mesh_repair][triangulate][fuzz]") {
  // A bow-tie hexagon (its flattened outline crosses itself) closing a prism-like box: the hole filling gives
  // some triangulation; what the solid checks then say is fine, a crash is not.
  PolygonSoup s = prism({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 1.0);
  std::swap(s.polygons[1][1], s.polygons[1][4]);
  const auto r = repair_polygon_soup(s);
  CHECK((r.ok() || !r.report.problem.empty()));
  // A face whose vertices all lie on a line has no normal: refused with where it is, or dropped as degenerate.
  PolygonSoup line;
  for (int i = 0; i < 6; ++i) line.points.emplace_back(i, 2 * i, 3 * i);
  line.polygons.push_back({0, 1, 2, 3, 4, 5});
  const auto q = repair_polygon_soup(line);
  CHECK_FALSE(q.ok());
  CHECK_FALSE(q.report.problem.empty());
}

TEST_CASE("mesh_repair: duplicate faces are dropped without disturbing the faces before them",
          "[solids][mesh_repair][fuzz]") {
  // Found by fuzz_mesh_off and fuzz_mesh_obj (UBSan: null reference in the duplicate removal): compacting the
  // polygon list moved each kept polygon onto itself until the first dropped one, and a self-move empties a
  // std::vector, so every face before the first duplicate vanished.
  const std::vector<P2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const bool triangles : {false, true}) {
    PolygonSoup s = prism(square, 1.0);
    if (triangles) {  // the same cube as twelve triangles
      std::vector<std::vector<std::size_t>> tris;
      for (const auto& q : s.polygons) {
        tris.push_back({q[0], q[1], q[2]});
        tris.push_back({q[0], q[2], q[3]});
      }
      s.polygons = tris;
    }
    const std::size_t faces = s.polygons.size();
    s.polygons.push_back(s.polygons[faces - 1]);  // a same-winding copy of the last face
    s.polygons.push_back(s.polygons[2]);          // and of a face in the middle
    const auto r = repair_polygon_soup(s);
    INFO(r.report.problem);
    REQUIRE(r.ok());
    CHECK(r.report.dropped_duplicate_faces == 2);
    CHECK(std::abs(signed_volume(r.mesh) - 1.0) <= 1e-15);
    CHECK(r.mesh.triangles.size() == 12);
  }
}
