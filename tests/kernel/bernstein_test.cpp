// Tests of the Bernstein bases and tensor Bernstein polynomials (kernel/bernstein.hpp) against the literal
// formulas of tests/support/reference_ffd: partition of unity, closed form, derivatives (analytic and
// central differences), and BernsteinPoly3 / BernsteinVolume3 evaluate, product, elevation, sum, split and
// hull bounds checked by direct evaluation.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/bernstein/basis.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace {

using ffd::kernel::BernsteinPoly3;
using ffd::kernel::BernsteinVolume3;
using ffd::kernel::Degree;
using ffd::kernel::kMaxDegree;
using ffd::kernel::Vec3;
using ffd::test::Rng;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A degree-n basis value is a sum/product chain of about 2n roundings of magnitude <= 1: 8n eps is ample
// and still far below any real mistake (a wrong term is O(1e-2) or larger).
double basis_tolerance(int n) { return 8.0 * (n + 1) * kEps; }
// A derivative is n times a difference of degree n-1 values (each term of the closed form is <= n too):
// 2n times the basis tolerance.
double derivative_tolerance(int n) { return 16.0 * n * (n + 1) * kEps; }
// Central differences with step h: truncation h^2/6 |B'''| with |B'''| <= 8 n^3 (third differences of
// degree n-3 values), plus the basis rounding divided by h.
constexpr double kFdStep = 1e-5;
double fd_tolerance(int n) { return 2.0 * kFdStep * kFdStep * n * n * n + 2.0 * basis_tolerance(n) / kFdStep; }
// Tensor polynomial evaluation is backward stable: error <= O(total degree) eps * max|c|. Products and
// splits add a few more roundings per coefficient. 1e-12 relative leaves a factor of ~50 over the
// worst case measured (degree 35 products) and is still far below a wrong coefficient's effect.
constexpr double kPolyRel = 1e-12;

BernsteinPoly3 random_poly(Rng& rng, const Degree& d) {
  BernsteinPoly3 p(d);
  for (double& c : p.coeffs()) c = ffd::test::uniform(rng, -1.0, 1.0);
  return p;
}

Vec3 random_stu_wide(Rng& rng) {
  // The polynomial extends beyond the cube: test a little outside too.
  return Vec3(ffd::test::uniform(rng, -0.3, 1.3), ffd::test::uniform(rng, -0.3, 1.3),
              ffd::test::uniform(rng, -0.3, 1.3));
}

// |p| on [-0.3, 1.3]^3 is at most max|c| * (sum_i |B_i(t)|)^3 <= max|c| * 1.6^{a+b+c}.
double eval_scale(const BernsteinPoly3& p) {
  const Degree& d = p.degree();
  return p.max_abs_coefficient() * std::pow(1.6, d[0] + d[1] + d[2]) + 1e-300;
}

}  // namespace

TEST_CASE("bernstein: basis is a non-negative partition of unity", "[kernel][bernstein]") {
  Rng rng(101);
  std::vector<double> b(kMaxDegree + 1);
  for (int n = 1; n <= kMaxDegree; ++n) {
    for (int q = 0; q <= 200; ++q) {
      const double t = q < 100 ? q / 99.0 : ffd::test::uniform(rng, 0.0, 1.0);
      ffd::kernel::bernstein_basis(n, t, b.data());
      double sum = 0.0;
      for (int i = 0; i <= n; ++i) {
        CHECK(b[i] >= 0.0);
        sum += b[i];
      }
      REQUIRE(std::abs(sum - 1.0) <= basis_tolerance(n));
    }
    // Outside [0,1] the identity (t + (1-t))^n = 1 still holds.
    for (double t : {-0.5, 1.5}) {
      ffd::kernel::bernstein_basis(n, t, b.data());
      double sum = 0.0;
      for (int i = 0; i <= n; ++i) sum += b[i];
      CHECK(std::abs(sum - 1.0) <= basis_tolerance(n) * std::pow(2.0, n));
    }
  }
}

TEST_CASE("bernstein: basis equals the closed form C(n,i) t^i (1-t)^(n-i)", "[kernel][bernstein]") {
  Rng rng(102);
  std::vector<double> b(kMaxDegree + 1);
  for (int n = 1; n <= kMaxDegree; ++n) {
    for (int q = 0; q < 100; ++q) {
      const double t = ffd::test::uniform(rng, -0.2, 1.2);
      ffd::kernel::bernstein_basis(n, t, b.data());
      for (int i = 0; i <= n; ++i) {
        INFO("n=" << n << " i=" << i << " t=" << t);
        REQUIRE(std::abs(b[i] - ffd::test::reference_bernstein(n, i, t)) <= basis_tolerance(n) * std::pow(2.0, n));
      }
    }
  }
  // float instantiation agrees to float precision.
  std::vector<float> bf(kMaxDegree + 1);
  for (int n = 1; n <= kMaxDegree; ++n) {
    const float t = 0.3f;
    ffd::kernel::bernstein_basis(n, t, bf.data());
    for (int i = 0; i <= n; ++i) {
      CHECK(std::abs(bf[i] - ffd::test::reference_bernstein(n, i, 0.3f)) <=
            8.0 * (n + 1) * std::numeric_limits<float>::epsilon());
    }
  }
}

TEST_CASE("bernstein: derivative matches the analytic derivative and central differences", "[kernel][bernstein]") {
  Rng rng(103);
  std::vector<double> b(kMaxDegree + 1), db(kMaxDegree + 1), plus(kMaxDegree + 1), minus(kMaxDegree + 1),
      plain(kMaxDegree + 1);
  for (int n = 1; n <= kMaxDegree; ++n) {
    for (int q = 0; q < 100; ++q) {
      const double t = ffd::test::uniform(rng, 0.0, 1.0);
      ffd::kernel::bernstein_basis_and_derivative(n, t, b.data(), db.data());
      ffd::kernel::bernstein_basis(n, t, plain.data());
      ffd::kernel::bernstein_basis(n, t + kFdStep, plus.data());
      ffd::kernel::bernstein_basis(n, t - kFdStep, minus.data());
      for (int i = 0; i <= n; ++i) {
        INFO("n=" << n << " i=" << i << " t=" << t);
        REQUIRE(std::abs(b[i] - plain[i]) <= basis_tolerance(n));
        REQUIRE(std::abs(db[i] - ffd::test::reference_bernstein_derivative(n, i, t)) <= derivative_tolerance(n));
        REQUIRE(std::abs(db[i] - (plus[i] - minus[i]) / (2.0 * kFdStep)) <= fd_tolerance(n));
      }
    }
  }
}

TEST_CASE("bernstein: binomial coefficients", "[kernel][bernstein]") {
  for (int n = 0; n <= 60; ++n) {
    for (int k = -1; k <= n + 1; ++k) {
      INFO("n=" << n << " k=" << k);
      // The reference is the exact integer rounded once. Below 2^53 (every C(n,k) with n <= 56) a double
      // holds it exactly, so equality is required; above, allow 2 ulps of accumulated rounding.
      const double expected = ffd::test::reference_binomial(n, k);
      if (n <= 56) {
        REQUIRE(ffd::kernel::binomial(n, k) == expected);
      } else {
        REQUIRE(std::abs(ffd::kernel::binomial(n, k) - expected) <= expected * 4.0 * kEps);
      }
    }
  }
  CHECK(ffd::kernel::binomial(5, 2) == 10.0);
  CHECK(ffd::kernel::binomial(35, 17) == 4537567650.0);
}

TEST_CASE("bernstein: BernsteinPoly3 evaluates the triple sum", "[kernel][bernstein]") {
  Rng rng(104);
  for (int trial = 0; trial < 60; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 0, 9);
    const BernsteinPoly3 p = random_poly(rng, d);
    REQUIRE(p.coeffs().size() == static_cast<std::size_t>((d[0] + 1) * (d[1] + 1) * (d[2] + 1)));
    for (int q = 0; q < 20; ++q) {
      const Vec3 stu = random_stu_wide(rng);
      INFO("degree " << d[0] << "," << d[1] << "," << d[2] << " stu " << stu.transpose());
      REQUIRE(std::abs(p.evaluate(stu) - ffd::test::reference_poly_evaluate(p, stu)) <= kPolyRel * eval_scale(p));
    }
    // Corner coefficients are values, and every value on the cube lies in the coefficient hull.
    for (int c = 0; c < 8; ++c) {
      const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
      CHECK(std::abs(p.corner(ci, cj, ck) - ffd::test::reference_poly_evaluate(p, Vec3(ci, cj, ck))) <=
            kPolyRel * eval_scale(p));
    }
    for (int q = 0; q < 20; ++q) {
      const double v = p.evaluate(ffd::test::random_stu(rng));
      CHECK(v >= p.min_coefficient() - kPolyRel);
      CHECK(v <= p.max_coefficient() + kPolyRel);
    }
    double mn = p.coeffs()[0], mx = p.coeffs()[0], ma = 0.0;
    for (double c : p.coeffs()) {
      mn = std::min(mn, c);
      mx = std::max(mx, c);
      ma = std::max(ma, std::abs(c));
    }
    CHECK(p.min_coefficient() == mn);
    CHECK(p.max_coefficient() == mx);
    CHECK(p.max_abs_coefficient() == ma);
  }
}

TEST_CASE("bernstein: BernsteinPoly3 product, elevation, sum and scaling match direct evaluation",
          "[kernel][bernstein]") {
  Rng rng(105);
  for (int trial = 0; trial < 40; ++trial) {
    const Degree da = ffd::test::random_degree(rng, 0, 8);
    const Degree db = ffd::test::random_degree(rng, 0, 8);
    const BernsteinPoly3 a = random_poly(rng, da);
    const BernsteinPoly3 b = random_poly(rng, db);
    const BernsteinPoly3 ab = BernsteinPoly3::product(a, b);
    const Degree target{da[0] + ffd::test::uniform_int(rng, 0, 3), da[1] + ffd::test::uniform_int(rng, 0, 3),
                        da[2] + ffd::test::uniform_int(rng, 0, 3)};
    const BernsteinPoly3 ae = a.elevated(target);
    const BernsteinPoly3 sum = BernsteinPoly3::sum(a, b);
    const double factor = ffd::test::uniform(rng, -3.0, 3.0);
    const BernsteinPoly3 scaled = a.scaled(factor);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(ab.degree()[c] == da[c] + db[c]);
      REQUIRE(ae.degree()[c] == target[c]);
      REQUIRE(sum.degree()[c] == std::max(da[c], db[c]));
    }
    for (int q = 0; q < 20; ++q) {
      const Vec3 stu = random_stu_wide(rng);
      const double va = ffd::test::reference_poly_evaluate(a, stu);
      const double vb = ffd::test::reference_poly_evaluate(b, stu);
      INFO("degrees " << da[0] << da[1] << da[2] << " x " << db[0] << db[1] << db[2] << " stu " << stu.transpose());
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(ab, stu) - va * vb) <=
              kPolyRel * eval_scale(a) * eval_scale(b));
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(ae, stu) - va) <= kPolyRel * eval_scale(a));
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(sum, stu) - (va + vb)) <=
              kPolyRel * (eval_scale(a) + eval_scale(b)));
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(scaled, stu) - factor * va) <=
              kPolyRel * std::abs(factor) * eval_scale(a));
    }
  }
}

TEST_CASE("bernstein: de Casteljau split reparametrises each half", "[kernel][bernstein]") {
  Rng rng(106);
  for (int trial = 0; trial < 60; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 0, 9);
    const BernsteinPoly3 p = random_poly(rng, d);
    const int dir = ffd::test::uniform_int(rng, 0, 2);
    const double tau = trial % 2 == 0 ? 0.5 : ffd::test::uniform(rng, 0.05, 0.95);
    const auto halves = p.split(dir, tau);
    REQUIRE(halves.first.degree() == d);
    REQUIRE(halves.second.degree() == d);
    for (int q = 0; q < 20; ++q) {
      const Vec3 local = ffd::test::random_stu(rng);
      Vec3 lo = local, hi = local;
      lo[dir] = tau * local[dir];
      hi[dir] = tau + (1.0 - tau) * local[dir];
      INFO("dir " << dir << " tau " << tau << " stu " << local.transpose());
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(halves.first, local) -
                       ffd::test::reference_poly_evaluate(p, lo)) <= kPolyRel * eval_scale(p));
      REQUIRE(std::abs(ffd::test::reference_poly_evaluate(halves.second, local) -
                       ffd::test::reference_poly_evaluate(p, hi)) <= kPolyRel * eval_scale(p));
    }
  }
}

TEST_CASE("bernstein: BernsteinVolume3 evaluate, split and hull bounds", "[kernel][bernstein]") {
  Rng rng(107);
  for (int trial = 0; trial < 40; ++trial) {
    BernsteinVolume3 v;
    v.degree = ffd::test::random_degree(rng, 1, 6);
    v.points.resize(static_cast<std::size_t>((v.degree[0] + 1) * (v.degree[1] + 1) * (v.degree[2] + 1)));
    double scale = 0.0;
    for (Vec3& p : v.points) {
      p = Vec3(ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2), ffd::test::uniform(rng, -2, 2));
      scale = std::max(scale, p.cwiseAbs().maxCoeff());
    }
    const int dir = ffd::test::uniform_int(rng, 0, 2);
    const double tau = trial % 2 == 0 ? 0.5 : ffd::test::uniform(rng, 0.1, 0.9);
    const auto halves = v.split(dir, tau);
    const ffd::kernel::Box3 hull = v.hull_bounds();
    for (int q = 0; q < 30; ++q) {
      const Vec3 stu = ffd::test::random_stu(rng);
      const Vec3 value = ffd::test::reference_volume_evaluate(v, stu);
      REQUIRE((v.evaluate(stu) - value).norm() <= kPolyRel * scale);
      // Convex-hull property: every value on the cube lies in the control points' AABB.
      const Vec3 slack = Vec3::Constant(kPolyRel * scale);
      REQUIRE((value.array() >= (hull.lo - slack).array()).all());
      REQUIRE((value.array() <= (hull.hi + slack).array()).all());
      Vec3 lo = stu, hi = stu;
      lo[dir] = tau * stu[dir];
      hi[dir] = tau + (1.0 - tau) * stu[dir];
      REQUIRE((ffd::test::reference_volume_evaluate(halves.first, stu) - ffd::test::reference_volume_evaluate(v, lo))
                  .norm() <= kPolyRel * scale);
      REQUIRE(
          (ffd::test::reference_volume_evaluate(halves.second, stu) - ffd::test::reference_volume_evaluate(v, hi))
              .norm() <= kPolyRel * scale);
    }
  }
}
