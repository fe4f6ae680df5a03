// Gauss–Jacobi and Gauss–Legendre rules on [0,1] (quadrature.hpp).
//
// Monic Jacobi recurrence on [-1,1] for the weight (1-x)^a (1+x)^b:
//   a_k = (b^2 - a^2) / ((2k+a+b)(2k+a+b+2)),  a_0 = (b - a)/(a + b + 2),
//   b_k = 4k(k+a)(k+b)(k+a+b) / ((2k+a+b)^2 (2k+a+b+1)(2k+a+b-1)),  k >= 1.
// The nodes are the eigenvalues of the symmetric tridiagonal Jacobi matrix; each is polished by Newton on the
// orthonormal recurrence, and its weight is the Christoffel number 1 / sum_{k<n} p_k(x)^2.
#include "ffd/kernel/quadrature.hpp"

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace ffd::kernel {
namespace {

struct Recurrence {
  std::vector<double> a;       // a_0 .. a_n
  std::vector<double> sqrt_b;  // sqrt(b_0)=unused(0), sqrt(b_1) .. sqrt(b_n)
  double mu0 = 0.0;            // ∫_{-1}^{1} weight
};

Recurrence jacobi_recurrence(int n, double al, double be) {
  Recurrence r;
  r.a.resize(n + 1);
  r.sqrt_b.assign(n + 1, 0.0);
  const double ab = al + be;
  for (int k = 0; k <= n; ++k) {
    if (k == 0) {
      r.a[k] = (be - al) / (ab + 2.0);
    } else {
      const double s = 2.0 * k + ab;
      r.a[k] = (be * be - al * al) / (s * (s + 2.0));
    }
  }
  for (int k = 1; k <= n; ++k) {
    const double s = 2.0 * k + ab;
    double bk;
    if (k == 1) {
      // The (k+a+b) / (2k+a+b-1) factor is 1 at k = 1; written out to avoid 0/0 when a+b = -1.
      bk = 4.0 * (1.0 + al) * (1.0 + be) / ((2.0 + ab) * (2.0 + ab) * (3.0 + ab));
    } else {
      bk = 4.0 * k * (k + al) * (k + be) * (k + ab) / (s * s * (s + 1.0) * (s - 1.0));
    }
    r.sqrt_b[k] = std::sqrt(bk);
  }
  r.mu0 = std::pow(2.0, ab + 1.0) * std::exp(std::lgamma(al + 1.0) + std::lgamma(be + 1.0) - std::lgamma(ab + 2.0));
  return r;
}

// Orthonormal p_n(x), p_n'(x) and sum_{k<n} p_k(x)^2.
void orthonormal(const Recurrence& r, int n, double x, double& pn, double& dpn, double& sum_sq) {
  double p_prev = 0.0, dp_prev = 0.0;
  double p = 1.0 / std::sqrt(r.mu0), dp = 0.0;
  sum_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    sum_sq += p * p;
    const double p_next = ((x - r.a[k]) * p - r.sqrt_b[k] * p_prev) / r.sqrt_b[k + 1];
    const double dp_next = ((x - r.a[k]) * dp + p - r.sqrt_b[k] * dp_prev) / r.sqrt_b[k + 1];
    p_prev = p;
    dp_prev = dp;
    p = p_next;
    dp = dp_next;
  }
  pn = p;
  dpn = dp;
}

}  // namespace

LineRule gauss_jacobi_01(int n, double alpha, double beta) {
  if (n < 1 || !(alpha > -1.0) || !(beta > -1.0))
    throw std::invalid_argument("gauss_jacobi_01: need n >= 1 and alpha, beta > -1 (got n=" + std::to_string(n) + ")");
  const Recurrence r = jacobi_recurrence(n, alpha, beta);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < n; ++k) {
    T(k, k) = r.a[k];
    if (k + 1 < n) T(k, k + 1) = T(k + 1, k) = r.sqrt_b[k + 1];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(T, Eigen::EigenvaluesOnly);
  LineRule rule;
  rule.nodes.resize(n);
  rule.weights.resize(n);
  const double scale = std::pow(2.0, -(alpha + beta + 1.0));  // [-1,1] -> [0,1]
  for (int i = 0; i < n; ++i) {
    double x = es.eigenvalues()(i);
    double pn, dpn, sum_sq;
    // Newton polish: the eigenvalues are accurate to a few ulps; two or three steps reach the root.
    for (int it = 0; it < 3; ++it) {
      orthonormal(r, n, x, pn, dpn, sum_sq);
      if (dpn == 0.0) break;
      const double dx = pn / dpn;
      x -= dx;
      if (std::abs(dx) <= 1e-17) break;
    }
    orthonormal(r, n, x, pn, dpn, sum_sq);
    rule.nodes[i] = 0.5 * (x + 1.0);
    rule.weights[i] = scale / sum_sq;
  }
  return rule;
}

const LineRule& gauss_legendre_01(int n) {
  if (n < 1 || n > kMaxCachedLegendre)
    throw std::invalid_argument("gauss_legendre_01: n must be in 1.." + std::to_string(kMaxCachedLegendre));
  static std::array<std::once_flag, kMaxCachedLegendre + 1> once;
  static std::array<LineRule, kMaxCachedLegendre + 1> rules;
  std::call_once(once[static_cast<std::size_t>(n)], [n] { rules[static_cast<std::size_t>(n)] = gauss_jacobi_01(n, 0.0, 0.0); });
  return rules[static_cast<std::size_t>(n)];
}

}  // namespace ffd::kernel
