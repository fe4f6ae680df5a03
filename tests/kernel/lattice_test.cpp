// Tests of BernsteinLattice, LatticeBinding and BernsteinStage (kernel/stages/bernstein) against the naive
// triple-sum reference (tests/support/reference_ffd): identity and linear precision, affine exactness,
// forward map (single, batch double/float, binding), derivatives vs the reference and central
// differences, det J as a Bernstein polynomial, rest layers / continuity, and argument checking.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::Degree;
using ffd::kernel::Frame;
using ffd::kernel::InvalidArgument;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Forward map rounding: a convex combination of control points (error ~ depth * eps * max|P|) after the
// local coordinates M^-1 (x - X0) (error ~ eps cond(M) |x - X0|, amplified by |J|). With frames of
// condition number up to ~30 and |J| up to ~3, 1e-13 of the coordinate scale (~450 eps) covers both with
// margin; a wrong basis or index is >= 1e-3 of the scale.
constexpr double kMapRel = 1e-13;
// The float path rounds inputs, local coordinates and bases to float (eps_f = 1.2e-7); measured errors
// are ~4 eps_f of the scale, so 40 eps_f keeps a tenfold margin.
constexpr double kFloatRel = 5e-6;
// Derivatives are differences of control points times the degree: relative to degree * scale * |M^-1|
// (measured ~3e-16; 2e-14 is a ~60x margin).
constexpr double kDerivRel = 2e-14;
// Central differences with step h = 1e-5 of the box: truncation h^2 |F'''| / 6 and rounding eps |F| / h
// are both <= 1e-8 of the Jacobian's scale for degrees <= 6 and displacements <= a cell.
constexpr double kFdStepRel = 1e-5;
constexpr double kFdRel = 1e-6;
// det J from the Bernstein product net vs the cofactor det of the reference Jacobian: three products of
// differences, summed over up to 36^3 coefficients; relative to (||J||_F + 1)^3 (measured ~1e-15).
constexpr double kDetRel = 1e-13;
// Affine reproduction: "exact" up to the rounding of the convex combination; relative 1e-13.
constexpr double kAffineRel = 1e-13;
// Keep test points this far (stu) from the faces where a global lattice jumps, so a one-ulp difference
// in the inside test cannot flip a point between the two branches.
constexpr double kFaceGap = 1e-6;
// The float path computes stu in float (error ~1e-6 of the box for coordinates ~10x the box size): a
// float point closer than this to a face may legitimately land on the other side of it, where a global
// lattice jumps, so float comparisons skip such points.
constexpr double kFloatFaceGap = 1e-4;

bool near_face(const ReferenceLattice& ref, const Vec3& x, double gap) {
  const Vec3 stu = ref.local(x);
  for (int a = 0; a < 3; ++a) {
    if (std::abs(stu[a]) < gap || std::abs(stu[a] - 1.0) < gap) return true;
  }
  return false;
}

// Coordinate scale of a lattice: the largest control point or corner coordinate plus the diameter.
double coordinate_scale(const BernsteinLattice& lat) {
  double s = lat.frame().origin().norm();
  for (const Vec3& p : lat.control_points()) s = std::max(s, p.norm());
  return s + lat.diameter();
}

int max_degree(const BernsteinLattice& lat) {
  return std::max({lat.degree()[0], lat.degree()[1], lat.degree()[2]});
}

Vec3 stu_inside(Rng& rng, double gap) {
  return Vec3(ffd::test::uniform(rng, gap, 1.0 - gap), ffd::test::uniform(rng, gap, 1.0 - gap),
              ffd::test::uniform(rng, gap, 1.0 - gap));
}

// Random lattice of one of three kinds: global, local with 1 rest layer, local with 2 rest layers.
BernsteinLattice random_kind(Rng& rng, int kind, const Degree& d, double fraction) {
  const Frame frame = ffd::test::random_frame(rng);
  const ffd::test::FaceLayers layers = ffd::test::uniform_layers(kind);
  if (!ffd::test::rest_layers_feasible(d, layers)) return ffd::test::random_global_lattice(rng, frame, d, fraction);
  return ffd::test::displaced_lattice(rng, frame, d, fraction, layers);
}

// Mixed batch: 3/4 inside (away from faces), 1/4 outside.
std::vector<Vec3> mixed_points(Rng& rng, const Frame& frame, std::size_t n) {
  std::vector<Vec3> pts(n);
  for (std::size_t q = 0; q < n; ++q) {
    pts[q] = q % 4 == 3 ? ffd::test::random_point_outside_box(rng, frame) : frame.to_world(stu_inside(rng, kFaceGap));
  }
  return pts;
}

}  // namespace

TEST_CASE("lattice: undeformed lattice maps every point to itself inside and outside the box", "[kernel][lattice]") {
  Rng rng(201);
  for (int trial = 0; trial < 40; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Degree d = ffd::test::random_degree(rng, 1, trial < 5 ? ffd::kernel::kMaxDegree : 6);
    const BernsteinLattice lat(frame, d);
    const double scale = coordinate_scale(lat);
    const double jscale = scale * max_degree(lat) * frame.inverse_axes().norm();
    // Rest positions are the formula P0 = X0 + (i/l) S + (j/m) T + (k/n) U.
    for (int i = 0; i <= d[0]; ++i) {
      for (int j = 0; j <= d[1]; ++j) {
        for (int k = 0; k <= d[2]; ++k) {
          const Vec3 p0 = frame.origin() + frame.axes() * Vec3(double(i) / d[0], double(j) / d[1], double(k) / d[2]);
          REQUIRE((lat.control_point(i, j, k) - p0).norm() <= kMapRel * scale);
          REQUIRE((lat.rest_position(i, j, k) - p0).norm() <= kMapRel * scale);
          REQUIRE(lat.displacement(i, j, k).norm() <= kMapRel * scale);
        }
      }
    }
    const std::vector<Vec3> pts = mixed_points(rng, frame, 200);
    std::vector<double> batch(3 * pts.size());
    for (std::size_t q = 0; q < pts.size(); ++q) {
      for (int c = 0; c < 3; ++c) batch[3 * q + c] = pts[q][c];
    }
    lat.map(batch.data(), batch.data(), pts.size());
    for (std::size_t q = 0; q < pts.size(); ++q) {
      const Vec3& x = pts[q];
      INFO("trial " << trial << " x " << x.transpose() << " stu " << frame.to_local(x).transpose());
      REQUIRE((lat.map(x) - x).norm() <= kMapRel * scale);
      REQUIRE((Vec3(batch[3 * q], batch[3 * q + 1], batch[3 * q + 2]) - x).norm() <= kMapRel * scale);
      REQUIRE((lat.jacobian(x) - Mat3::Identity()).norm() <= kDerivRel * jscale);
      REQUIRE(std::abs(lat.det_jacobian(x) - 1.0) <= 3.0 * kDerivRel * jscale);
    }
    // Outside the box the map is exactly the identity (not merely close).
    for (int q = 0; q < 50; ++q) {
      const Vec3 x = ffd::test::random_point_outside_box(rng, frame);
      REQUIRE(lat.map(x) == x);
      REQUIRE(lat.jacobian(x) == Mat3::Identity());
    }
    const ffd::kernel::RestLayers layers = lat.rest_layers();
    for (int f = 0; f < 6; ++f) CHECK(layers.layers[f] >= 2);
    CHECK(layers.is_local());
    Mat3 A;
    Vec3 b;
    lat.affine_part(A, b);
    CHECK((A - Mat3::Identity()).norm() <= kAffineRel * 100.0);
    CHECK(b.norm() <= kAffineRel * 100.0 * scale);
  }
}

TEST_CASE("lattice: affine lattice reproduces the affine map and its Jacobian", "[kernel][lattice]") {
  Rng rng(202);
  for (int trial = 0; trial < 40; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Degree d = ffd::test::random_degree(rng, 1, 6);
    Mat3 A;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) A(r, c) = (r == c ? 1.0 : 0.0) + ffd::test::uniform(rng, -0.6, 0.6);
    }
    const Vec3 b(ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2));
    const BernsteinLattice lat = ffd::test::affine_lattice(frame, d, A, b);
    const double scale = coordinate_scale(lat) * (1.0 + A.norm());
    const double jac_scale = A.norm() * frame.axes().norm() * frame.inverse_axes().norm();
    for (int q = 0; q < 100; ++q) {
      const Vec3 x = frame.to_world(stu_inside(rng, kFaceGap));
      INFO("trial " << trial << " degree " << d[0] << d[1] << d[2] << " x " << x.transpose());
      REQUIRE((lat.map(x) - (A * x + b)).norm() <= kAffineRel * scale);
      REQUIRE((lat.jacobian(x) - A).norm() <= kAffineRel * max_degree(lat) * jac_scale);
      REQUIRE(std::abs(lat.det_jacobian(x) - A.determinant()) <= kAffineRel * max_degree(lat) * std::pow(jac_scale, 3));
    }
    // det J is the constant det A: every Bernstein coefficient equals it.
    const ffd::kernel::BernsteinPoly3 det = lat.det_jacobian_polynomial();
    for (double c : det.coeffs()) {
      REQUIRE(std::abs(c - A.determinant()) <= 10.0 * kAffineRel * max_degree(lat) * std::pow(jac_scale, 3));
    }
    Mat3 fitted_A;
    Vec3 fitted_b;
    lat.affine_part(fitted_A, fitted_b);
    CHECK((fitted_A - A).norm() <= kAffineRel * 100.0 * jac_scale);
    CHECK((fitted_b - b).norm() <= kAffineRel * 100.0 * scale);
    // Outside the box: still the identity.
    const Vec3 y = ffd::test::random_point_outside_box(rng, frame);
    CHECK(lat.map(y) == y);
  }
}

TEST_CASE("lattice: single and batch forward map match the naive reference", "[kernel][lattice]") {
  Rng rng(203);
  for (int trial = 0; trial < 60; ++trial) {
    const int kind = trial % 3;
    const Degree d = ffd::test::random_degree(rng, 1, trial < 6 ? ffd::kernel::kMaxDegree : 6);
    const BernsteinLattice lat = random_kind(rng, kind, d, ffd::test::uniform(rng, 0.05, 0.5));
    const ReferenceLattice ref(lat);
    const double scale = coordinate_scale(lat);
    // Sizes that exercise vector tails and the parallel split.
    const std::size_t n = std::vector<std::size_t>{0, 1, 7, 17, 64, 1001, 5003}[trial % 7];
    const std::vector<Vec3> pts = mixed_points(rng, lat.frame(), n);
    std::vector<double> in(3 * n), out(3 * n), alias(3 * n);
    std::vector<float> in_f(3 * n), out_f(3 * n);
    for (std::size_t q = 0; q < n; ++q) {
      for (int c = 0; c < 3; ++c) {
        in[3 * q + c] = alias[3 * q + c] = pts[q][c];
        in_f[3 * q + c] = static_cast<float>(pts[q][c]);
      }
    }
    lat.map(in.data(), out.data(), n);
    lat.map(alias.data(), alias.data(), n);
    lat.map(in_f.data(), out_f.data(), n);
    const BernsteinStage stage(lat, "s");
    std::vector<double> out_stage(3 * n);
    stage.map(in.data(), out_stage.data(), n);
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3& x = pts[q];
      const Vec3 expected = ref.map(x);
      INFO("trial " << trial << " kind " << kind << " degree " << d[0] << "," << d[1] << "," << d[2] << " point " << q
                    << " stu " << ref.local(x).transpose());
      REQUIRE((lat.map(x) - expected).norm() <= kMapRel * scale);
      REQUIRE((stage.map(x) - expected).norm() <= kMapRel * scale);
      REQUIRE((Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]) - expected).norm() <= kMapRel * scale);
      REQUIRE((Vec3(alias[3 * q], alias[3 * q + 1], alias[3 * q + 2]) - expected).norm() <= kMapRel * scale);
      REQUIRE((Vec3(out_stage[3 * q], out_stage[3 * q + 1], out_stage[3 * q + 2]) - expected).norm() <=
              kMapRel * scale);
      const Vec3 xf(in_f[3 * q], in_f[3 * q + 1], in_f[3 * q + 2]);
      const Vec3 expected_f = ref.map(xf);
      if (!near_face(ref, xf, kFloatFaceGap)) {
        REQUIRE((Vec3(out_f[3 * q], out_f[3 * q + 1], out_f[3 * q + 2]) - expected_f).norm() <= kFloatRel * scale);
      }
    }
    // map_local is the polynomial at any stu, including outside the cube.
    for (int q = 0; q < 20; ++q) {
      const Vec3 stu(ffd::test::uniform(rng, -0.3, 1.3), ffd::test::uniform(rng, -0.3, 1.3),
                     ffd::test::uniform(rng, -0.3, 1.3));
      REQUIRE((lat.map_local(stu) - ref.map_local(stu)).norm() <= kMapRel * scale * std::pow(1.6, d[0] + d[1] + d[2]));
    }
    // The control net as a Bernstein volume is the same map.
    const ffd::kernel::BernsteinVolume3 vol = lat.as_volume();
    REQUIRE(vol.degree == d);
    const Vec3 stu = ffd::test::random_stu(rng);
    CHECK((ffd::test::reference_volume_evaluate(vol, stu) - ref.map_local(stu)).norm() <= kMapRel * scale);
  }
}

TEST_CASE("lattice: binding re-applies control point edits like the reference", "[kernel][lattice]") {
  Rng rng(204);
  for (int trial = 0; trial < 20; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 1, 6);
    BernsteinLattice lat = random_kind(rng, trial % 3, d, 0.3);
    const std::size_t n = trial % 2 == 0 ? 3001 : 17;
    const std::vector<Vec3> pts = mixed_points(rng, lat.frame(), n);
    std::vector<double> in(3 * n), out(3 * n);
    std::vector<float> in_f(3 * n), out_f(3 * n);
    for (std::size_t q = 0; q < n; ++q) {
      for (int c = 0; c < 3; ++c) {
        in[3 * q + c] = pts[q][c];
        in_f[3 * q + c] = static_cast<float>(pts[q][c]);
      }
    }
    const ffd::kernel::LatticeBinding<double> binding(lat, in.data(), n);
    const ffd::kernel::LatticeBinding<float> binding_f(lat, in_f.data(), n);
    REQUIRE(binding.size() == n);
    for (int edit = 0; edit < 3; ++edit) {
      // Move a few control points (any, including the boundary), then re-apply without re-binding.
      for (int e = 0; e < 4; ++e) {
        const int i = ffd::test::uniform_int(rng, 0, d[0]), j = ffd::test::uniform_int(rng, 0, d[1]),
                  k = ffd::test::uniform_int(rng, 0, d[2]);
        const Vec3 delta(ffd::test::uniform(rng, -0.2, 0.2), ffd::test::uniform(rng, -0.2, 0.2),
                         ffd::test::uniform(rng, -0.2, 0.2));
        lat.set_control_point(i, j, k, lat.control_point(i, j, k) + delta);
      }
      const ReferenceLattice ref(lat);
      const double scale = coordinate_scale(lat);
      binding.apply(lat, out.data());
      binding_f.apply(lat, out_f.data());
      for (std::size_t q = 0; q < n; ++q) {
        INFO("trial " << trial << " edit " << edit << " point " << q);
        REQUIRE((Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]) - ref.map(pts[q])).norm() <= kMapRel * scale);
        const Vec3 xf(in_f[3 * q], in_f[3 * q + 1], in_f[3 * q + 2]);
        if (!near_face(ref, xf, kFloatFaceGap)) {
          REQUIRE((Vec3(out_f[3 * q], out_f[3 * q + 1], out_f[3 * q + 2]) - ref.map(xf)).norm() <=
                  kFloatRel * scale);
        }
      }
    }
    // A lattice with another degree or frame cannot be applied to this binding.
    Degree other = d;
    other[0] += 1;
    CHECK_THROWS_AS(binding.apply(BernsteinLattice(lat.frame(), other), out.data()), InvalidArgument);
    const Frame moved(lat.frame().origin() + Vec3(0.5, 0.0, 0.0), lat.frame().axes());
    CHECK_THROWS_AS(binding.apply(BernsteinLattice(moved, d), out.data()), InvalidArgument);
  }
}

TEST_CASE("lattice: Jacobian matches the reference derivative and central differences", "[kernel][lattice]") {
  Rng rng(205);
  for (int trial = 0; trial < 40; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 1, 6);
    const BernsteinLattice lat = random_kind(rng, trial % 3, d, ffd::test::uniform(rng, 0.05, 0.8));
    const BernsteinStage stage(lat);
    const ReferenceLattice ref(lat);
    const double dscale = coordinate_scale(lat) * max_degree(lat);
    const double jscale = dscale * lat.frame().inverse_axes().norm();
    const double h = kFdStepRel * lat.diameter();
    for (int q = 0; q < 50; ++q) {
      const Vec3 stu = stu_inside(rng, 0.01);
      const Vec3 x = lat.frame().to_world(stu);
      INFO("trial " << trial << " degree " << d[0] << d[1] << d[2] << " stu " << stu.transpose());
      const Mat3 D = lat.local_derivatives(stu);
      REQUIRE((D - ref.local_derivatives(stu)).norm() <= kDerivRel * dscale);
      Vec3 y;
      Mat3 D2;
      lat.map_and_local_derivatives(stu, y, D2);
      REQUIRE((y - ref.map_local(stu)).norm() <= kMapRel * coordinate_scale(lat));
      REQUIRE((D2 - D).norm() <= kDerivRel * dscale);

      const Mat3 J = lat.jacobian(x);
      const Mat3 J_ref = ref.jacobian(x);
      REQUIRE((J - J_ref).norm() <= kDerivRel * jscale);
      REQUIRE(std::abs(lat.det_jacobian(x) - ffd::test::reference_det(J_ref)) <=
              kDetRel * std::pow(J_ref.norm() + 1.0, 3));
      Vec3 ys;
      Mat3 Js;
      stage.map_and_jacobian(x, ys, Js);
      REQUIRE((ys - ref.map(x)).norm() <= kMapRel * coordinate_scale(lat));
      REQUIRE((Js - J_ref).norm() <= kDerivRel * jscale);
      REQUIRE((stage.jacobian(x) - J_ref).norm() <= kDerivRel * jscale);

      // Central differences of the reference map in world space, column by column.
      Mat3 fd;
      for (int c = 0; c < 3; ++c) {
        Vec3 e = Vec3::Zero();
        e[c] = h;
        fd.col(c) = (ref.map(x + e) - ref.map(x - e)) / (2.0 * h);
      }
      REQUIRE((J - fd).norm() <= kFdRel * (J_ref.norm() + 1.0) * max_degree(lat));
    }
    // Outside the box the Jacobian is the identity.
    const Vec3 out = ffd::test::random_point_outside_box(rng, lat.frame());
    REQUIRE(lat.jacobian(out) == Mat3::Identity());
  }
}

TEST_CASE("lattice: det J Bernstein coefficients evaluate to the reference det J", "[kernel][lattice]") {
  Rng rng(206);
  for (int trial = 0; trial < 60; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 1, trial < 4 ? ffd::kernel::kMaxDegree : 5);
    const BernsteinLattice lat = random_kind(rng, trial % 3, d, ffd::test::uniform(rng, 0.05, 1.0));
    const ReferenceLattice ref(lat);
    const ffd::kernel::BernsteinPoly3 det = lat.det_jacobian_polynomial();
    const ffd::kernel::BernsteinPoly3 abs_det = lat.det_jacobian_abs_polynomial();
    REQUIRE(det.degree() == Degree{3 * d[0] - 1, 3 * d[1] - 1, 3 * d[2] - 1});
    REQUIRE(abs_det.degree() == det.degree());
    for (std::size_t c = 0; c < det.coeffs().size(); ++c) {
      REQUIRE(abs_det.coeffs()[c] >= std::abs(det.coeffs()[c]));
    }
    for (int q = 0; q < (trial < 4 ? 5 : 30); ++q) {
      const Vec3 stu = q % 5 == 4 ? Vec3(ffd::test::uniform(rng, -0.2, 1.2), ffd::test::uniform(rng, -0.2, 1.2),
                                         ffd::test::uniform(rng, -0.2, 1.2))
                                  : ffd::test::random_stu(rng);
      const Mat3 J_ref = ref.local_derivatives(stu) * ref.inverse_axes;
      const double expected = ffd::test::reference_det(J_ref);
      const double tol = kDetRel * std::pow(J_ref.norm() + 1.0, 3) * (ffd::test::ReferenceLattice::inside(stu) ? 1.0 : 100.0);
      INFO("trial " << trial << " degree " << d[0] << "," << d[1] << "," << d[2] << " stu " << stu.transpose());
      REQUIRE(std::abs(det.evaluate(stu) - expected) <= tol);
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(det, stu) - expected) <= tol);
    }
  }
}

TEST_CASE("lattice: rest layers give C-1, C0 or C1 per face", "[kernel][lattice]") {
  Rng rng(207);
  int globals = 0, locals = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Half the trials keep a rest layer on every face (local lattices), half may free any face; redraw
    // until every direction has room for a moved layer.
    Degree d;
    ffd::test::FaceLayers want;
    do {
      d = ffd::test::random_degree(rng, 1 + trial % 2, 6);
      for (int f = 0; f < 6; ++f) want[f] = ffd::test::uniform_int(rng, trial % 2, 3);
    } while (!ffd::test::rest_layers_feasible(d, want));
    const BernsteinLattice lat = ffd::test::displaced_lattice(rng, ffd::test::random_frame(rng), d, 0.3, want);
    const ffd::kernel::RestLayers got = lat.rest_layers();
    int min_c = 1;
    for (int f = 0; f < 6; ++f) {
      INFO("trial " << trial << " degree " << d[0] << d[1] << d[2] << " face " << f);
      REQUIRE(got.layers[f] == want[f]);
      const int expected_c = want[f] == 0 ? -1 : (want[f] == 1 ? 0 : 1);
      REQUIRE(got.continuity(static_cast<ffd::kernel::Face>(f)) == expected_c);
      min_c = std::min(min_c, expected_c);
    }
    REQUIRE(got.min_continuity() == min_c);
    REQUIRE(got.is_local() == (min_c >= 0));
    REQUIRE(BernsteinStage(lat).is_global() == (min_c < 0));
    (min_c < 0 ? globals : locals) += 1;
  }
  CHECK(globals > 20);
  CHECK(locals > 20);
  // A displacement of 1e-6 of a cell is motion, not rest (far above the 1e-12 relative tolerance).
  const Frame frame = Frame::axis_aligned(Vec3::Zero(), Vec3(2.0, 1.0, 1.0));
  BernsteinLattice lat(frame, {3, 3, 3});
  lat.set_control_point(3, 1, 1, lat.control_point(3, 1, 1) + Vec3(0.0, 1e-6, 0.0));
  const ffd::kernel::RestLayers layers = lat.rest_layers();
  CHECK(layers.layers[static_cast<int>(ffd::kernel::Face::S1)] == 0);
  CHECK(layers.continuity(ffd::kernel::Face::S1) == -1);
  CHECK(layers.layers[static_cast<int>(ffd::kernel::Face::S0)] == 3);
  CHECK_FALSE(layers.is_local());
}

TEST_CASE("lattice: invalid arguments are rejected with InvalidArgument", "[kernel][lattice]") {
  const Frame frame = Frame::axis_aligned(Vec3::Zero(), Vec3::Ones());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(BernsteinLattice(frame, {0, 3, 3}), InvalidArgument);
  CHECK_THROWS_AS(BernsteinLattice(frame, {3, -1, 3}), InvalidArgument);
  CHECK_THROWS_AS(BernsteinLattice(frame, {3, 3, ffd::kernel::kMaxDegree + 1}), InvalidArgument);
  CHECK_NOTHROW(BernsteinLattice(frame, {ffd::kernel::kMaxDegree, 1, 1}));

  const BernsteinLattice ok(frame, {2, 2, 2});
  std::vector<Vec3> pts = ok.control_points();
  REQUIRE(pts.size() == 27);
  CHECK_NOTHROW(BernsteinLattice(frame, {2, 2, 2}, pts));
  CHECK_THROWS_AS(BernsteinLattice(frame, {2, 2, 2}, std::vector<Vec3>(pts.begin(), pts.end() - 1)), InvalidArgument);
  CHECK_THROWS_AS(BernsteinLattice(frame, {2, 2, 3}, pts), InvalidArgument);
  CHECK_THROWS_AS(BernsteinLattice(frame, {0, 2, 2}, pts), InvalidArgument);
  pts[13] = Vec3(0.5, nan, 0.5);
  CHECK_THROWS_AS(BernsteinLattice(frame, {2, 2, 2}, pts), InvalidArgument);
  pts[13] = Vec3(0.5, inf, 0.5);
  CHECK_THROWS_AS(BernsteinLattice(frame, {2, 2, 2}, pts), InvalidArgument);
  // The message names the control point.
  try {
    pts[13] = Vec3(nan, 0.5, 0.5);
    BernsteinLattice bad(frame, {2, 2, 2}, pts);
    FAIL("no exception for a NaN control point");
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK((what.find("13") != std::string::npos || what.find("1,1,1") != std::string::npos ||
           what.find("1, 1, 1") != std::string::npos || what.find("[1][1][1]") != std::string::npos));
  }
  BernsteinLattice edit(frame, {2, 2, 2});
  CHECK_THROWS_AS(edit.set_control_point(1, 1, 1, Vec3(nan, 0, 0)), InvalidArgument);
  CHECK_THROWS_AS(edit.set_control_point(0, 0, 0, Vec3(0, 0, inf)), InvalidArgument);
  CHECK(edit.control_point(1, 1, 1) == edit.rest_position(1, 1, 1));

  // Degenerate or non-finite frames.
  Mat3 flat;
  flat << 1, 0, 1, 0, 1, 1, 0, 0, 0;  // U = S + T: coplanar axes
  CHECK_THROWS_AS(Frame(Vec3::Zero(), flat), InvalidArgument);
  Mat3 thin = Mat3::Identity();
  thin(2, 2) = 1e-12;  // |det| / (|S||T||U|) = 1e-12 / 1e-12 = 1: a thin but valid box ...
  CHECK_NOTHROW(Frame(Vec3::Zero(), thin));
  Mat3 sliver = Mat3::Identity();
  sliver.col(2) = Vec3(1.0, 1.0, 1e-12);  // ... while an almost coplanar U is degenerate.
  CHECK_THROWS_AS(Frame(Vec3::Zero(), sliver), InvalidArgument);
  CHECK_THROWS_AS(Frame(Vec3::Zero(), Mat3::Zero()), InvalidArgument);
  CHECK_THROWS_AS(Frame(Vec3(nan, 0, 0), Mat3::Identity()), InvalidArgument);
  Mat3 inf_axes = Mat3::Identity();
  inf_axes(1, 1) = inf;
  CHECK_THROWS_AS(Frame(Vec3::Zero(), inf_axes), InvalidArgument);
  CHECK_THROWS_AS(Frame::axis_aligned(Vec3::Zero(), Vec3(1.0, 0.0, 1.0)), InvalidArgument);
  CHECK_THROWS_AS(Frame::axis_aligned(Vec3::Zero(), Vec3(1.0, -1.0, 1.0)), InvalidArgument);
  CHECK_THROWS_AS(Frame::axis_aligned(Vec3::Zero(), Vec3(1.0, nan, 1.0)), InvalidArgument);
}

TEST_CASE("lattice: frame local coordinates, bounds and diameter", "[kernel][lattice]") {
  Rng rng(208);
  for (int trial = 0; trial < 50; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const ReferenceLattice ref(frame.origin(), frame.axes(), {1, 1, 1}, {});
    for (int q = 0; q < 10; ++q) {
      const Vec3 x = ffd::test::random_point_in_box(rng, frame);
      REQUIRE((frame.to_local(x) - ref.local(x)).norm() <= 1e-13 * 30.0);
      REQUIRE((frame.to_world(frame.to_local(x)) - x).norm() <= kMapRel * (x.norm() + ref.diameter()));
    }
    REQUIRE(std::abs(frame.diameter() - ref.diameter()) <= 1e-14 * ref.diameter());
    REQUIRE(std::abs(frame.det_axes() - frame.axes().determinant()) <= 1e-13 * std::abs(frame.det_axes()));
    const ffd::kernel::Box3 box = frame.bounds();
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner = frame.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
      REQUIRE(box.contains(corner));
    }
    // The AABB is tight: each face touches a corner.
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner = frame.origin() + frame.axes() * Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      lo = lo.cwiseMin(corner);
      hi = hi.cwiseMax(corner);
    }
    REQUIRE((box.lo - lo).norm() <= 1e-14 * ref.diameter() * 10);
    REQUIRE((box.hi - hi).norm() <= 1e-14 * ref.diameter() * 10);
  }
}

TEST_CASE("lattice: BernsteinStage exposes the lattice through the stage interface", "[kernel][lattice]") {
  Rng rng(209);
  const Frame frame = ffd::test::random_frame(rng);
  const BernsteinLattice local = ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.2, ffd::test::uniform_layers(1));
  const BernsteinLattice global = ffd::test::random_global_lattice(rng, frame, {2, 3, 4}, 0.2);
  BernsteinStage stage(local, "mouthpiece");
  CHECK(stage.type() == "bernstein");
  CHECK(stage.name() == "mouthpiece");
  CHECK_FALSE(stage.is_global());
  CHECK(stage.diameter() == local.diameter());
  CHECK(stage.region().origin() == frame.origin());
  CHECK(stage.region().axes() == frame.axes());
  REQUIRE(stage.polynomial_piece().has_value());
  CHECK(stage.polynomial_piece()->degree == Degree{3, 3, 3});
  const std::unique_ptr<ffd::kernel::Stage> copy = stage.clone();
  const Vec3 x = ffd::test::random_point_in_box(rng, frame);
  CHECK(copy->map(x) == stage.map(x));
  stage.set_lattice(global);
  CHECK(stage.is_global());
  CHECK(stage.polynomial_piece()->degree == Degree{2, 3, 4});
  CHECK((stage.map(x) - ReferenceLattice(global).map(x)).norm() <= kMapRel * coordinate_scale(global));
  // The clone kept the old lattice.
  CHECK((copy->map(x) - ReferenceLattice(local).map(x)).norm() <= kMapRel * coordinate_scale(local));
}
