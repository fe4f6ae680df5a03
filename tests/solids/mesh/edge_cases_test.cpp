// Numerical edge cases of mesh solids (issue 5): sliver triangles (needles of relative width 1e-9 from edge
// splits, the kind CAD tessellators emit along fillets) and model scales from 1e-6 to 1e6. Oracles: the same
// cube without slivers (mass properties are tessellation-independent, classification is the cube's), and the
// unit-scale solid (volume scales by s^3, centroid by s, inertia by s^5; classes are scale-invariant).
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <utility>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::solids::MassOptions;
using ffd::solids::MeshSolid;
using ffd::solids::PointClass;
using ffd::solids::TriangleMesh;

/// Exact-path mass properties agree to rounding (a few hundred terms of a few dozen roundings each).
constexpr double kExact = 1e-12;

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

/// Splits every edge of `mesh` at parameter `t` from its lower-numbered vertex and every triangle 1 -> 4 (three
/// corner triangles and a middle one tile it for any split points on its edges), so the mesh stays closed and
/// 2-manifold; with t = 1e-9 the pieces are needles of relative width 1e-9 and corner triangles of relative area
/// 1e-18.
TriangleMesh split_edges(const TriangleMesh& mesh, double t) {
  TriangleMesh out;
  out.vertices = mesh.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;  // undirected edge -> new vertex
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find({key.first, key.second});
    if (it != mid.end()) return it->second;
    out.vertices.push_back(mesh.vertices[key.first] + t * (mesh.vertices[key.second] - mesh.vertices[key.first]));
    const auto id = static_cast<std::uint32_t>(out.vertices.size() - 1);
    mid[{key.first, key.second}] = id;
    return id;
  };
  for (const auto& tri : mesh.triangles) {
    const std::uint32_t a = tri[0], b = tri[1], c = tri[2];
    const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    out.triangles.push_back({a, ab, ca});
    out.triangles.push_back({ab, b, bc});
    out.triangles.push_back({ca, bc, c});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

DeformationStack tricubic_around(ffd::test::Rng& rng, const Vec3& centre, double edge) {
  const Mat3 axes = ffd::test::random_rotation(rng) * (edge * Mat3::Identity());
  const Frame frame(centre - 0.5 * axes * Vec3::Ones(), axes);
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(
      ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.35, ffd::test::uniform_layers(1)), "tricubic"));
  return s;
}

}  // namespace

TEST_CASE("mesh edge cases: needle triangles change neither the deformed mass properties nor classification",
          "[solids][mesh_edge_cases]") {
  ffd::test::Rng rng(601);
  const TriangleMesh cube = ffd::solids::box_mesh(Vec3(-1, -0.8, -0.6), Vec3(1.1, 0.9, 0.7), 2);
  const DeformationStack stack = tricubic_around(rng, Vec3(0.05, 0.05, 0.05), 3.0);
  const auto ref = ffd::solids::mesh_mass_properties(cube, stack, MassOptions{});
  for (double t : {1e-9, 0.5, 1.0 - 1e-9}) {
    INFO("split parameter " << t);
    const TriangleMesh needles = split_edges(split_edges(cube, t), 0.3);
    REQUIRE(needles.triangles.size() > cube.triangles.size());
    const MeshSolid solid(needles);
    const auto m = ffd::solids::mesh_mass_properties(needles, stack, MassOptions{});
    CHECK(rel(m.properties.volume, ref.properties.volume) <= kExact);
    CHECK((m.properties.centroid - ref.properties.centroid).norm() <= kExact * 2.0);
    CHECK((m.properties.inertia - ref.properties.inertia).norm() <= kExact * ref.properties.inertia.norm());
    // Classification through the map: points of known class in the source, away from the boundary.
    const MeshSolid plain(cube);
    std::vector<double> pts;
    std::vector<PointClass> expected;
    for (int q = 0; q < 4000; ++q) {
      const Vec3 x(ffd::test::uniform(rng, -1.3, 1.4), ffd::test::uniform(rng, -1.1, 1.2), ffd::test::uniform(rng, -0.9, 1.0));
      const Vec3 d = (x - Vec3(-1, -0.8, -0.6)).cwiseMin(Vec3(1.1, 0.9, 0.7) - x);
      if (std::abs(d.minCoeff()) < 1e-3) continue;  // too close to the surface for a crisp class
      expected.push_back(d.minCoeff() > 0 ? PointClass::Inside : PointClass::Outside);
      const Vec3 y = stack.map(x);
      for (int a = 0; a < 3; ++a) pts.push_back(y[a]);
    }
    std::vector<PointClass> got(expected.size()), got_plain(expected.size());
    solid.classify_deformed(stack, pts.data(), expected.size(), 1e-6, got.data());
    plain.classify_deformed(stack, pts.data(), expected.size(), 1e-6, got_plain.data());
    std::size_t wrong = 0, differ = 0;
    for (std::size_t q = 0; q < expected.size(); ++q) {
      wrong += got[q] != expected[q];
      differ += got[q] != got_plain[q];
    }
    CHECK(wrong == 0);
    CHECK(differ == 0);
    // The warp refines the needles like any other triangle and the output is a valid solid.
    const auto w = ffd::solids::warp_mesh(solid, stack);
    INFO(w.report.message);
    CHECK(w.report.ok());
    // Needles are collapsed on the source first (without that step the bent needles cross their neighbours and
    // refinement only multiplies them); a clean split has none.
    CHECK((w.report.slivers_removed > 0) == (t != 0.5));
    CHECK(rel(w.report.volume_exact, ref.properties.volume) <= kExact);
  }
}

TEST_CASE("mesh edge cases: a zero-area triangle is refused by the warp, naming it, and ignored by mass",
          "[solids][mesh_edge_cases]") {
  ffd::test::Rng rng(603);
  const TriangleMesh cube = ffd::solids::box_mesh(Vec3(-1, -0.8, -0.6), Vec3(1.1, 0.9, 0.7), 1);
  const DeformationStack stack = tricubic_around(rng, Vec3(0.05, 0.05, 0.05), 3.0);
  // Splitting at t = 1e-20 puts each new vertex exactly on an old one: closed and manifold, but zero-area
  // corner triangles.
  const TriangleMesh degenerate = split_edges(cube, 1e-20);
  const MeshSolid solid(degenerate);
  const auto ref = ffd::solids::mesh_mass_properties(cube, stack, MassOptions{});
  const auto m = ffd::solids::mesh_mass_properties(degenerate, stack, MassOptions{});
  CHECK(rel(m.properties.volume, ref.properties.volume) <= kExact);
  CHECK_THROWS_WITH(ffd::solids::warp_mesh(solid, stack), Catch::Contains("triangle 0 has zero area"));
}

TEST_CASE("mesh edge cases: the same solid and stack at scales 1e-6 to 1e6 scale every answer exactly",
          "[solids][mesh_edge_cases]") {
  ffd::test::Rng rng(602);
  const TriangleMesh unit_mesh = ffd::solids::sphere_mesh(Vec3(0.1, -0.2, 0.05), 1.0, 3);
  const DeformationStack unit_stack = tricubic_around(rng, Vec3(0, 0, 0), 3.0);
  const auto unit = ffd::solids::mesh_mass_properties(unit_mesh, unit_stack, MassOptions{}).properties;
  std::vector<Vec3> probe;
  for (int q = 0; q < 2000; ++q)
    probe.emplace_back(ffd::test::uniform(rng, -1.4, 1.4), ffd::test::uniform(rng, -1.4, 1.4), ffd::test::uniform(rng, -1.4, 1.4));
  const MeshSolid unit_solid(unit_mesh);
  std::vector<double> unit_pts;
  for (const Vec3& p : probe)
    for (int a = 0; a < 3; ++a) unit_pts.push_back(unit_stack.map(p)[a]);
  std::vector<PointClass> unit_class(probe.size());
  unit_solid.classify_deformed(unit_stack, unit_pts.data(), probe.size(), 1e-9, unit_class.data());

  for (double s : {1e-6, 1e-3, 1e3, 1e6}) {
    for (double offset : {0.0, 1.0}) {
      INFO("scale " << s << ", offset " << offset);
      const Vec3 shift = offset * 100.0 * s * Vec3(3.0, -1.0, 2.0);  // 100 solid sizes from the origin
      TriangleMesh mesh = unit_mesh;
      for (Vec3& v : mesh.vertices) v = s * v + shift;
      const auto& L = dynamic_cast<const BernsteinStage&>(unit_stack.stage(0)).lattice();
      std::vector<Vec3> cps;
      for (const Vec3& p : L.control_points()) cps.push_back(s * p + shift);
      DeformationStack stack;
      stack.push_back(std::make_unique<BernsteinStage>(
          BernsteinLattice(Frame(s * L.frame().origin() + shift, s * L.frame().axes()), L.degree(), cps), "scaled"));
      const auto m = ffd::solids::mesh_mass_properties(mesh, stack, MassOptions{}).properties;
      // Coordinates of magnitude |shift| carry their own rounding: relative 1e-12 of the offset too.
      const double drift = offset * 100.0 * 1e-12 * 10;
      CHECK(rel(m.volume, s * s * s * unit.volume) <= kExact + drift);
      CHECK((m.centroid - (s * unit.centroid + shift)).norm() <= (kExact + drift) * s);
      CHECK((m.inertia - std::pow(s, 5) * unit.inertia).norm() <= (kExact + 10 * drift) * std::pow(s, 5) * unit.inertia.norm());
      // Classification: the same classes for the scaled points (tolerance scaled too).
      const MeshSolid solid(mesh);
      std::vector<double> pts;
      for (std::size_t q = 0; q < probe.size(); ++q)
        for (int a = 0; a < 3; ++a) pts.push_back(s * unit_pts[3 * q + a] + shift[a]);
      std::vector<PointClass> cls(probe.size());
      solid.classify_deformed(stack, pts.data(), probe.size(), 1e-9 * s, cls.data());
      std::size_t differ = 0;
      for (std::size_t q = 0; q < probe.size(); ++q) differ += cls[q] != unit_class[q];
      CHECK(differ == 0);
    }
  }
}
