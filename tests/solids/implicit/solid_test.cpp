// Implicit solids: primitive distances against closed forms, the Lipschitz bound every primitive promises,
// CSG, deep expressions without recursion, classification directly and through a stack, and mass properties
// by adaptive quadrature against closed-form volumes, centroids and inertia (also under affine maps, where
// the image of a sphere is an ellipsoid of volume 4/3 pi r^3 det A).
#include "ffd/solids/implicit/solid.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::solids::CsgOperation;
using ffd::solids::ImplicitFunction;
using ffd::solids::ImplicitShape;
using ffd::solids::ImplicitSolid;
using ffd::solids::MassOptions;
using ffd::solids::PointClass;
using ffd::solids::RigidTransform;

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 random_vec(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return Vec3(u(rng), u(rng), u(rng));
}

// Exact distance to an axis-aligned box of half extents h (independent formula: nearest point by clamping,
// inside: distance to the nearest face).
double box_distance(const Vec3& p, const Vec3& h) {
  const Vec3 a = p.cwiseAbs();
  if ((a.array() <= h.array()).all()) return -(h - a).minCoeff();
  return (a - a.cwiseMin(h)).norm();
}

std::vector<ImplicitShape> all_primitives() {
  return {ImplicitShape::sphere(1.3),
          ImplicitShape::box(Vec3(1.0, 0.5, 0.7)),
          ImplicitShape::rounded_box(Vec3(1.0, 0.5, 0.7), 0.2),
          ImplicitShape::superellipsoid(Vec3(1.2, 0.6, 0.5), 4.0),
          ImplicitShape::superellipsoid(Vec3(1.2, 0.6, 0.5), 1.3),
          ImplicitShape::cylinder(0.6, 0.9),
          ImplicitShape::capsule(0.4, 0.8),
          ImplicitShape::torus(1.0, 0.3)};
}

/// Empty stack plus an affine global lattice x -> A x + b on a box that contains `bounds` strictly.
DeformationStack affine_stack(const Mat3& A, const Vec3& b, const ffd::kernel::Box3& bounds) {
  const Vec3 pad = Vec3::Constant(0.25 * bounds.diagonal());
  const Frame frame = Frame::axis_aligned(bounds.lo - pad, bounds.hi + pad);
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(ffd::test::affine_lattice(frame, {2, 2, 2}, A, b), "affine"));
  return s;
}

}  // namespace

TEST_CASE("implicit: primitive values are the closed-form signed distances", "[solids][implicit]") {
  std::mt19937_64 rng(11);
  const ImplicitFunction sphere(ImplicitShape::sphere(1.5));
  const Vec3 h(1.0, 0.5, 0.7);
  const ImplicitFunction box(ImplicitShape::box(h));
  const ImplicitFunction capsule(ImplicitShape::capsule(0.4, 0.8));
  const ImplicitFunction torus(ImplicitShape::torus(1.0, 0.3));
  const ImplicitFunction cyl(ImplicitShape::cylinder(0.6, 0.9));
  constexpr double kExact = 1e-12;  // formulas are a few flops; only rounding separates them
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p = random_vec(rng, -2.5, 2.5);
    CHECK(sphere.value(p) == Approx(p.norm() - 1.5).margin(kExact));
    CHECK(box.value(p) == Approx(box_distance(p, h)).margin(kExact));
    const Vec3 axis_point(0, 0, std::clamp(p.z(), -0.8, 0.8));
    CHECK(capsule.value(p) == Approx((p - axis_point).norm() - 0.4).margin(kExact));
    const double rho = std::hypot(p.x(), p.y());
    CHECK(torus.value(p) == Approx(std::hypot(rho - 1.0, p.z()) - 0.3).margin(kExact));
    // Cylinder = box in (rho, z) coordinates (the third half extent is large enough never to matter).
    CHECK(cyl.value(p) == Approx(box_distance(Vec3(rho, p.z(), 0.0), Vec3(0.6, 0.9, 10.0))).margin(kExact));
  }
}

TEST_CASE("implicit: every primitive and CSG result is 1-Lipschitz and vanishes on its surface", "[solids][implicit]") {
  std::mt19937_64 rng(12);
  auto shapes = all_primitives();
  shapes.push_back(ImplicitShape::combine(CsgOperation::Difference,
                                          {ImplicitShape::box(Vec3(1, 1, 1)), ImplicitShape::sphere(1.2)}));
  shapes.push_back(ImplicitShape::combine(
      CsgOperation::Union, {ImplicitShape::torus(1.0, 0.3).placed(RigidTransform::rotate(Vec3(1, 2, 3), 40)),
                            ImplicitShape::capsule(0.3, 1.0).placed(RigidTransform::translate(Vec3(0.5, 0, 0)))}));
  constexpr double kRounding = 1e-12;  // slack for the rounding of the two evaluations
  for (const auto& s : shapes) {
    const ImplicitFunction f(s);
    for (int i = 0; i < 3000; ++i) {
      const Vec3 p = random_vec(rng, -2.0, 2.0);
      const Vec3 q = p + random_vec(rng, -0.3, 0.3);
      REQUIRE(std::abs(f.value(p) - f.value(q)) <= (p - q).norm() * (1.0 + kRounding) + kRounding);
    }
    // Bounds contain the solid: no inside point outside them.
    const auto b = f.bounds();
    for (int i = 0; i < 3000; ++i) {
      const Vec3 p = random_vec(rng, -3.0, 3.0);
      if (f.value(p) < 0.0) REQUIRE(b.contains(p));
    }
    for (const Vec3& p : ffd::solids::implicit_surface_samples(f, 32)) REQUIRE(std::abs(f.value(p)) < 1e-9);
  }
}

TEST_CASE("implicit: placement moves the shape rigidly", "[solids][implicit]") {
  const RigidTransform T = RigidTransform::translate(Vec3(1, -2, 3)) * RigidTransform::rotate(Vec3(0, 1, 1), 33.0);
  const ImplicitShape base = ImplicitShape::rounded_box(Vec3(1.0, 0.5, 0.3), 0.1);
  const ImplicitFunction f0(base), f1(base.placed(T));
  std::mt19937_64 rng(3);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p = random_vec(rng, -2, 2);
    CHECK(f1.value(T.to_world(p)) == Approx(f0.value(p)).margin(1e-12));
  }
  // Placing twice composes into one placement.
  const ImplicitShape twice = base.placed(T).placed(T);
  CHECK(twice.program().size() == 3);
  const ImplicitFunction f2(twice);
  CHECK(f2.value((T * T).to_world(Vec3(0.2, 0.1, 0.0))) == Approx(f0.value(Vec3(0.2, 0.1, 0.0))).margin(1e-12));
}

TEST_CASE("implicit: a very deep CSG expression is built, evaluated and destroyed without recursion",
          "[solids][implicit]") {
  constexpr int kDepth = 200000;  // far beyond what recursive evaluation survives on an 8 MiB stack
  ImplicitShape s = ImplicitShape::sphere(0.5);
  for (int i = 1; i < kDepth; ++i) {
    std::vector<ImplicitShape> ops;
    ops.push_back(std::move(s));
    ops.push_back(ImplicitShape::sphere(0.5).placed(RigidTransform::translate(Vec3(1e-5 * i, 0, 0))));
    s = ImplicitShape::combine(CsgOperation::Union, std::move(ops));
    if (i % 2 == 0) s = std::move(s).placed(RigidTransform::translate(Vec3(0, 0, 0)));
  }
  REQUIRE(s.depth() >= kDepth - 1);
  const ImplicitFunction f(std::move(s));
  CHECK(f.value(Vec3(0, 0, 0)) == Approx(-0.5));
  CHECK(f.value(Vec3(1e-5 * (kDepth - 1) + 0.5, 0, 0)) == Approx(0.0).margin(1e-12));
}

TEST_CASE("implicit: malformed programs and bad sizes are refused", "[solids][implicit]") {
  using ffd::kernel::InvalidArgument;
  CHECK_THROWS_AS(ImplicitShape::sphere(-1.0), InvalidArgument);
  CHECK_THROWS_AS(ImplicitShape::rounded_box(Vec3(1, 1, 0.1), 0.2), InvalidArgument);
  CHECK_THROWS_AS(ImplicitShape::torus(1.0, 1.5), InvalidArgument);
  CHECK_THROWS_AS(ImplicitShape::superellipsoid(Vec3(1, 1, 1), 0.5), InvalidArgument);
  CHECK_THROWS_AS(ImplicitShape::combine(CsgOperation::Union, {}), InvalidArgument);
  ffd::solids::ImplicitInstruction op;
  op.code = ffd::solids::ImplicitInstruction::Code::Operation;
  op.arity = 2;
  std::vector<ffd::solids::ImplicitInstruction> prog = ImplicitShape::sphere(1).program();
  prog.push_back(op);
  CHECK_THROWS_AS(ImplicitShape::from_program(prog), InvalidArgument);
  CHECK_THROWS_AS(RigidTransform(2.0 * Mat3::Identity(), Vec3::Zero()), InvalidArgument);
}

TEST_CASE("implicit: volumes of primitives match closed forms", "[solids][implicit][mass]") {
  struct Case {
    ImplicitShape shape;
    double volume;
  };
  const double a = 1.0, b = 0.5, c = 0.7, r = 0.2;
  const double A = 2 * (a - r), B = 2 * (b - r), C = 2 * (c - r);
  const double e = 4.0;
  const double g = std::tgamma(1.0 + 1.0 / e);
  std::vector<Case> cases = {
      {ImplicitShape::sphere(1.3), 4.0 / 3.0 * kPi * std::pow(1.3, 3)},
      {ImplicitShape::box(Vec3(a, b, c)), 8 * a * b * c},
      {ImplicitShape::rounded_box(Vec3(a, b, c), r),
       A * B * C + 2 * r * (A * B + B * C + C * A) + kPi * r * r * (A + B + C) + 4.0 / 3.0 * kPi * r * r * r},
      {ImplicitShape::superellipsoid(Vec3(1.2, 0.6, 0.5), e), 8 * 1.2 * 0.6 * 0.5 * g * g * g / std::tgamma(1.0 + 3.0 / e)},
      {ImplicitShape::cylinder(0.6, 0.9), kPi * 0.36 * 1.8},
      {ImplicitShape::capsule(0.4, 0.8), kPi * 0.16 * 1.6 + 4.0 / 3.0 * kPi * 0.064},
      {ImplicitShape::torus(1.0, 0.3), 2 * kPi * kPi * 1.0 * 0.09},
  };
  // The adaptive rule runs to an estimated 1e-6 relative by default.
  constexpr double kVolumeTolerance = 1e-6;
  for (auto& cs : cases) {
    const ImplicitSolid solid(cs.shape.placed(RigidTransform::translate(Vec3(0.3, -0.2, 0.1)) *
                                              RigidTransform::rotate(Vec3(1, 1, 0), 20)));
    ffd::solids::ImplicitQuadratureReport rep;
    const auto mp = solid.mass_properties(DeformationStack(), MassOptions(), &rep);
    INFO(ffd::solids::to_string(cs.shape.program()[0].primitive) << " cells " << rep.cells_evaluated << " est "
                                                                  << mp.error_estimate);
    CHECK(mp.volume == Approx(cs.volume).epsilon(kVolumeTolerance));
    // The estimate is honest: it bounds the true error.
    CHECK(std::abs(mp.volume - cs.volume) <= mp.error_estimate * cs.volume);
    CHECK((mp.centroid - Vec3(0.3, -0.2, 0.1)).norm() < 1e-6);
  }
}

TEST_CASE("implicit: sphere under an affine stack has volume 4/3 pi r^3 det A, exact centroid and inertia",
          "[solids][implicit][mass]") {
  std::mt19937_64 rng(5);
  const double radius = 2.0;
  const Vec3 centre(0.5, -1.0, 2.0);
  const ImplicitSolid sphere(ImplicitShape::sphere(radius).placed(RigidTransform::translate(centre)));
  Mat3 A;
  A << 1.2, 0.3, -0.1, 0.05, 0.8, 0.2, 0.1, -0.15, 1.1;
  const Vec3 b(0.3, 0.2, -0.4);
  const DeformationStack stack = affine_stack(A, b, sphere.bounds());
  const auto mp = sphere.mass_properties(stack, MassOptions());
  const double v0 = 4.0 / 3.0 * kPi * std::pow(radius, 3);
  const double exact = v0 * A.determinant();
  constexpr double kIssueTarget = 1e-3;  // issue 4: within 0.1%
  constexpr double kAchieved = 1e-6;     // what the default tolerance (1e-6 estimated) delivers
  CHECK(std::abs(mp.volume - exact) <= kIssueTarget * exact);
  CHECK(std::abs(mp.volume - exact) <= kAchieved * exact);
  CHECK((mp.centroid - (A * centre + b)).norm() < 1e-6 * radius);
  // Central second moment of the ellipsoid: A (r^2/5 V0 I) A^T det A; inertia = tr(C) I - C.
  const Mat3 C = A * (radius * radius / 5.0 * v0 * Mat3::Identity()) * A.transpose() * A.determinant();
  const Mat3 I = C.trace() * Mat3::Identity() - C;
  CHECK((mp.inertia - I).norm() < 1e-6 * I.norm());
  CHECK(mp.error_estimate < 1e-6);
  CHECK(std::abs(mp.volume - exact) <= mp.error_estimate * exact);
}

TEST_CASE("implicit: CSG volumes (disjoint union, shell, lens) match closed forms", "[solids][implicit][mass]") {
  const auto sphere_at = [](double r, const Vec3& c) { return ImplicitShape::sphere(r).placed(RigidTransform::translate(c)); };
  const double r = 1.0, d = 1.2;  // two unit spheres, centres d apart: lens volume pi (4r + d)(2r - d)^2 / 12
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  const double ball = 4.0 / 3.0 * kPi;
  struct Case {
    ImplicitShape s;
    double v;
  };
  std::vector<Case> cases = {
      {ImplicitShape::combine(CsgOperation::Union, {sphere_at(1, Vec3(0, 0, 0)), sphere_at(1, Vec3(3, 0, 0))}), 2 * ball},
      {ImplicitShape::combine(CsgOperation::Difference, {sphere_at(1, Vec3(0, 0, 0)), sphere_at(0.6, Vec3(0, 0, 0))}),
       ball * (1 - 0.216)},
      {ImplicitShape::combine(CsgOperation::Intersection, {sphere_at(1, Vec3(0, 0, 0)), sphere_at(1, Vec3(d, 0, 0))}), lens},
      {ImplicitShape::combine(CsgOperation::Union, {sphere_at(1, Vec3(0, 0, 0)), sphere_at(1, Vec3(d, 0, 0))}),
       2 * ball - lens},
  };
  constexpr double kCsgTolerance = 1e-5;  // creases (lens rim) converge more slowly than smooth surfaces
  for (auto& c : cases) {
    const ImplicitSolid s(c.s);
    const auto mp = s.mass_properties(DeformationStack(), MassOptions());
    CHECK(mp.volume == Approx(c.v).epsilon(kCsgTolerance));
    CHECK(std::abs(mp.volume - c.v) <= mp.error_estimate * c.v);
  }
}

TEST_CASE("implicit: classification through a random local stack equals classification of the preimage",
          "[solids][implicit]") {
  ffd::test::Rng rng(21);
  const ImplicitSolid solid(ImplicitShape::rounded_box(Vec3(1.0, 0.6, 0.4), 0.15));
  const Frame frame = Frame::axis_aligned(Vec3(-0.5, -1.0, -1.0), Vec3(1.5, 1.0, 1.0));
  DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(
      ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.25, ffd::test::uniform_layers(1)), "local"));
  const std::size_t n = 20000;
  std::vector<double> x(3 * n), y(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p(ffd::test::uniform(rng, -1.3, 1.3), ffd::test::uniform(rng, -0.9, 0.9), ffd::test::uniform(rng, -0.7, 0.7));
    for (int c = 0; c < 3; ++c) x[3 * i + c] = p[c];
  }
  stack.map(x.data(), y.data(), n);
  std::vector<PointClass> direct(n), deformed(n);
  solid.classify(x.data(), n, 0.0, direct.data());
  solid.classify_deformed(stack, y.data(), n, 0.0, deformed.data());
  std::size_t disagree = 0;
  for (std::size_t i = 0; i < n; ++i) disagree += direct[i] != deformed[i];
  // Only points within the inverse's residual of the surface may differ.
  CHECK(disagree <= 2);
  // A band in the deformed space: points classified boundary have a small deformed distance.
  solid.classify_deformed(stack, y.data(), n, 0.05, deformed.data());
  for (std::size_t i = 0; i < n; ++i) {
    if (deformed[i] == PointClass::Boundary) {
      const Vec3 q(y[3 * i], y[3 * i + 1], y[3 * i + 2]);
      CHECK(std::abs(solid.deformed_distance(stack, q)) <= 0.05 + 1e-12);
    }
  }
}
