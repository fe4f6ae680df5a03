// Warping mesh solids: large flat triangles bend to the chordal tolerance, the output is a valid solid (checked
// by CGAL PMP), its volume converges to the exact deformed volume at second order in the edge length (first
// order in the tolerance), and invalid requests (folded map, solid crossing a global lattice) are refused.
#include "ffd/solids/core/validity.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/warp.hpp"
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
using ffd::solids::warp_mesh;
using ffd::solids::WarpOptions;
using ffd::solids::WarpStatus;

namespace {

DeformationStack one_stage(const ffd::kernel::BernsteinLattice& l) {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(l));
  return s;
}

// A local tricubic lattice around the unit cube's neighbourhood that bends it visibly but stays valid.
DeformationStack bending_stack(std::uint64_t seed, double fraction) {
  ffd::test::Rng rng(seed);
  const Frame frame(Vec3(-1.5, -1.5, -1.5), 3.0 * Mat3::Identity());
  auto stack = one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, fraction, ffd::test::uniform_layers(1)));
  REQUIRE(stack.certify().verdict == ffd::kernel::Verdict::Valid);
  return stack;
}

void require_valid_output(const ffd::solids::WarpResult& r) {
  INFO(r.report.message);
  REQUIRE(r.report.ok());
  CHECK(r.report.closed);
  CHECK(r.report.manifold);
  CHECK(r.report.outward);
  CHECK(r.report.self_intersections == 0);
  const auto check = ffd::solids::check_mesh(r.mesh);  // independent re-check of what is returned
  INFO(check.first_problem);
  CHECK(check.ok());
}

}  // namespace

TEST_CASE("mesh_warp: a rest lattice leaves the mesh as it is", "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::box_mesh({-1, -1, -1}, {1, 1, 1}, 2));
  const auto stack = one_stage(ffd::kernel::BernsteinLattice(Frame(Vec3(-1.5, -1.5, -1.5), 3.0 * Mat3::Identity()), {3, 3, 3}));
  const auto r = warp_mesh(solid, stack);
  require_valid_output(r);
  CHECK(r.report.triangles_out == r.report.triangles_in);
  CHECK(r.report.max_chordal_error <= 1e-12);
  CHECK(std::abs(r.report.volume_mesh - 8.0) <= 1e-12);
}

TEST_CASE("mesh_warp: large flat triangles bend to the tolerance and the output is a valid solid",
          "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::box_mesh({-1, -1, -1}, {1, 1, 1}, 1));  // 12 triangles
  const auto stack = bending_stack(11, 0.5);
  WarpOptions o;
  o.tolerance = 1e-3;
  const auto r = warp_mesh(solid, stack, o);
  require_valid_output(r);
  CHECK(r.report.triangles_in == 12);
  CHECK(r.report.triangles_out > 1000);
  CHECK(r.report.max_chordal_error <= o.tolerance);
  CHECK(r.report.tolerance == o.tolerance);
  // The flat-faced mesh's volume is within (tolerance x area) of the exact deformed volume.
  CHECK(std::abs(r.report.volume_mesh - r.report.volume_exact) <= o.tolerance * 30.0);
}

TEST_CASE("mesh_warp: the triangle cap stops refinement before a round would exceed it", "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::box_mesh({-1, -1, -1}, {1, 1, 1}, 1));  // 12 triangles
  const auto stack = bending_stack(11, 0.5);
  WarpOptions o;
  o.tolerance = 1e-3;  // needs more than 1000 triangles (the test above)
  o.max_triangles = 200;
  const auto r = warp_mesh(solid, stack, o);
  CHECK(r.report.status == WarpStatus::TooManyTriangles);
  CHECK(r.report.message.find("200 triangles") != std::string::npos);
  CHECK(r.mesh.triangles.empty());
  o.max_triangles = 1'000'000;
  CHECK(warp_mesh(solid, stack, o).report.ok());
}

TEST_CASE("mesh_warp: the warped volume converges to the exact volume at second order in the edge length",
          "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::box_mesh({-1, -1, -1}, {1, 1, 1}, 1));
  const auto stack = bending_stack(23, 0.5);
  std::vector<double> log_tol, log_err;
  for (double tol : {4e-3, 1e-3, 2.5e-4, 6.25e-5}) {
    WarpOptions o;
    o.tolerance = tol;
    o.check_self_intersections = tol > 1e-4;  // the finest mesh is large; its validity is covered above
    const auto r = warp_mesh(solid, stack, o);
    REQUIRE(r.report.ok());
    const double err = std::abs(r.report.volume_mesh - r.report.volume_exact) / r.report.volume_exact;
    INFO("tolerance " << tol << ": " << r.report.triangles_out << " triangles, relative volume error " << err);
    CHECK(err > 0.0);
    log_tol.push_back(std::log(tol));
    log_err.push_back(std::log(err));
  }
  // Least-squares slope of log(error) against log(tolerance): the chordal error is O(h^2), so the tolerance is
  // O(h^2) and a second-order method in h has slope 1 here (first order would be 1/2).
  const double n = double(log_tol.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < log_tol.size(); ++i) {
    sx += log_tol[i];
    sy += log_err[i];
    sxx += log_tol[i] * log_tol[i];
    sxy += log_tol[i] * log_err[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  INFO("slope " << slope);
  CHECK(slope > 0.8);
  CHECK(slope < 1.25);
}

TEST_CASE("mesh_warp: a folded map and a solid crossing a global lattice are refused", "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::sphere_mesh({0, 0, 0}, 0.8, 2));
  SECTION("fold") {
    const Frame frame(Vec3(-1, -1, -1), 2.0 * Mat3::Identity());
    const auto folded = ffd::test::folded_lattice(frame, {3, 3, 3}, 1, 1, 10.0);
    const auto r = warp_mesh(solid, one_stage(folded.lattice));
    CHECK(r.report.status == WarpStatus::InvalidMap);
    CHECK(r.report.message.find("stage 0") != std::string::npos);
    CHECK(r.mesh.triangles.empty());
  }
  SECTION("solid outside a global lattice") {
    const Frame small(Vec3(-0.5, -0.5, -0.5), Mat3::Identity());
    Mat3 A = Mat3::Identity();
    A(0, 1) = 0.2;
    const auto stack = one_stage(ffd::test::affine_lattice(small, {2, 2, 2}, A, Vec3(0.1, 0, 0)));
    REQUIRE(stack.stage(0).is_global());
    const auto r = warp_mesh(solid, stack);
    CHECK(r.report.status == WarpStatus::SolidOutsideLattice);
    CHECK(r.report.message.find("crosses the box") != std::string::npos);
    CHECK(r.mesh.triangles.empty());
  }
}

TEST_CASE("check_solid_fits: a face bulged past a later global box by a local stage is caught between the vertices",
          "[solids][mesh_warp][fits]") {
  // A 12-triangle unit cube; a local degree-2 lattice around it pushes its centre control point along +x, so the
  // image of the face x = 1 bulges out most at the face's middle, where the cube has no vertex.
  MeshSolid cube(ffd::solids::box_mesh({0, 0, 0}, {1, 1, 1}, 1));
  REQUIRE(cube.mesh().triangles.size() == 12);
  ffd::kernel::BernsteinLattice bump(Frame(Vec3(-0.5, -0.5, -0.5), 2.0 * Mat3::Identity()), {2, 2, 2});
  bump.set_control_point(1, 1, 1, bump.rest_position(1, 1, 1) + Vec3(0.8, 0, 0));
  double vertex_x = -1e300, true_x = -1e300;
  for (const Vec3& v : cube.mesh().vertices) vertex_x = std::max(vertex_x, bump.map(v).x());
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) true_x = std::max(true_x, bump.map(Vec3(1.0, i / 100.0, j / 100.0)).x());
  REQUIRE(true_x > vertex_x + 0.03);  // 1.075 at the face's middle, 1.042 at its corners

  // A global stage (a slight scaling about its centre, so its boundary moves) whose box ends at x = hi.
  const auto stack_with_box_to = [&](double hi) {
    const Frame box(Vec3(-0.5, -0.5, -0.5), Vec3(hi + 0.5, 2.0, 2.0).asDiagonal());
    const Vec3 centre = box.to_world(Vec3::Constant(0.5));
    DeformationStack st;
    st.push_back(std::make_unique<BernsteinStage>(bump, "bump"));
    st.push_back(std::make_unique<BernsteinStage>(
        ffd::test::affine_lattice(box, {1, 1, 1}, 1.01 * Mat3::Identity(), -0.01 * centre), "global"));
    REQUIRE(st.stage(1).is_global());
    return st;
  };
  {
    // The vertices' images are inside, the bulge is not: a point outside is found (not merely undecided).
    const auto st = stack_with_box_to(0.5 * (vertex_x + true_x));
    const auto fits = ffd::solids::check_solid_fits(cube, st);
    REQUIRE(fits.size() == 2);
    CHECK(fits[0].fits);
    CHECK_FALSE(fits[1].fits);
    CHECK_FALSE(fits[1].undecided);
    CHECK(fits[1].witness.x() > 0.5 * (vertex_x + true_x));
    CHECK(fits[1].margin < 0);
    const auto r = warp_mesh(cube, st);
    CHECK(r.report.status == WarpStatus::SolidOutsideLattice);
    CHECK(r.report.message.find("not strictly inside") != std::string::npos);
  }
  {
    // With room beyond the bulge, containment is shown.
    const auto fits = ffd::solids::check_solid_fits(cube, stack_with_box_to(true_x + 0.05));
    CHECK(fits[1].fits);
    CHECK(fits[1].margin > 0);
    CHECK(fits[1].margin < 0.05 + 1e-9);
  }
  {
    // A box a hair (1e-7) beyond the bulge: nothing outside, but too close to show within the subdivision
    // budget; a misfit, marked undecided.
    const auto fits = ffd::solids::check_solid_fits(cube, stack_with_box_to(true_x + 1e-7));
    CHECK_FALSE(fits[1].fits);
    CHECK(fits[1].undecided);
  }
}

TEST_CASE("lipschitz_bound: no pair of points moves apart faster than the stage's bound", "[solids][mesh_warp][fits]") {
  ffd::test::Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Frame frame(Vec3(-1, -0.5, 0), Mat3(Vec3(2.0, 1.0, 1.5).asDiagonal()));
    const auto lat = trial % 2 ? ffd::test::displaced_lattice(rng, frame, {3, 2, 3}, 0.3, ffd::test::uniform_layers(1))
                               : ffd::test::random_global_lattice(rng, frame, {3, 3, 2}, 0.3);
    const BernsteinStage stage(lat, "s");
    const double L = stage.lipschitz_bound();
    if (!stage.is_global()) CHECK(L >= 1.0);
    double worst = 0.0;
    for (int q = 0; q < 2000; ++q) {
      Vec3 a, b;
      for (int c = 0; c < 3; ++c) {
        a[c] = ffd::test::uniform(rng, -1.2, 1.6);
        b[c] = a[c] + ffd::test::uniform(rng, -0.05, 0.05);
      }
      const auto in_box = [&](const Vec3& p) {
        const Vec3 stu = frame.to_local(p);
        return (stu.array() >= 0.0).all() && (stu.array() <= 1.0).all();
      };
      if (stage.is_global() && !(in_box(a) && in_box(b))) continue;
      worst = std::max(worst, (stage.map(a) - stage.map(b)).norm() / (a - b).norm());
    }
    CHECK(worst <= L);
    CHECK(worst > 0.3 * L);  // a bound, but not a useless one
  }
  // The identity: exactly 1.
  const BernsteinStage rest(ffd::kernel::BernsteinLattice(Frame(Vec3::Zero(), Mat3::Identity()), {2, 2, 2}), "rest");
  CHECK(rest.lipschitz_bound() == Approx(1.0));
}

TEST_CASE("mesh_warp: float32 output is what the checks see", "[solids][mesh_warp]") {
  MeshSolid solid(ffd::solids::torus_mesh({0.05, 0, 0}, 0.8, 0.3, 24, 12));
  const auto stack = bending_stack(5, 0.4);
  WarpOptions o;
  o.float32_vertices = true;
  const auto r = warp_mesh(solid, stack, o);
  require_valid_output(r);
  for (const Vec3& v : r.mesh.vertices)
    for (int c = 0; c < 3; ++c) CHECK(static_cast<double>(static_cast<float>(v[c])) == v[c]);
}

TEST_CASE("mesh_warp: self-intersections of the piecewise-linear image are refined away", "[solids][mesh_warp]") {
  // Two slabs 0.005 apart: the lower one's top is two triangles, the upper one's bottom is fine. A map that sags in
  // the middle makes the coarse chord rise into the upper slab when the tolerance exceeds the gap.
  const double gap = 0.005;
  MeshSolid solid(ffd::solids::merge_meshes(ffd::solids::box_mesh({-1, -1, -0.5}, {1, 1, -gap / 2}, 1),
                                            ffd::solids::box_mesh({-1, -1, gap / 2}, {1, 1, 0.5}, 8)));
  ffd::kernel::BernsteinLattice lat(Frame(Vec3(-1.5, -1.5, -1.5), 3.0 * Mat3::Identity()), {3, 3, 3});
  for (int i = 1; i <= 2; ++i)
    for (int j = 1; j <= 2; ++j)
      for (int k = 1; k <= 2; ++k) lat.set_control_point(i, j, k, lat.control_point(i, j, k) - Vec3(0, 0, 0.5));
  WarpOptions o;
  o.tolerance = 0.05;
  const auto r = warp_mesh(solid, one_stage(lat), o);
  require_valid_output(r);
  CHECK(r.report.intersection_rounds > 0);
  CHECK(r.report.max_chordal_error <= o.tolerance);
}
