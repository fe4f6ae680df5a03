// Mass properties of deformed mesh solids against oracles: closed forms for undeformed and affinely deformed
// boxes, a dense tensor Gauss quadrature over the box solid with the naive reference FFD (independent of the
// mesh path: ∫_B det J, ∫_B F det J, ∫_B F Fᵀ det J), tessellation independence (12 triangles vs 100k), the
// degree-adaptive rule vs the full-degree rule, and the adaptive path for stacks of several stages.
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/quadrature.hpp"
#include "support/mesh_shapes.hpp"
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>


using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::solids::MassOptions;
using ffd::solids::MassProperties;
using ffd::solids::mesh_mass_properties;
using ffd::solids::Moments;
using ffd::solids::TriangleMesh;

namespace {

// Closed forms and the exact path agree to rounding: volume, centroid and inertia relative to their scale.
constexpr double kClosedForm = 1e-12;
// Exact path vs an independent dense Gauss quadrature of the reference FFD (both exact for the polynomial
// integrands; what remains is the rounding of two different summations of ~1e4 terms).
constexpr double kIndependentQuadrature = 1e-10;
// The same solid tessellated with 12 or 100k triangles: both exact, summation rounding over 1e5 terms.
constexpr double kTessellationIndependence = 1e-12;
// Degree-adaptive rules are provably accurate to rounding: agreement with the full-degree rule.
constexpr double kAdaptiveDegree = 1e-13;

DeformationStack one_stage(const BernsteinLattice& l) {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(l));
  return s;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }
double rel(const Vec3& a, const Vec3& b, double scale) { return (a - b).norm() / scale; }
double rel(const Mat3& a, const Mat3& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

// Inertia about the centroid from central second moment C: rho (tr C I - C).
Mat3 inertia_from_central(const Mat3& C, double rho) { return rho * (C.trace() * Mat3::Identity() - C); }

// Dense tensor Gauss–Legendre quadrature over the box [lo, hi] of g(x) = (det J, F det J, F Fᵀ det J) for a
// map given by a callback returning F(x) and J(x). Returns raw moments of the image.
Moments box_moments(const Vec3& lo, const Vec3& hi, int n, const std::function<void(const Vec3&, Vec3&, Mat3&)>& fj) {
  const auto rule = ffd::solids::gauss_jacobi_01(n, 0.0, 0.0);
  Moments m;
  const Vec3 ext = hi - lo;
  const double jac = ext.prod();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 x = lo + Vec3(rule.nodes[i], rule.nodes[j], rule.nodes[k]).cwiseProduct(ext);
        const double w = rule.weights[i] * rule.weights[j] * rule.weights[k] * jac;
        Vec3 y;
        Mat3 J;
        fj(x, y, J);
        const double d = J.determinant() * w;
        m.m0 += d;
        m.m1 += d * y;
        m.m2 += d * y * y.transpose();
      }
  return m;
}

// The naive reference FFD as a map callback (identity outside the closed box).
std::function<void(const Vec3&, Vec3&, Mat3&)> reference_map(const BernsteinLattice& lat) {
  auto ref = std::make_shared<ffd::test::ReferenceLattice>(lat);
  return [ref](const Vec3& x, Vec3& y, Mat3& J) {
    const Vec3 stu = ref->local(x);
    if (!ffd::test::ReferenceLattice::inside(stu)) {
      y = x;
      J = Mat3::Identity();
      return;
    }
    y = ref->map_local(stu);
    J = ref->local_derivatives(stu) * ref->inverse_axes;
  };
}

void check_against(const MassProperties& p, const Moments& ref, double tol) {
  const MassProperties r = ffd::solids::mass_properties_from_moments(ref, p.density);
  const double size = std::cbrt(std::abs(r.volume));
  INFO("volume " << p.volume << " vs " << r.volume);
  CHECK(rel(p.volume, r.volume) <= tol);
  CHECK(rel(p.centroid, r.centroid, size) <= tol);
  INFO("inertia\n" << p.inertia << "\nvs\n" << r.inertia);
  CHECK(rel(p.inertia, r.inertia) <= tol);
}

// A frame around the origin with edge `edge`, rotated by R: the box is centred at `center`.
Frame centred_frame(const Vec3& center, double edge, const Mat3& R) {
  const Mat3 axes = R * (edge * Mat3::Identity());
  return Frame(center - 0.5 * axes * Vec3::Ones(), axes);
}

}  // namespace

TEST_CASE("mesh_mass: undeformed boxes and a box with a cavity give the closed forms", "[solids][mesh_mass]") {
  const Vec3 lo(-1.0, 0.5, 2.0), hi(2.0, 1.5, 4.5);
  const Vec3 e = hi - lo;
  const double rho = 2.7;
  for (int n : {1, 5}) {
    const TriangleMesh box = ffd::solids::box_mesh(lo, hi, n);
    const auto rep = mesh_mass_properties(box, DeformationStack{}, MassOptions{rho});
    const MassProperties& p = rep.properties;
    const double V = e.prod();
    CHECK(rel(p.volume, V) <= kClosedForm);
    CHECK(rel(p.mass, rho * V) <= kClosedForm);
    CHECK(rel(p.centroid, 0.5 * (lo + hi), e.norm()) <= kClosedForm);
    const Mat3 I = (rho * V / 12.0) * Vec3(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                           e.x() * e.x() + e.y() * e.y()).asDiagonal().toDenseMatrix();
    CHECK(rel(p.inertia, I) <= kClosedForm);
    CHECK(p.method == "divergence_theorem_exact_gauss");
    CHECK(p.error_estimate >= 0.0);
    CHECK(p.error_estimate < 1e-13);
    CHECK(rep.exact);
  }
  // Outer box minus a cavity (inner shell wound inward): moments subtract.
  const TriangleMesh hollow = ffd::solids::merge_meshes(ffd::solids::box_mesh({0, 0, 0}, {4, 4, 4}),
                                                        ffd::solids::box_mesh({1, 1, 1}, {2, 3, 2}), true);
  const auto p = mesh_mass_properties(hollow, DeformationStack{}, MassOptions{}).properties;
  CHECK(rel(p.volume, 64.0 - 2.0) <= kClosedForm);
  const Vec3 c = (64.0 * Vec3(2, 2, 2) - 2.0 * Vec3(1.5, 2, 1.5)) / 62.0;
  CHECK(rel(p.centroid, c, 4.0) <= kClosedForm);
}

TEST_CASE("mesh_mass: an affine stack scales the volume by det A and maps centroid and inertia exactly",
          "[solids][mesh_mass]") {
  ffd::test::Rng rng(20240611);
  for (int trial = 0; trial < 6; ++trial) {
    const Mat3 R = ffd::test::random_rotation(rng);
    Mat3 A = ffd::test::random_rotation(rng) * Vec3(ffd::test::uniform(rng, 0.5, 2.0), ffd::test::uniform(rng, 0.5, 2.0),
                                                   ffd::test::uniform(rng, 0.5, 2.0)).asDiagonal();
    A(0, 1) += ffd::test::uniform(rng, -0.3, 0.3);
    if (A.determinant() < 0) A.col(0) *= -1.0;
    const Vec3 b(ffd::test::uniform(rng, -3, 3), ffd::test::uniform(rng, -3, 3), ffd::test::uniform(rng, -3, 3));
    const ffd::kernel::Degree deg = trial % 2 ? ffd::kernel::Degree{1, 1, 1} : ffd::kernel::Degree{3, 2, 3};
    const Frame frame = centred_frame(Vec3(0.2, -0.1, 0.3), 7.0, R);
    const auto stack = one_stage(ffd::test::affine_lattice(frame, deg, A, b));
    const TriangleMesh solid = ffd::solids::box_mesh({-1.0, -1.2, -0.8}, {1.5, 1.0, 1.3}, 1 + trial % 3);
    const auto src = mesh_mass_properties(solid, DeformationStack{}, MassOptions{}).properties;
    const auto def = mesh_mass_properties(solid, stack, MassOptions{}).properties;
    INFO("trial " << trial);
    const double detA = A.determinant();
    CHECK(rel(def.volume, detA * src.volume) <= kClosedForm);
    CHECK(rel(def.centroid, A * src.centroid + b, std::cbrt(def.volume)) <= kClosedForm);
    // Central second moment C = tr(I)/2 Id - I for density 1; it maps as det(A) A C Aᵀ.
    const Mat3 C = 0.5 * src.inertia.trace() * Mat3::Identity() - src.inertia;
    const Mat3 Cd = detA * A * C * A.transpose();
    CHECK(rel(def.inertia, inertia_from_central(Cd, 1.0)) <= kClosedForm);
    CHECK(def.error_estimate < 1e-12);
  }
}

TEST_CASE("mesh_mass: random tricubic lattices agree with a dense Gauss quadrature of the reference FFD",
          "[solids][mesh_mass]") {
  ffd::test::Rng rng(7771);
  SECTION("box solid inside a rotated local lattice") {
    for (int trial = 0; trial < 4; ++trial) {
      const Frame frame = centred_frame(Vec3(0.1, 0.2, -0.3), 5.0, ffd::test::random_rotation(rng));
      const auto lat = ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.35, ffd::test::uniform_layers(1));
      const Vec3 lo(-1.1, -0.9, -1.0), hi(1.2, 1.0, 0.9);
      const TriangleMesh solid = ffd::solids::box_mesh(lo, hi, 1);
      const auto p = mesh_mass_properties(solid, one_stage(lat), MassOptions{}).properties;
      // In x the integrands are polynomials of total degree <= 42: 22 Gauss points per axis are exact.
      const Moments ref = box_moments(lo, hi, 24, reference_map(lat));
      INFO("trial " << trial);
      check_against(p, ref, kIndependentQuadrature);
      CHECK(p.method == "divergence_theorem_exact_gauss");
    }
  }
  SECTION("box solid crossing the faces of an axis-aligned local lattice (split along the box faces)") {
    for (int trial = 0; trial < 4; ++trial) {
      const Frame frame = Frame::axis_aligned(Vec3(-0.6, -0.5, -0.7), Vec3(0.8, 0.9, 0.6));
      const auto lat = ffd::test::displaced_lattice(rng, frame, {3, 2, 3}, 0.3, ffd::test::uniform_layers(1));
      const Vec3 lo(-1.0, -0.2, -1.1), hi(0.3, 1.4, 0.2);
      const TriangleMesh solid = ffd::solids::box_mesh(lo, hi, 2);
      const auto p = mesh_mass_properties(solid, one_stage(lat), MassOptions{}).properties;
      // Reference: the solid box cut by the lattice box planes into sub-boxes, each polynomial (or identity).
      std::vector<double> cuts[3];
      for (int d = 0; d < 3; ++d) {
        cuts[d] = {lo[d], hi[d]};
        for (double c : {frame.origin()[d], frame.origin()[d] + frame.axes()(d, d)})
          if (c > lo[d] && c < hi[d]) cuts[d].push_back(c);
        std::sort(cuts[d].begin(), cuts[d].end());
      }
      Moments ref;
      for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i)
        for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j)
          for (std::size_t k = 0; k + 1 < cuts[2].size(); ++k)
            ref += box_moments(Vec3(cuts[0][i], cuts[1][j], cuts[2][k]), Vec3(cuts[0][i + 1], cuts[1][j + 1], cuts[2][k + 1]),
                               24, reference_map(lat));
      INFO("trial " << trial);
      check_against(p, ref, kIndependentQuadrature);
    }
  }
}

TEST_CASE("mesh_mass: a 12-triangle cube and a 100k-triangle cube give the same deformed mass properties",
          "[solids][mesh_mass]") {
  ffd::test::Rng rng(99);
  const Frame frame = centred_frame(Vec3(0.0, 0.0, 0.0), 4.0, ffd::test::random_rotation(rng));
  const auto stack = one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.4, ffd::test::uniform_layers(1)));
  for (const Vec3& lo : {Vec3(-1, -1, -1), Vec3(-0.5, -0.3, 0.4)}) {
    // The second cube sticks out of the lattice's (rotated) box: split along its faces.
    const Vec3 hi = lo + Vec3(2.0, 1.7, 1.9);
    const auto coarse = mesh_mass_properties(ffd::solids::box_mesh(lo, hi, 1), stack, MassOptions{});
    const auto fine = mesh_mass_properties(ffd::solids::box_mesh(lo, hi, 91), stack, MassOptions{});
    REQUIRE(fine.triangles == 12u * 91u * 91u);
    const auto& a = coarse.properties;
    const auto& b = fine.properties;
    INFO("coarse " << a.volume << " fine " << b.volume);
    CHECK(rel(a.volume, b.volume) <= kTessellationIndependence);
    CHECK(rel(a.centroid, b.centroid, std::cbrt(b.volume)) <= kTessellationIndependence);
    CHECK(rel(a.inertia, b.inertia) <= kTessellationIndependence);
    CHECK(coarse.max_rule_degree > fine.max_rule_degree);  // big triangles need the full degree, small ones less
  }
}

TEST_CASE("mesh_mass: degree-adaptive rules agree with the full-degree rule at fewer points", "[solids][mesh_mass]") {
  ffd::test::Rng rng(4242);
  const Frame frame = centred_frame(Vec3(0.1, 0.0, 0.0), 3.0, ffd::test::random_rotation(rng));
  const auto stack = one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.4, ffd::test::uniform_layers(1)));
  const TriangleMesh sphere = ffd::solids::sphere_mesh(Vec3(0.2, -0.1, 0.1), 1.2, 4);
  ffd::solids::MeshMassTuning full;
  full.adapt_degree = false;
  const auto a = mesh_mass_properties(sphere, stack, MassOptions{});
  const auto b = mesh_mass_properties(sphere, stack, MassOptions{}, full);
  CHECK(rel(a.properties.volume, b.properties.volume) <= kAdaptiveDegree);
  CHECK(rel(a.properties.centroid, b.properties.centroid, 1.0) <= kAdaptiveDegree);
  CHECK(rel(a.properties.inertia, b.properties.inertia) <= kAdaptiveDegree);
  INFO("points adaptive " << a.quadrature_points << " full " << b.quadrature_points);
  CHECK(a.quadrature_points * 4 < b.quadrature_points);
}

TEST_CASE("mesh_mass: stacks of several stages use adaptive subdivision with an honest estimate",
          "[solids][mesh_mass]") {
  ffd::test::Rng rng(31337);
  for (int trial = 0; trial < 3; ++trial) {
    const Frame f1 = centred_frame(Vec3(0, 0, 0), 6.0, ffd::test::random_rotation(rng));
    const Frame f2 = centred_frame(Vec3(0.1, 0.1, 0), 8.0, ffd::test::random_rotation(rng));
    const auto l1 = ffd::test::random_global_lattice(rng, f1, {1, 1, 1}, 0.15);
    const auto l2 = ffd::test::random_global_lattice(rng, f2, {1, 1, 1}, 0.15);
    DeformationStack stack;
    stack.push_back(std::make_unique<BernsteinStage>(l1));
    stack.push_back(std::make_unique<BernsteinStage>(l2));
    const Vec3 lo(-1.0, -1.1, -0.9), hi(1.1, 0.9, 1.0);
    const auto rep = mesh_mass_properties(ffd::solids::box_mesh(lo, hi, 1), stack, MassOptions{});
    // Reference: composition by the chain rule of the reference FFD; total degree <= 42 in x.
    auto m1 = reference_map(l1), m2 = reference_map(l2);
    const Moments ref = box_moments(lo, hi, 24, [&](const Vec3& x, Vec3& y, Mat3& J) {
      Vec3 y1;
      Mat3 J1, J2;
      m1(x, y1, J1);
      m2(y1, y, J2);
      J = J2 * J1;
    });
    const auto& p = rep.properties;
    INFO("trial " << trial << " estimate " << p.error_estimate);
    CHECK(p.method == "divergence_theorem_adaptive");
    CHECK_FALSE(rep.exact);
    CHECK(p.error_estimate <= MassOptions{}.relative_tolerance);
    check_against(p, ref, kIndependentQuadrature);
  }
}

TEST_CASE("mesh_mass: a later local stage whose box cuts the solid (a kink) gets an honest estimate",
          "[solids][mesh_mass]") {
  // Stage 0 acts on x < 0, stage 1 on x > 0.2: the box faces of stage 1 lie where stage 0 is the identity, so
  // the reference can split the solid box along planes and stay exact on every piece.
  ffd::test::Rng rng(1234);
  const Frame f0 = Frame::axis_aligned(Vec3(-1.6, -1.3, -1.2), Vec3(0.0, 1.3, 1.2));
  const Frame f1 = Frame::axis_aligned(Vec3(0.2, -0.6, -0.5), Vec3(1.6, 0.7, 0.6));
  const auto l0 = ffd::test::displaced_lattice(rng, f0, {3, 3, 3}, 0.3, ffd::test::uniform_layers(1));
  const auto l1 = ffd::test::displaced_lattice(rng, f1, {2, 2, 2}, 0.3, ffd::test::uniform_layers(1));
  DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(l0));
  stack.push_back(std::make_unique<BernsteinStage>(l1));
  const Vec3 lo(-1.0, -1.0, -0.9), hi(1.2, 0.9, 1.0);
  const auto rep = mesh_mass_properties(ffd::solids::box_mesh(lo, hi, 2), stack, MassOptions{});
  auto m0 = reference_map(l0), m1 = reference_map(l1);
  std::vector<double> cuts[3];
  for (int d = 0; d < 3; ++d) {
    cuts[d] = {lo[d], hi[d]};
    for (const Frame* f : {&f0, &f1})
      for (double c : {f->origin()[d], f->origin()[d] + f->axes()(d, d)})
        if (c > lo[d] && c < hi[d]) cuts[d].push_back(c);
    std::sort(cuts[d].begin(), cuts[d].end());
  }
  Moments ref;
  for (std::size_t i = 0; i + 1 < cuts[0].size(); ++i)
    for (std::size_t j = 0; j + 1 < cuts[1].size(); ++j)
      for (std::size_t k = 0; k + 1 < cuts[2].size(); ++k)
        ref += box_moments(Vec3(cuts[0][i], cuts[1][j], cuts[2][k]), Vec3(cuts[0][i + 1], cuts[1][j + 1], cuts[2][k + 1]), 24,
                           [&](const Vec3& x, Vec3& y, Mat3& J) {
                             Vec3 y0;
                             Mat3 J0, J1;
                             m0(x, y0, J0);
                             m1(y0, y, J1);
                             J = J1 * J0;
                           });
  const double err = rel(rep.properties.volume, ref.m0);
  INFO("relative volume error " << err << ", estimate " << rep.properties.error_estimate);
  CHECK(rep.properties.method == "divergence_theorem_adaptive");
  // Honest: the estimate is not smaller than the error it describes (with room for rounding).
  CHECK(err <= rep.properties.error_estimate + 1e-13);
  // A C0 kink across big triangles converges slowly (subdivision to the depth limit): a loose bound on the
  // estimate itself, so a broken refinement (estimate of the unrefined rule, ~1e-4 here) still fails.
  constexpr double kKinkAccuracy = 1e-5;
  CHECK(rep.properties.error_estimate < kKinkAccuracy);
}

TEST_CASE("mesh_mass: density scales mass and inertia, bad options throw", "[solids][mesh_mass]") {
  const TriangleMesh box = ffd::solids::box_mesh({0, 0, 0}, {1, 2, 3});
  const auto a = mesh_mass_properties(box, DeformationStack{}, MassOptions{1.0}).properties;
  const auto b = mesh_mass_properties(box, DeformationStack{}, MassOptions{7.5}).properties;
  CHECK(rel(b.mass, 7.5 * a.mass) <= kClosedForm);
  CHECK(rel(b.inertia, 7.5 * a.inertia) <= kClosedForm);
  CHECK(rel(b.volume, a.volume) <= kClosedForm);
  CHECK_THROWS_AS(mesh_mass_properties(box, DeformationStack{}, MassOptions{0.0}), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(mesh_mass_properties(TriangleMesh{}, DeformationStack{}, MassOptions{}), ffd::kernel::InvalidArgument);
  MassOptions cancel;
  cancel.progress = [](double) { return false; };
  CHECK_THROWS_AS(mesh_mass_properties(ffd::solids::sphere_mesh({0, 0, 0}, 1, 5), DeformationStack{}, cancel),
                  ffd::solids::Cancelled);
}

namespace {

// The bits of a result: volume, centroid, the six distinct inertia entries, the error estimate.
std::vector<double> result_bits(const ffd::solids::MeshMassReport& rep) {
  const MassProperties& p = rep.properties;
  return {p.volume,        p.centroid.x(),   p.centroid.y(),   p.centroid.z(),   p.inertia(0, 0),
          p.inertia(1, 1), p.inertia(2, 2),  p.inertia(0, 1),  p.inertia(0, 2),  p.inertia(1, 2),
          p.error_estimate};
}

void check_pinned(const ffd::solids::MeshMassReport& rep, const std::vector<double>& pinned) {
  const std::vector<double> got = result_bits(rep);
  REQUIRE(got.size() == pinned.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", got[i]);
    INFO("value " << i << " = " << buf);
    CHECK(got[i] == pinned[i]);
  }
}

}  // namespace

// Regression pins: the exact doubles of these solids (a refactoring must keep every bit; the closed-form tests above
// only bound the error). Set when the mass code was one file; the exact path's values moved in the last bits (below
// 1e-17 absolute, under one ulp of the inertia's scale) when it took the stage's own control net instead of
// interpolating the map at Chebyshev nodes, whose rounding those bits were. The adaptive path's did not move.
// Both moved again in the last bits (below 1e-16 relative) when the exact path's integrand moved into the evaluation
// core (8 partial sums per moment in a new order, the same on AVX2 and AVX-512: tests/kernel/simd_test.cpp) and the
// degree-1 map of the adaptive path's global trilinear stages took the full contraction instead of the displacement
// form. The pins hold on the fused multiply-add targets (AVX2, AVX-512); SSE4 and the baseline round differently.
TEST_CASE("mesh_mass: pinned results of the exact and adaptive paths", "[solids][mesh_mass][pinned]") {
  SECTION("exact path: a box crossing the faces of a local tricubic lattice") {
    ffd::test::Rng rng(7771);
    const Frame frame = Frame::axis_aligned(Vec3(-0.6, -0.5, -0.7), Vec3(0.8, 0.9, 0.6));
    const auto lat = ffd::test::displaced_lattice(rng, frame, {3, 2, 3}, 0.3, ffd::test::uniform_layers(1));
    const auto rep = mesh_mass_properties(ffd::solids::box_mesh({-1.0, -0.2, -1.1}, {0.3, 1.4, 0.2}, 2),
                                          one_stage(lat), MassOptions{});
    REQUIRE(rep.exact);
    check_pinned(rep, {0x1.58e403eefc5cp+1, -0x1.68851ef32f28dp-2, 0x1.33fd1c86d42efp-1, -0x1.cd172227314ep-2,
                          0x1.e8ed93e8dead6p-1, 0x1.84115b0fc469ap-1, 0x1.e711f92aaf438p-1, -0x1.10727012f5fbep-9,
                          0x1.83ade5b95adfcp-11, -0x1.772b34bd8364bp-13, 0x1.0275c88a1e20cp-48});
  }
  SECTION("exact path, degree-adaptive rules: a sphere inside a rotated local tricubic lattice") {
    ffd::test::Rng rng(4242);
    const Frame frame = centred_frame(Vec3(0.1, 0.0, 0.0), 3.0, ffd::test::random_rotation(rng));
    const auto stack = one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.4, ffd::test::uniform_layers(1)));
    // 320 triangles: one TBB chunk, so the summation order (and every bit) is fixed.
    const auto rep = mesh_mass_properties(ffd::solids::sphere_mesh(Vec3(0.2, -0.1, 0.1), 1.2, 2), stack, MassOptions{});
    REQUIRE(rep.exact);
    check_pinned(rep, {0x1.c1d9e934fae3bp+2, 0x1.a91e47918b6e9p-3, -0x1.625b74a4b24bap-4, 0x1.208e79dd12cf3p-3,
                          0x1.00892c11efadap+2, 0x1.f988940becee1p+1, 0x1.fa59e92b66464p+1, 0x1.478f2e2bded05p-8,
                          0x1.32b7d6b4a2b34p-6, 0x1.2478e7b4ebf7p-6, 0x1.8ceb434cf4cfep-48});
  }
  SECTION("adaptive path: two global trilinear stages") {
    ffd::test::Rng rng(31337);
    const Frame f1 = centred_frame(Vec3(0, 0, 0), 6.0, ffd::test::random_rotation(rng));
    const Frame f2 = centred_frame(Vec3(0.1, 0.1, 0), 8.0, ffd::test::random_rotation(rng));
    DeformationStack stack;
    stack.push_back(std::make_unique<BernsteinStage>(ffd::test::random_global_lattice(rng, f1, {1, 1, 1}, 0.15)));
    stack.push_back(std::make_unique<BernsteinStage>(ffd::test::random_global_lattice(rng, f2, {1, 1, 1}, 0.15)));
    const auto rep = mesh_mass_properties(ffd::solids::box_mesh({-1.0, -1.1, -0.9}, {1.1, 0.9, 1.0}, 1), stack,
                                          MassOptions{});
    REQUIRE_FALSE(rep.exact);
    check_pinned(rep, {0x1.05a0e40be82b2p+3, 0x1.44f2a19468401p-2, 0x1.911d59af85fap-4, -0x1.54b37fac16707p-4,
                          0x1.64067c56bc286p+2, 0x1.5d484ba0b17dp+2, 0x1.686cfd44c099ep+2, -0x1.af541c307e3dap-3,
                          -0x1.7fc1e78823a6dp-6, -0x1.4cfbdffde87d2p-4, 0x1.97fdda05ccc85p-48});
  }
}

namespace {

// A Bernstein stage that does not hand over its control net (as a stage type without one): the exact path then
// recovers the net from the map.
class NetlessStage final : public ffd::kernel::Stage {
 public:
  explicit NetlessStage(const BernsteinLattice& l) : s_(l) {}
  std::string_view type() const override { return s_.type(); }
  const std::string& name() const override { return s_.name(); }
  Vec3 map(const Vec3& x) const override { return s_.map(x); }
  void map(const double* in, double* out, std::size_t n) const override { s_.map(in, out, n); }
  Mat3 jacobian(const Vec3& x) const override { return s_.jacobian(x); }
  ffd::kernel::InverseResult inverse(const Vec3& y, const ffd::kernel::InverseOptions& o = {}) const override {
    return s_.inverse(y, o);
  }
  std::vector<Vec3> all_preimages(const Vec3& y, const ffd::kernel::InverseOptions& o = {}) const override {
    return s_.all_preimages(y, o);
  }
  ffd::kernel::ValidityReport certify(const ffd::kernel::CertifyOptions& o = {}) const override { return s_.certify(o); }
  bool is_global() const override { return s_.is_global(); }
  Frame region() const override { return s_.region(); }
  double lipschitz_bound() const override { return s_.lipschitz_bound(); }
  std::optional<ffd::kernel::PolynomialPiece> polynomial_piece() const override {
    auto piece = s_.polynomial_piece();
    piece->net.clear();
    return piece;
  }
  std::unique_ptr<ffd::kernel::Stage> clone() const override { return std::make_unique<NetlessStage>(*this); }

 private:
  BernsteinStage s_;
};

}  // namespace

TEST_CASE("mesh_mass: the stage's own control net and the net recovered from its map agree",
          "[solids][mesh_mass]") {
  ffd::test::Rng rng(4242);
  const Frame frame = centred_frame(Vec3(0.1, 0.0, 0.0), 3.0, ffd::test::random_rotation(rng));
  const auto lat = ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.4, ffd::test::uniform_layers(1));
  REQUIRE(BernsteinStage(lat).polynomial_piece()->net == lat.control_points());
  DeformationStack netless;
  netless.push_back(std::make_unique<NetlessStage>(lat));
  REQUIRE(netless.stage(0).polynomial_piece()->net.empty());
  for (const TriangleMesh& mesh : {ffd::solids::sphere_mesh(Vec3(0.2, -0.1, 0.1), 1.2, 3),
                                   ffd::solids::box_mesh({-0.4, -0.3, -0.5}, {2.0, 1.7, 1.9}, 2)}) {
    const auto a = mesh_mass_properties(mesh, one_stage(lat), MassOptions{});
    const auto b = mesh_mass_properties(mesh, netless, MassOptions{});
    REQUIRE(a.exact);
    REQUIRE(b.exact);
    CHECK(rel(a.properties.volume, b.properties.volume) <= kClosedForm);
    CHECK(rel(a.properties.centroid, b.properties.centroid, 1.0) <= kClosedForm);
    CHECK(rel(a.properties.inertia, b.properties.inertia) <= kClosedForm);
  }
}

// The one contract of operations on deformed solids (ffd/solids/core/validity.hpp, docs/design.md §5).
TEST_CASE("mesh_mass: a stack not certified valid for the mesh is refused, unless the caller says it certified",
          "[solids][mesh_mass][contract]") {
  const TriangleMesh sphere = ffd::solids::sphere_mesh({0, 0, 0}, 0.8, 2);
  const auto folded = one_stage(
      ffd::test::folded_lattice(Frame(Vec3(-1, -1, -1), 2.0 * Mat3::Identity()), {3, 3, 3}, 1, 1, 10.0).lattice);
  Mat3 A = Mat3::Identity();
  A(0, 1) = 0.2;
  const auto crossing = one_stage(ffd::test::affine_lattice(Frame(Vec3(-0.5, -0.5, -0.5), Mat3::Identity()), {2, 2, 2},
                                                            A, Vec3(0.1, 0, 0)));
  REQUIRE(crossing.stage(0).is_global());
  ffd::solids::HullCover sphere_cover;
  sphere_cover.mesh = &sphere;
  for (const DeformationStack* stack : {&folded, &crossing}) {
    const std::string expected = ffd::solids::certify_for(*stack, sphere_cover).message(*stack);
    INFO(expected);
    REQUIRE_FALSE(expected.empty());
    try {
      (void)mesh_mass_properties(sphere, *stack, MassOptions{});
      FAIL("mesh_mass_properties accepted the stack");
    } catch (const ffd::solids::InvalidDeformation& e) {
      CHECK(std::string(e.what()) == expected);
      CHECK_FALSE(e.validity().valid());
    }
    CHECK_THROWS_AS(ffd::solids::MeshSolid(sphere).mass_properties(*stack, MassOptions{}),
                    ffd::solids::InvalidDeformation);
    // Measured anyway when the caller says so (the integrals describe no solid).
    MassOptions assume;
    assume.assume_valid = true;
    CHECK(std::isfinite(mesh_mass_properties(sphere, *stack, assume).properties.volume));
  }
}
