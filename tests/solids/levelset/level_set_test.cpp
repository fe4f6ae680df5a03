// Level-set solids: closed-form volumes, the warp of a sphere under an affine stack (an ellipsoid of volume
// 4/3 pi r^3 det A), the warped grid being a proper narrow-band distance field, agreement of implicit, VDB,
// warped VDB and mesh under one random tricubic stack (classification and volume), conversions and round trips.
#include "ffd/solids/implicit/solid.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/check.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/levelset/grid.hpp"
#include "ffd/solids/core/validity.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <openvdb/tools/LevelSetTracker.h>

#include <Eigen/Geometry>

#include <cmath>

using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using namespace ffd::solids;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadius = 1.0;
const Vec3 kCentre(0.1, 0.2, -0.1);

Mat3 test_matrix() {
  Mat3 A;
  A << 1.2, 0.3, -0.1, 0.05, 0.8, 0.2, 0.1, -0.15, 1.1;
  return A;
}

DeformationStack affine_stack(const Mat3& A, const Vec3& b) {
  const Frame frame = Frame::axis_aligned(Vec3(-2, -2, -2), Vec3(2, 2, 2));
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(ffd::test::affine_lattice(frame, {2, 2, 2}, A, b), "affine"));
  return s;
}

/// A valid random tricubic stack around the unit sphere: a local lattice over part of it, then a global one
/// containing everything (the sphere stays strictly inside).
DeformationStack random_tricubic_stack(std::uint64_t seed) {
  for (std::uint64_t attempt = 0;; ++attempt) {
    ffd::test::Rng rng(seed + 1000 * attempt);
    DeformationStack s;
    s.push_back(std::make_unique<BernsteinStage>(
        ffd::test::displaced_lattice(rng, Frame::axis_aligned(Vec3(-0.6, -1.4, -1.4), Vec3(1.6, 1.4, 1.4)), {3, 3, 3},
                                     0.35, ffd::test::uniform_layers(1)),
        "local"));
    s.push_back(std::make_unique<BernsteinStage>(
        ffd::test::random_global_lattice(rng, Frame::axis_aligned(Vec3(-1.8, -1.8, -1.8), Vec3(1.9, 1.9, 1.9)), {3, 3, 3},
                                         0.2),
        "global"));
    if (s.certify().verdict == ffd::kernel::Verdict::Valid) return s;
    REQUIRE(attempt < 20);
  }
}

std::unique_ptr<VdbSolid> sphere_level_set(double voxel) {
  LevelSetOptions o;
  o.voxel_size = voxel;
  return implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(kRadius).placed(RigidTransform::translate(kCentre))), o);
}

}  // namespace

TEST_CASE("vdb: implicit sphere at voxel r/50 has the closed-form volume, with an honest estimate", "[solids][vdb]") {
  const auto ls = sphere_level_set(kRadius / 50);
  CHECK(ls->half_width_voxels() == Approx(3.0));
  const MassProperties mp = ls->mass_properties(DeformationStack(), MassOptions());
  const double exact = 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
  constexpr double kResolutionTolerance = 1e-3;  // second-order smoothing and representation errors at r/50
  CHECK(std::abs(mp.volume - exact) <= kResolutionTolerance * exact);
  CHECK(std::abs(mp.volume - exact) <= mp.error_estimate * exact);
  CHECK((mp.centroid - kCentre).norm() < 1e-3 * kRadius);
  // Inertia of a ball: 2/5 m r^2 about every axis.
  CHECK(mp.principal_moments.minCoeff() == Approx(0.4 * exact * kRadius * kRadius).epsilon(3e-3));
  CHECK(mp.principal_moments.maxCoeff() == Approx(0.4 * exact * kRadius * kRadius).epsilon(3e-3));
}

TEST_CASE("vdb: a sphere warped by an affine stack is the ellipsoid of volume 4/3 pi r^3 det A", "[solids][vdb]") {
  const double h = kRadius / 50;
  const auto ls = sphere_level_set(h);
  const Mat3 A = test_matrix();
  const Vec3 b(0.3, 0.2, -0.4);
  const DeformationStack stack = affine_stack(A, b);
  const double exact = 4.0 / 3.0 * kPi * std::pow(kRadius, 3) * A.determinant();
  constexpr double kIssueTolerance = 5e-3;  // issue 4: within 0.5% at voxel r/50

  for (const Renormalization ren : {Renormalization::Tracker, Renormalization::Rebuild}) {
    VdbWarpOptions wo;
    wo.renormalization = ren;
    const VdbWarpResult w = warp_level_set(*ls, stack, wo);
    INFO("renormalization " << (ren == Renormalization::Tracker ? "tracker" : "rebuild"));
    CHECK(w.inverse_failures == 0);
    REQUIRE(w.solid);
    CHECK(w.solid->voxel_size() == Approx(h));
    CHECK(w.solid->half_width_voxels() == Approx(ls->half_width_voxels()));
    const MassProperties mw = w.solid->mass_properties(DeformationStack(), MassOptions());
    CHECK(std::abs(mw.volume - exact) <= kIssueTolerance * exact);
    CHECK(std::abs(mw.volume - exact) <= mw.error_estimate * exact);
    CHECK((mw.centroid - (A * kCentre + b)).norm() < h);
  }
  // The source quadrature through the map (no warp) meets the same target.
  const MassProperties ms = ls->mass_properties(stack, MassOptions());
  CHECK(std::abs(ms.volume - exact) <= kIssueTolerance * exact);
  CHECK(std::abs(ms.volume - exact) <= ms.error_estimate * exact);
}

TEST_CASE("vdb: the warped grid is a narrow-band distance field whose zero set is the true image", "[solids][vdb]") {
  const double h = kRadius / 30;
  const auto ls = sphere_level_set(h);
  const DeformationStack stack = random_tricubic_stack(7);
  const ImplicitSolid imp(ImplicitShape::sphere(kRadius).placed(RigidTransform::translate(kCentre)));
  const VdbWarpResult w = warp_level_set(*ls, stack);
  CHECK(w.inverse_failures == 0);
  CHECK(w.candidate_voxels < 4 * w.target_active_voxels);  // sparse: the image band, not a box
  const openvdb::FloatGrid& g = vdb_grid(*w.solid);
  CHECK(g.getGridClass() == openvdb::GRID_LEVEL_SET);
  auto acc = g.getConstAccessor();
  double zero_sum = 0.0, zero_max = 0.0, grad_sum = 0.0;
  std::size_t zero_n = 0, grad_n = 0;
  for (auto it = g.cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    const Vec3 y(c.x() * h, c.y() * h, c.z() * h);
    const double v = *it;
    REQUIRE(std::abs(v) <= g.background());
    if (std::abs(v) < 0.5 * h) {
      // Near the zero set the grid value is the distance to the true deformed surface (first order).
      const double e = std::abs(v - imp.deformed_distance(stack, y));
      zero_sum += e;
      zero_max = std::max(zero_max, e);
      ++zero_n;
    }
    if (std::abs(v) < g.background() - 1.5 * h) {
      const double gx = acc.getValue(c.offsetBy(1, 0, 0)) - acc.getValue(c.offsetBy(-1, 0, 0));
      const double gy = acc.getValue(c.offsetBy(0, 1, 0)) - acc.getValue(c.offsetBy(0, -1, 0));
      const double gz = acc.getValue(c.offsetBy(0, 0, 1)) - acc.getValue(c.offsetBy(0, 0, -1));
      grad_sum += std::abs(std::sqrt(gx * gx + gy * gy + gz * gz) / (2 * h) - 1.0);
      ++grad_n;
    }
  }
  REQUIRE(zero_n > 1000);
  constexpr double kZeroMean = 0.05;  // voxels: trilinear resampling and renormalisation shift the surface slightly
  constexpr double kZeroMax = 0.3;    // voxels
  constexpr double kGradMean = 0.05;  // mean deviation of |grad phi| from 1 inside the band
  CHECK(zero_sum / zero_n < kZeroMean * h);
  CHECK(zero_max < kZeroMax * h);
  CHECK(grad_sum / grad_n < kGradMean);
}

TEST_CASE("vdb: where the map compresses, the warped band keeps the source's full width", "[solids][vdb]") {
  // A sphere squashed to half its height: at the poles the image of the source band is half a band wide.
  const double h = kRadius / 30;
  const auto ls = sphere_level_set(h);
  const Mat3 A = Vec3(1.0, 1.0, 0.5).asDiagonal();
  const DeformationStack stack = affine_stack(A, Vec3::Zero());
  const VdbWarpResult w = warp_level_set(*ls, stack);
  REQUIRE(w.solid);
  CHECK(w.min_stretch == Approx(0.5));
  CHECK(w.band_restored_voxels > 0);
  const openvdb::FloatGrid& g = vdb_grid(*w.solid);
  const double width = ls->half_width_voxels();
  CHECK(w.solid->half_width_voxels() == Approx(width));

  // A band of half width w voxels around a surface of area S holds about 2 w S / h^2 voxels; the source sphere
  // gives the discrete factor, the oblate spheroid (a = 1, c = 1/2) the area.
  const double e = std::sqrt(1.0 - 0.25);
  const double spheroid_area = 2 * kPi * (1.0 + (1.0 - e * e) / e * std::atanh(e));
  const double sphere_area = 4 * kPi;
  const double factor = double(ls->active_voxels()) / (2 * width * sphere_area / (h * h));
  const double expected = factor * 2 * width * spheroid_area / (h * h);
  const double ratio = double(w.target_active_voxels) / expected;
  INFO("active " << w.target_active_voxels << ", expected " << expected << ", restored " << w.band_restored_voxels);
  CHECK(ratio > 0.97);  // without the restoration: about 0.75 (the poles' band is half as wide)
  CHECK(ratio < 1.05);

  // Along the axis through the top pole every voxel out to w - 1 voxels is in the band, with its distance.
  auto acc = g.getConstAccessor();
  const Vec3 pole = A * (kCentre + Vec3(0, 0, kRadius));
  const openvdb::Coord top(static_cast<int>(std::lround(pole.x() / h)), static_cast<int>(std::lround(pole.y() / h)),
                           static_cast<int>(std::lround(pole.z() / h)));
  for (int k = -static_cast<int>(width) + 1; k <= static_cast<int>(width) - 1; ++k) {
    const openvdb::Coord c = top.offsetBy(0, 0, k);
    INFO("voxel " << k << " from the pole");
    CHECK(acc.isValueOn(c));
    CHECK(acc.getValue(c) == Approx(c.z() * h - pole.z()).margin(0.3 * h));
  }
}

TEST_CASE("vdb: implicit, VDB, warped VDB and mesh agree under one random tricubic stack", "[solids][vdb][agreement]") {
  const double h = kRadius / 40;
  const ImplicitSolid imp(ImplicitShape::sphere(kRadius).placed(RigidTransform::translate(kCentre)));
  const auto ls = sphere_level_set(h);
  const MeshSolid mesh(sphere_mesh(kCentre, kRadius, 5));
  const DeformationStack stack = random_tricubic_stack(11);
  const VdbWarpResult w = warp_level_set(*ls, stack);

  // Random points over the deformed bounding box.
  Box3 box;
  for (const Vec3& p : imp.hull_samples()) box.extend(stack.map(p));
  ffd::test::Rng rng(99);
  const std::size_t n = 200000;
  std::vector<double> pts(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) pts[3 * i + a] = ffd::test::uniform(rng, box.lo[a] - 0.1, box.hi[a] + 0.1);
  std::vector<PointClass> ci(n), cv(n), cw(n), cm(n);
  imp.classify_deformed(stack, pts.data(), n, 0.0, ci.data());
  ls->classify_deformed(stack, pts.data(), n, 0.0, cv.data());
  w.solid->classify(pts.data(), n, 0.0, cw.data());
  mesh.classify_deformed(stack, pts.data(), n, 0.0, cm.data());
  std::size_t counted = 0, agree_v = 0, agree_w = 0, agree_m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 y(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    if (std::abs(imp.deformed_distance(stack, y)) <= 2 * h) continue;  // the band of two voxels is excluded
    ++counted;
    agree_v += cv[i] == ci[i];
    agree_w += cw[i] == ci[i];
    agree_m += cm[i] == ci[i];
  }
  REQUIRE(counted > n / 2);
  constexpr double kAgreement = 0.999;  // issue 4: >= 99.9% outside the two-voxel band
  CHECK(double(agree_v) / counted >= kAgreement);
  CHECK(double(agree_w) / counted >= kAgreement);
  CHECK(double(agree_m) / counted >= kAgreement);

  // Volumes agree within the reported estimates.
  const MassProperties mi = imp.mass_properties(stack, MassOptions());
  const MassProperties mv = ls->mass_properties(stack, MassOptions());
  const MassProperties mw = w.solid->mass_properties(DeformationStack(), MassOptions());
  CHECK(std::abs(mv.volume - mi.volume) <= (mv.error_estimate + mi.error_estimate) * mi.volume);
  CHECK(std::abs(mw.volume - mi.volume) <= (mw.error_estimate + mi.error_estimate) * mi.volume);
  // The mesh is a polyhedron inscribed in the sphere: its exact deformed volume differs from the sphere's by the
  // tessellation deficit, which the map scales by about the volume ratio.
  const MassProperties mm = mesh.mass_properties(stack, MassOptions());
  const double v0 = 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
  const double deficit = std::abs(mesh.volume() - v0) / v0;
  constexpr double kDeficitScaling = 2.0;  // the deficit is not spread evenly where det J varies
  CHECK(std::abs(mm.volume - mi.volume) <= (kDeficitScaling * deficit + mm.error_estimate + mi.error_estimate) * mi.volume);
}

TEST_CASE("vdb: implicit and VDB agree just outside the two-voxel band, for a non-convex CSG solid and several stacks",
          "[solids][vdb][agreement]") {
  // Uniform points in a box are mostly far from the surface, where nothing can disagree; here every point lies
  // 2 to 6 voxels from the deformed surface (measured exactly, through the implicit's inverse).
  const double h = kRadius / 40;
  const ImplicitShape ball = ImplicitShape::sphere(kRadius).placed(RigidTransform::translate(kCentre));
  const ImplicitShape bite = ImplicitShape::sphere(0.6).placed(RigidTransform::translate(kCentre + Vec3(0.75, 0.2, 0)));
  const ImplicitShape shapes[2] = {ball, ImplicitShape::combine(CsgOperation::Difference, {ball, bite})};
  for (int s = 0; s < 2; ++s) {
    const ImplicitSolid imp(shapes[s]);
    LevelSetOptions lo;
    lo.voxel_size = h;
    const auto ls = implicit_to_level_set(imp.function(), lo);
    for (const std::uint64_t seed : {21u, 22u, 23u}) {
      const DeformationStack stack = random_tricubic_stack(seed);
      const VdbWarpResult w = warp_level_set(*ls, stack);
      INFO("shape " << (s == 0 ? "sphere" : "sphere minus sphere") << ", stack seed " << seed);
      CHECK(w.inverse_failures == 0);

      // Source points within 8 voxels of the surface (rejection from the box), mapped forward, kept when their
      // deformed distance is 2 to 6 voxels.
      ffd::test::Rng rng(seed * 7 + s);
      const Box3 b = imp.bounds();
      std::vector<double> pts;
      std::vector<PointClass> truth;
      while (pts.size() < 3 * 10000) {
        Vec3 x;
        for (int a = 0; a < 3; ++a) x[a] = ffd::test::uniform(rng, b.lo[a] - 10 * h, b.hi[a] + 10 * h);
        if (std::abs(imp.function().value(x)) > 8 * h) continue;
        const Vec3 y = stack.map(x);
        const double d = imp.deformed_distance(stack, y);
        if (std::abs(d) <= 2 * h || std::abs(d) > 6 * h) continue;
        pts.insert(pts.end(), {y.x(), y.y(), y.z()});
        truth.push_back(d < 0 ? PointClass::Inside : PointClass::Outside);
      }
      const std::size_t n = truth.size();
      std::vector<PointClass> ci(n), cv(n), cw(n);
      imp.classify_deformed(stack, pts.data(), n, 0.0, ci.data());
      ls->classify_deformed(stack, pts.data(), n, 0.0, cv.data());
      w.solid->classify(pts.data(), n, 0.0, cw.data());
      std::size_t agree_i = 0, agree_v = 0, agree_w = 0;
      for (std::size_t i = 0; i < n; ++i) {
        agree_i += ci[i] == truth[i];
        agree_v += cv[i] == truth[i];
        agree_w += cw[i] == truth[i];
      }
      CHECK(agree_i == n);  // the implicit path is the truth's own classification
      constexpr double kAgreement = 0.999;  // issue 4: >= 99.9% outside the two-voxel band
      CHECK(double(agree_v) / n >= kAgreement);
      CHECK(double(agree_w) / n >= kAgreement);

      // The reference volume to 1e-5 (the level sets' estimates are ~1e-4 at this voxel size).
      ImplicitQuadratureOptions qo;
      qo.relative_tolerance = 1e-5;
      const MassProperties mi = ImplicitSolid(shapes[s], qo).mass_properties(stack, MassOptions());
      const MassProperties mv = ls->mass_properties(stack, MassOptions());
      const MassProperties mw = w.solid->mass_properties(DeformationStack(), MassOptions());
      CHECK(std::abs(mv.volume - mi.volume) <= (mv.error_estimate + mi.error_estimate) * mi.volume);
      CHECK(std::abs(mw.volume - mi.volume) <= (mw.error_estimate + mi.error_estimate) * mi.volume);
    }
  }
}

TEST_CASE("vdb: identity warp reproduces the level set", "[solids][vdb]") {
  const double h = kRadius / 20;
  const auto ls = sphere_level_set(h);
  const VdbWarpResult w = warp_level_set(*ls, DeformationStack());
  CHECK(w.inverse_failures == 0);
  const openvdb::FloatGrid& a = vdb_grid(*ls);
  auto acc = vdb_grid(*w.solid).getConstAccessor();
  constexpr double kRenormalisationDrift = 0.05;  // voxels: the tracker's Eikonal steps move a distance field little
  std::size_t n = 0;
  for (auto it = a.cbeginValueOn(); it; ++it) {
    if (std::abs(*it) > h) continue;
    CHECK(std::abs(acc.getValue(it.getCoord()) - *it) < kRenormalisationDrift * h);
    ++n;
  }
  CHECK(n > 100);
}

TEST_CASE("vdb: classification of the source by interpolated distance matches the implicit", "[solids][vdb]") {
  const double h = kRadius / 25;
  const auto ls = sphere_level_set(h);
  const ImplicitSolid imp(ImplicitShape::sphere(kRadius).placed(RigidTransform::translate(kCentre)));
  ffd::test::Rng rng(3);
  const std::size_t n = 50000;
  std::vector<double> pts(3 * n);
  for (double& v : pts) v = ffd::test::uniform(rng, -2.0, 2.0);
  std::vector<PointClass> a(n), b(n);
  constexpr double kBand = 0.1;  // world; wider than the grid's interpolation error (~h^2/(4r))
  ls->classify(pts.data(), n, kBand, a.data());
  imp.classify(pts.data(), n, kBand, b.data());
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
    const double d = (p - kCentre).norm() - kRadius;
    if (std::abs(std::abs(d) - kBand) < 0.01) continue;  // too close to the band's edge to call
    REQUIRE(a[i] == b[i]);
  }
  CHECK(ls->bounds().contains(kCentre + Vec3(kRadius, 0, 0) * 0.99));
  constexpr double kGridError = 0.05;  // voxels: the stored distances are exact to a small fraction of a voxel
  for (const Vec3& p : ls->hull_samples()) REQUIRE(std::abs((p - kCentre).norm() - kRadius) <= (1.0 + kGridError) * h);
}

TEST_CASE("vdb: mesh -> level set -> mesh keeps the volume within the voxel bound and stays a closed solid",
          "[solids][vdb][convert]") {
  const TriangleMesh sphere = sphere_mesh(kCentre, kRadius, 5);
  const double v0 = std::abs(signed_volume(sphere));
  for (const double h : {kRadius / 20, kRadius / 40}) {
    LevelSetOptions o;
    o.voxel_size = h;
    const auto ls = mesh_to_level_set(sphere, o);
    const TriangleMesh back = level_set_to_mesh(*ls);
    const double v1 = signed_volume(back);
    CHECK(v1 > 0.0);  // outward after the flip of volumeToMesh's inward winding
    // Voxel bound: the surface moves by at most a fraction of a voxel, so |dV| <= area * h / 4.
    const double area = 4 * kPi * kRadius * kRadius;
    CHECK(std::abs(v1 - v0) <= area * h / 4);
    const MeshCheck c = check_mesh(back);
    INFO(c.first_problem);
    CHECK(c.closed);
    CHECK(c.manifold);
    CHECK(c.outward);
    CHECK(c.self_intersections == 0);
  }
}

TEST_CASE("vdb: conversions refuse a voxel so small the band would not fit the resource guard", "[solids][vdb][convert]") {
  LevelSetOptions o;
  o.voxel_size = 1e-5;
  CHECK_THROWS_AS(implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(1.0)), o), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(mesh_to_level_set(sphere_mesh(Vec3::Zero(), 1.0, 2), o), ffd::kernel::InvalidArgument);
  o.voxel_size = -1;
  CHECK_THROWS_AS(implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(1.0)), o), ffd::kernel::InvalidArgument);
}

TEST_CASE("vdb: the warp's renormalisation is OpenVDB's LevelSetTracker normalisation", "[solids][vdb]") {
  // The warp renormalises with its own sweeps over leaf buffers; they must give what LevelSetTracker (first-order
  // bias, TVD-RK1, w - 1 iterations, then trimming and pruning) gives on the same first-order distances. Those
  // are the warp's output without iterations. A stretching affine map (no band restoration) and a tricubic one.
  const double h = kRadius / 30;
  const auto ls = sphere_level_set(h);
  Mat3 A = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix() * Vec3(1.3, 1.15, 1.05).asDiagonal();
  DeformationStack stacks[2];
  stacks[0] = affine_stack(A, Vec3(0.1, -0.2, 0.05));
  stacks[1] = random_tricubic_stack(7);
  for (int s = 0; s < 2; ++s) {
    INFO("stack " << (s == 0 ? "affine" : "tricubic"));
    VdbWarpOptions first_order;
    first_order.normalize_iterations = 0;
    const VdbWarpResult w0 = warp_level_set(*ls, stacks[s], first_order);
    const VdbWarpResult w = warp_level_set(*ls, stacks[s]);
    if (s == 0) REQUIRE(w.min_stretch >= 1.0);  // nothing grown back: the two runs differ only in the sweeps

    openvdb::FloatGrid::Ptr ref = vdb_grid(*w0.solid).deepCopy();
    {
      openvdb::tools::LevelSetTracker<openvdb::FloatGrid> tracker(*ref);
      tracker.setSpatialScheme(openvdb::math::FIRST_BIAS);
      tracker.setTemporalScheme(openvdb::math::TVD_RK1);
      tracker.setNormCount(static_cast<int>(std::ceil(ls->half_width_voxels())) - 1);
      tracker.normalize();
      tracker.prune();
    }
    const openvdb::FloatGrid& g = vdb_grid(*w.solid);
    auto gacc = g.getConstAccessor();
    auto racc = ref->getConstAccessor();
    // The reference starts from the trimmed first-order grid, the warp iterates before trimming: voxels the
    // first-order step clamped to the background (the band's outer layer) are iterated in the warp only, which
    // reaches one voxel further in per iteration. Within 1.5 voxels of the zero set the two must be the same.
    std::size_t near = 0, mismatched = 0, grad_n = 0;
    double near_max = 0.0, grad_w = 0.0, grad_r = 0.0;
    auto grad_error = [&](auto& acc, const openvdb::Coord& c) {
      const double gx = acc.getValue(c.offsetBy(1, 0, 0)) - acc.getValue(c.offsetBy(-1, 0, 0));
      const double gy = acc.getValue(c.offsetBy(0, 1, 0)) - acc.getValue(c.offsetBy(0, -1, 0));
      const double gz = acc.getValue(c.offsetBy(0, 0, 1)) - acc.getValue(c.offsetBy(0, 0, -1));
      return std::abs(std::sqrt(gx * gx + gy * gy + gz * gz) / (2 * h) - 1.0);
    };
    for (auto it = ref->cbeginValueOn(); it; ++it) {
      const openvdb::Coord c = it.getCoord();
      if (std::abs(*it) < 1.5 * h) {
        mismatched += !gacc.isValueOn(c);
        near_max = std::max(near_max, double(std::abs(gacc.getValue(c) - *it)));
        ++near;
      }
      if (std::abs(*it) < g.background() - 1.5 * h) {
        grad_w += grad_error(gacc, c);
        grad_r += grad_error(racc, c);
        ++grad_n;
      }
    }
    for (auto it = g.cbeginValueOn(); it; ++it) mismatched += std::abs(*it) < 1.5 * h && !racc.isValueOn(it.getCoord());
    INFO("active " << w.target_active_voxels << " / reference " << ref->activeVoxelCount() << ", mismatched "
                   << mismatched << ", max |difference| near the zero set " << near_max / h << " voxels, mean |1 - |grad|| "
                   << grad_w / grad_n << " / reference " << grad_r / grad_n);
    REQUIRE(near > 1000);
    constexpr double kSameArithmetic = 1e-6;  // voxels: the same float operations in the same order
    CHECK(near_max <= kSameArithmetic * h);
    CHECK(mismatched == 0);
    constexpr double kGradSlack = 2e-3;  // the outer layer's extra iterations change |grad| a little
    CHECK(grad_w / grad_n <= grad_r / grad_n + kGradSlack);
    // Volumes agree to far below the quadrature's own estimate.
    const MassProperties mw = w.solid->mass_properties(DeformationStack(), MassOptions());
    const MassProperties mr = make_vdb_solid(ref)->mass_properties(DeformationStack(), MassOptions());
    CHECK(std::abs(mw.volume - mr.volume) <= 1e-5 * mr.volume);
    if (s == 0) {
      const double exact = 4.0 / 3.0 * kPi * std::pow(kRadius, 3) * A.determinant();
      CHECK(std::abs(mw.volume - exact) <= mw.error_estimate * exact);
    }
  }
}

// The one contract of operations on deformed solids (ffd/solids/core/validity.hpp, docs/design.md §5): the warp
// and the mass properties of every kind refuse a stack certify_for does not certify valid for the solid, with its
// message, unless the caller says it has certified (assume_valid), which is also how a folded map is measured.
TEST_CASE("vdb and implicit: warp and mass refuse a stack not certified valid for the solid", "[solids][vdb][contract]") {
  LevelSetOptions lo;
  lo.voxel_size = 0.05;
  const auto ls = implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(0.8)), lo);
  const ImplicitSolid imp(ImplicitShape::sphere(0.8));
  DeformationStack folded;
  folded.push_back(std::make_unique<BernsteinStage>(
      ffd::test::folded_lattice(Frame(Vec3(-1, -1, -1), 2.0 * Mat3::Identity()), {3, 3, 3}, 1, 1, 10.0).lattice));
  DeformationStack crossing;  // a global affine stage whose box the sphere crosses
  Mat3 A = Mat3::Identity();
  A(0, 1) = 0.2;
  crossing.push_back(std::make_unique<BernsteinStage>(
      ffd::test::affine_lattice(Frame(Vec3(-0.5, -0.5, -0.5), Mat3::Identity()), {2, 2, 2}, A, Vec3(0.1, 0, 0))));
  REQUIRE(crossing.stage(0).is_global());
  for (const DeformationStack* stack : {&folded, &crossing}) {
    const std::string expected = certify_for(*stack, ls.get()).message(*stack);
    INFO(expected);
    REQUIRE_FALSE(expected.empty());
    try {
      (void)warp_level_set(*ls, *stack);
      FAIL("warp_level_set accepted the stack");
    } catch (const InvalidDeformation& e) {
      CHECK(std::string(e.what()) == expected);
      CHECK_FALSE(e.validity().valid());
    }
    CHECK_THROWS_AS(ls->mass_properties(*stack, MassOptions()), InvalidDeformation);
    CHECK_THROWS_AS(imp.mass_properties(*stack, MassOptions()), InvalidDeformation);
  }
  CHECK(certify_for(crossing, ls.get()).message(crossing).find("crosses the box") != std::string::npos);
  // A caller that has certified (or measures a folded map on purpose) says so.
  MassOptions assume;
  assume.assume_valid = true;
  CHECK(std::isfinite(ls->mass_properties(folded, assume).volume));
}
