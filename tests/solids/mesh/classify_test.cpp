// Point classification of mesh solids: against a brute-force ray-parity reference on the undeformed mesh,
// the boundary band, and through the inverse map: points x of known class in the source (away from the band)
// must classify as that class at F(x) (docs/design.md §4).
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>

using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::solids::MeshSolid;
using ffd::solids::PointClass;
using ffd::solids::TriangleMesh;
using ffd::solids::inside_by_ray_parity;

namespace {

// Distance from p to the triangle mesh (brute force), for choosing points away from the band.
double distance_to_mesh(const TriangleMesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    // Closest point on triangle (Ericson, Real-Time Collision Detection 5.1.5).
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    Vec3 q;
    if (d1 <= 0 && d2 <= 0) {
      q = a;
    } else {
      const Vec3 bp = p - b;
      const double d3 = ab.dot(bp), d4 = ac.dot(bp);
      const Vec3 cp = p - c;
      const double d5 = ab.dot(cp), d6 = ac.dot(cp);
      const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
      if (d3 >= 0 && d4 <= d3) q = b;
      else if (vc <= 0 && d1 >= 0 && d3 <= 0) q = a + d1 / (d1 - d3) * ab;
      else if (d6 >= 0 && d5 <= d6) q = c;
      else if (vb <= 0 && d2 >= 0 && d6 <= 0) q = a + d2 / (d2 - d6) * ac;
      else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) q = b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
      else {
        const double den = 1.0 / (va + vb + vc);
        q = a + ab * (vb * den) + ac * (vc * den);
      }
    }
    best = std::min(best, (p - q).norm());
  }
  return best;
}

DeformationStack one_stage(const ffd::kernel::BernsteinLattice& l) {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(l));
  return s;
}

// Source points are at least this far (world units) from the surface, so their class is not in doubt after a
// map whose Jacobian is moderate (the band in the deformed space is much thinner).
constexpr double kMargin = 0.02;

}  // namespace

TEST_CASE("mesh_classify: undeformed classification matches brute-force ray parity", "[solids][mesh_classify]") {
  ffd::test::Rng rng(5150);
  const TriangleMesh torus = ffd::solids::torus_mesh(Vec3(0.1, 0.2, -0.1), 1.0, 0.4, 40, 20);
  const TriangleMesh hollow = ffd::solids::merge_meshes(ffd::solids::box_mesh({-1, -1, -1}, {1, 1, 1}, 3),
                                                        ffd::solids::sphere_mesh({0.1, 0, 0}, 0.6, 2), true);
  for (const TriangleMesh* mesh : {&torus, &hollow}) {
    MeshSolid solid(*mesh);
    std::vector<double> pts;
    std::vector<int> expect;
    while (expect.size() < 2000) {
      const Vec3 p(ffd::test::uniform(rng, -1.6, 1.6), ffd::test::uniform(rng, -1.6, 1.6), ffd::test::uniform(rng, -1.2, 1.2));
      if (distance_to_mesh(*mesh, p) < kMargin) continue;
      pts.insert(pts.end(), {p.x(), p.y(), p.z()});
      expect.push_back(inside_by_ray_parity(*mesh, p) ? 1 : 0);
    }
    std::vector<PointClass> got(expect.size());
    solid.classify(pts.data(), expect.size(), 0.0, got.data());
    int wrong = 0;
    for (std::size_t i = 0; i < expect.size(); ++i) wrong += (got[i] == PointClass::Inside) != (expect[i] == 1);
    CHECK(wrong == 0);
    CHECK(std::count(expect.begin(), expect.end(), 1) > 100);  // both classes are exercised
  }
}

TEST_CASE("mesh_classify: large batches (grid-accelerated) agree with brute force, band included",
          "[solids][mesh_classify]") {
  // Batches of 20000 points or more go through the O(1) grid first: check it against brute-force distances and
  // ray parity, with many points close to the surface (the cells next to surface cells are the delicate part).
  ffd::test::Rng rng(777);
  const TriangleMesh mesh = ffd::solids::torus_mesh(Vec3(0.0, 0.1, 0.0), 1.0, 0.35, 40, 20);
  MeshSolid solid(mesh);
  const double tol = 0.01;
  const std::size_t n = 24000;
  std::vector<double> pts;
  while (pts.size() < 3 * n) {
    Vec3 p;
    if (pts.size() % 2 == 0) {
      p = Vec3(ffd::test::uniform(rng, -1.5, 1.5), ffd::test::uniform(rng, -1.4, 1.6), ffd::test::uniform(rng, -0.5, 0.5));
    } else {
      const auto& t = mesh.triangles[rng() % mesh.triangles.size()];
      const Vec3 n3 = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized();
      p = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0 + ffd::test::uniform(rng, -0.04, 0.04) * n3;
    }
    pts.insert(pts.end(), {p.x(), p.y(), p.z()});
  }
  std::vector<PointClass> got(n);
  solid.classify(pts.data(), n, tol, got.data());
  int wrong = 0, checked = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    const double d = distance_to_mesh(mesh, p);
    if (std::abs(d - tol) < 1e-9 || d < 1e-9) continue;  // too close to call for either method
    ++checked;
    const PointClass expect =
        d <= tol ? PointClass::Boundary : (inside_by_ray_parity(mesh, p) ? PointClass::Inside : PointClass::Outside);
    wrong += got[i] != expect;
  }
  CHECK(checked > 23000);
  CHECK(wrong == 0);
}

TEST_CASE("mesh_classify: the boundary band has the requested half-width", "[solids][mesh_classify]") {
  MeshSolid solid(ffd::solids::box_mesh({0, 0, 0}, {2, 1, 1}, 2));
  const double tol = 1e-3;
  const double pts[] = {1.0, 0.5, 1.0 + 0.9 * tol,  // just outside, within the band
                        1.0, 0.5, 1.0 - 0.9 * tol,  // just inside, within the band
                        1.0, 0.5, 1.0 + 1.1 * tol,  // outside the band
                        1.0, 0.5, 1.0 - 1.1 * tol,  // inside the band's far side
                        2.0, 1.0, 1.0};             // a corner
  PointClass c[5];
  solid.classify(pts, 5, tol, c);
  CHECK(c[0] == PointClass::Boundary);
  CHECK(c[1] == PointClass::Boundary);
  CHECK(c[2] == PointClass::Outside);
  CHECK(c[3] == PointClass::Inside);
  CHECK(c[4] == PointClass::Boundary);
}

TEST_CASE("mesh_classify: classify(F(x)) equals the class of x for random tricubic stacks", "[solids][mesh_classify]") {
  ffd::test::Rng rng(8080);
  const TriangleMesh mesh = ffd::solids::torus_mesh(Vec3(0, 0, 0), 1.0, 0.45, 48, 24);
  MeshSolid solid(mesh);
  for (int trial = 0; trial < 3; ++trial) {
    // A rotated local lattice that covers part of the torus (the rest stays where it is: identity there).
    const Mat3 R = ffd::test::random_rotation(rng);
    const Frame frame(Vec3(-0.4, -1.6, -0.9) , R * 2.2 * Mat3::Identity());
    const auto stack = one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.3, ffd::test::uniform_layers(1)));
    REQUIRE(stack.certify().verdict == ffd::kernel::Verdict::Valid);
    std::vector<double> x, y;
    std::vector<PointClass> expect;
    while (expect.size() < 1500) {
      const Vec3 p(ffd::test::uniform(rng, -1.6, 1.6), ffd::test::uniform(rng, -1.6, 1.6), ffd::test::uniform(rng, -0.6, 0.6));
      double d;
      signed char side;
      solid.closest_points(p.data(), 1, &d, nullptr, &side);
      if (d < kMargin) continue;
      x.insert(x.end(), {p.x(), p.y(), p.z()});
      expect.push_back(side < 0 ? PointClass::Inside : PointClass::Outside);
    }
    y.resize(x.size());
    stack.map(x.data(), y.data(), expect.size());
    std::vector<PointClass> got(expect.size());
    const double band = 1e-4;  // far thinner than the margin times the smallest stretch of this map
    solid.classify_deformed(stack, y.data(), expect.size(), band, got.data());
    int wrong = 0;
    for (std::size_t i = 0; i < expect.size(); ++i) wrong += got[i] != expect[i];
    INFO("trial " << trial);
    CHECK(wrong == 0);
  }
}

TEST_CASE("mesh_classify: deformed surface points are on the boundary, no preimage is outside",
          "[solids][mesh_classify]") {
  ffd::test::Rng rng(2718);
  const TriangleMesh mesh = ffd::solids::sphere_mesh(Vec3(0, 0, 0), 1.0, 3);
  MeshSolid solid(mesh);
  const Frame frame(Vec3(-1.5, -1.5, -1.5), 3.0 * Mat3::Identity());
  const auto stack = one_stage(ffd::test::random_global_lattice(rng, frame, {2, 2, 2}, 0.1));
  // Vertices, edge midpoints of the source surface: their images lie on the deformed surface.
  std::vector<double> src, img;
  for (std::size_t t = 0; t < mesh.triangles.size(); t += 7) {
    const auto& tri = mesh.triangles[t];
    const Vec3 p = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]]) / 2;
    src.insert(src.end(), {p.x(), p.y(), p.z()});
  }
  const std::size_t n = src.size() / 3;
  img.resize(src.size());
  stack.map(src.data(), img.data(), n);
  std::vector<PointClass> got(n);
  solid.classify_deformed(stack, img.data(), n, 1e-6, got.data());
  CHECK(std::count(got.begin(), got.end(), PointClass::Boundary) == static_cast<long>(n));
  // Far outside the image of the global lattice's box: no preimage.
  const double far[] = {10.0, 10.0, 10.0};
  PointClass c;
  solid.classify_deformed(stack, far, 1, 1e-6, &c);
  CHECK(c == PointClass::Outside);
}
