// Naive reference FFD (see reference_ffd.hpp): literal Bernstein formulas, triple sums, cofactor
// determinants and an adjugate inverse of the frame matrix. Deliberately simple and slow.
#include "support/reference_ffd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace ffd::test {
namespace {

double ipow(double x, int e) {
  double r = 1.0;
  for (int q = 0; q < e; ++q) r *= x;
  return r;
}

// Adjugate / determinant: M^-1 = adj(M) / det(M).
Mat3 reference_inverse(const Mat3& a) {
  Mat3 adj;
  adj(0, 0) = a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1);
  adj(0, 1) = a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2);
  adj(0, 2) = a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1);
  adj(1, 0) = a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2);
  adj(1, 1) = a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0);
  adj(1, 2) = a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2);
  adj(2, 0) = a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0);
  adj(2, 1) = a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1);
  adj(2, 2) = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  return adj / reference_det(a);
}

// B_i^n(t) and its derivative from the closed form with a given C(n,i).
double bernstein_with(double c, int n, int i, double t) { return c * ipow(t, i) * ipow(1.0 - t, n - i); }
double bernstein_derivative_with(double c, int n, int i, double t) {
  // d/dt [t^i (1-t)^(n-i)] = i t^(i-1) (1-t)^(n-i) - (n-i) t^i (1-t)^(n-i-1).
  double d = 0.0;
  if (i > 0) d += i * ipow(t, i - 1) * ipow(1.0 - t, n - i);
  if (n - i > 0) d -= (n - i) * ipow(t, i) * ipow(1.0 - t, n - i - 1);
  return c * d;
}

}  // namespace

double reference_binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  if (n <= 62) {
    // Pascal's triangle in exact integers (C(62,31) < 2^63), rounded once to double.
    std::uint64_t row[63] = {1};
    for (int r = 1; r <= n; ++r) {
      for (int q = r; q > 0; --q) row[q] += row[q - 1];
    }
    return static_cast<double>(row[k]);
  }
  double c = 1.0;
  for (int q = 1; q <= k; ++q) c = c * static_cast<double>(n - k + q) / static_cast<double>(q);
  return std::round(c);
}

double reference_bernstein(int n, int i, double t) {
  if (i < 0 || i > n) return 0.0;
  return bernstein_with(reference_binomial(n, i), n, i, t);
}

double reference_bernstein_derivative(int n, int i, double t) {
  if (i < 0 || i > n) return 0.0;
  return bernstein_derivative_with(reference_binomial(n, i), n, i, t);
}

double reference_det(const Mat3& a) {
  return a(0, 0) * (a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1)) - a(0, 1) * (a(1, 0) * a(2, 2) - a(1, 2) * a(2, 0)) +
         a(0, 2) * (a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0));
}

ReferenceLattice::ReferenceLattice(const kernel::BernsteinLattice& lattice)
    : ReferenceLattice(lattice.frame().origin(), lattice.frame().axes(), lattice.degree(),
                       lattice.control_points()) {}

ReferenceLattice::ReferenceLattice(const Vec3& origin_in, const Mat3& axes_in, const std::array<int, 3>& degree_in,
                                   std::vector<Vec3> points_in)
    : origin(origin_in), axes(axes_in), inverse_axes(reference_inverse(axes_in)), degree(degree_in),
      points(std::move(points_in)) {
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i <= std::min(degree[a], kernel::kMaxDegree); ++i) binomials[a][i] = reference_binomial(degree[a], i);
  }
}

bool ReferenceLattice::inside(const Vec3& stu) {
  for (int a = 0; a < 3; ++a) {
    if (!(stu[a] >= 0.0 && stu[a] <= 1.0)) return false;
  }
  return true;
}

Vec3 ReferenceLattice::map_local(const Vec3& stu) const {
  const int l = degree[0], m = degree[1], n = degree[2];
  // The 1D factors of each term, tabulated first; the triple sum below is literal.
  std::array<double, kernel::kMaxDegree + 1> bs{}, bt{}, bu{};
  for (int i = 0; i <= l; ++i) bs[i] = bernstein_with(binomials[0][i], l, i, stu[0]);
  for (int j = 0; j <= m; ++j) bt[j] = bernstein_with(binomials[1][j], m, j, stu[1]);
  for (int k = 0; k <= n; ++k) bu[k] = bernstein_with(binomials[2][k], n, k, stu[2]);
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i <= l; ++i) {
    for (int j = 0; j <= m; ++j) {
      for (int k = 0; k <= n; ++k) sum += (bs[i] * bt[j] * bu[k]) * point(i, j, k);
    }
  }
  return sum;
}

Mat3 ReferenceLattice::local_derivatives(const Vec3& stu) const {
  const int l = degree[0], m = degree[1], n = degree[2];
  std::array<double, kernel::kMaxDegree + 1> bs{}, bt{}, bu{}, dbs{}, dbt{}, dbu{};
  for (int i = 0; i <= l; ++i) {
    bs[i] = bernstein_with(binomials[0][i], l, i, stu[0]);
    dbs[i] = bernstein_derivative_with(binomials[0][i], l, i, stu[0]);
  }
  for (int j = 0; j <= m; ++j) {
    bt[j] = bernstein_with(binomials[1][j], m, j, stu[1]);
    dbt[j] = bernstein_derivative_with(binomials[1][j], m, j, stu[1]);
  }
  for (int k = 0; k <= n; ++k) {
    bu[k] = bernstein_with(binomials[2][k], n, k, stu[2]);
    dbu[k] = bernstein_derivative_with(binomials[2][k], n, k, stu[2]);
  }
  // Term-by-term derivative of the triple sum (product rule on B_i(s) B_j(t) B_k(u)).
  Vec3 ds = Vec3::Zero(), dt = Vec3::Zero(), du = Vec3::Zero();
  for (int i = 0; i <= l; ++i) {
    for (int j = 0; j <= m; ++j) {
      for (int k = 0; k <= n; ++k) {
        const Vec3& p = point(i, j, k);
        ds += (dbs[i] * bt[j] * bu[k]) * p;
        dt += (bs[i] * dbt[j] * bu[k]) * p;
        du += (bs[i] * bt[j] * dbu[k]) * p;
      }
    }
  }
  Mat3 d;
  d.col(0) = ds;
  d.col(1) = dt;
  d.col(2) = du;
  return d;
}

Vec3 ReferenceLattice::map(const Vec3& x) const {
  const Vec3 stu = local(x);
  return inside(stu) ? map_local(stu) : x;
}

Mat3 ReferenceLattice::jacobian(const Vec3& x) const {
  const Vec3 stu = local(x);
  if (!inside(stu)) return Mat3::Identity();
  return local_derivatives(stu) * inverse_axes;
}

double ReferenceLattice::det_jacobian(const Vec3& x) const { return reference_det(jacobian(x)); }

double ReferenceLattice::det_jacobian_local(const Vec3& stu) const {
  return reference_det(local_derivatives(stu) * inverse_axes);
}

double ReferenceLattice::diameter() const {
  double best = 0.0;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      // The four diagonals join c and (1,1,1) - c for c in {(0,a,b)}.
      const Vec3 c(0.0, a, b);
      const Vec3 d = axes * (Vec3::Ones() - 2.0 * c);
      best = std::max(best, d.norm());
    }
  }
  return best;
}

double reference_poly_evaluate(const kernel::BernsteinPoly3& poly, const Vec3& stu) {
  const auto& deg = poly.degree();
  double sum = 0.0;
  for (int i = 0; i <= deg[0]; ++i) {
    for (int j = 0; j <= deg[1]; ++j) {
      for (int k = 0; k <= deg[2]; ++k) {
        sum += poly(i, j, k) * reference_bernstein(deg[0], i, stu[0]) * reference_bernstein(deg[1], j, stu[1]) *
               reference_bernstein(deg[2], k, stu[2]);
      }
    }
  }
  return sum;
}

Vec3 reference_volume_evaluate(const kernel::BernsteinVolume3& volume, const Vec3& stu) {
  const auto& deg = volume.degree;
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i <= deg[0]; ++i) {
    for (int j = 0; j <= deg[1]; ++j) {
      for (int k = 0; k <= deg[2]; ++k) {
        sum += volume.points[static_cast<std::size_t>(volume.index(i, j, k))] *
               (reference_bernstein(deg[0], i, stu[0]) * reference_bernstein(deg[1], j, stu[1]) *
                reference_bernstein(deg[2], k, stu[2]));
      }
    }
  }
  return sum;
}

}  // namespace ffd::test
