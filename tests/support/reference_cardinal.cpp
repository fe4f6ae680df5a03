// The naive cardinal bases (reference_cardinal.hpp).
#include "support/reference_cardinal.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace ffd::test {
namespace {

double dist(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t d = 0; d < a.size(); ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return std::sqrt(s);
}

// Solves A x = b (A n x n) by Gaussian elimination with partial pivoting; A and b are copies.
std::vector<double> solve(std::vector<std::vector<double>> A, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
    if (A[piv][c] == 0.0) throw std::runtime_error("reference_cardinal: singular system");
    std::swap(A[c], A[piv]);
    std::swap(b[c], b[piv]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = A[r][c] / A[c][c];
      for (std::size_t k = c; k < n; ++k) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  std::vector<double> x(n);
  for (std::size_t c = n; c-- > 0;) {
    double s = b[c];
    for (std::size_t k = c + 1; k < n; ++k) s -= A[c][k] * x[k];
    x[c] = s / A[c][c];
  }
  return x;
}

}  // namespace

double reference_cubic_bspline(double x) {
  x = std::abs(x);
  if (x >= 2.0) return 0.0;
  if (x >= 1.0) return (2.0 - x) * (2.0 - x) * (2.0 - x) / 6.0;
  return (4.0 - 6.0 * x * x + 3.0 * x * x * x) / 6.0;
}

ReferenceCardinal::ReferenceCardinal(const std::vector<std::vector<double>>& ex,
                                     const std::vector<std::vector<double>>& pseudo_at,
                                     const std::vector<std::vector<double>>& pseudo_weights) {
  examples = static_cast<int>(ex.size());
  dimension = static_cast<int>(ex[0].size());
  centres = ex;
  for (const auto& p : pseudo_at) centres.push_back(p);
  const int n = static_cast<int>(centres.size());
  mean.assign(dimension, 0.0);
  for (const auto& c : centres)
    for (int d = 0; d < dimension; ++d) mean[d] += c[d] / n;
  radius.assign(n, 0.0);
  for (int j = 0; j < n; ++j) {
    double best = 1e300;
    for (int k = 0; k < n; ++k)
      if (k != j) best = std::min(best, dist(centres[j], centres[k]));
    radius[j] = 2.0 * best;
  }
  // The values: delta at the examples, the prescribed weights at the pseudo-examples.
  auto value = [&](int j, int i) {
    if (j < examples) return j == i ? 1.0 : 0.0;
    return pseudo_weights[j - examples][i];
  };
  // Normal equations of the linear fit in centred coordinates.
  const int m = dimension + 1;
  auto row = [&](int j, int c) { return c == 0 ? 1.0 : centres[j][c - 1] - mean[c - 1]; };
  std::vector<std::vector<double>> MtM(m, std::vector<double>(m, 0.0));
  for (int c = 0; c < m; ++c)
    for (int e = 0; e < m; ++e)
      for (int j = 0; j < n; ++j) MtM[c][e] += row(j, c) * row(j, e);
  a.assign(examples, {});
  r.assign(examples, {});
  for (int i = 0; i < examples; ++i) {
    std::vector<double> Mtv(m, 0.0);
    for (int c = 0; c < m; ++c)
      for (int j = 0; j < n; ++j) Mtv[c] += row(j, c) * value(j, i);
    a[i] = solve(MtM, Mtv);
    // Residuals interpolated by the radial B-splines R_k(p) = B(2 |p - c_k| / radius_k) / B(0).
    std::vector<std::vector<double>> R(n, std::vector<double>(n));
    std::vector<double> res(n);
    for (int j = 0; j < n; ++j) {
      double lin = 0.0;
      for (int c = 0; c < m; ++c) lin += a[i][c] * row(j, c);
      res[j] = value(j, i) - lin;
      for (int k = 0; k < n; ++k)
        R[j][k] = reference_cubic_bspline(2.0 * dist(centres[j], centres[k]) / radius[k]) / (2.0 / 3.0);
    }
    r[i] = n >= 2 ? solve(R, res) : std::vector<double>(n, 0.0);
  }
}

std::vector<double> ReferenceCardinal::weights(const std::vector<double>& p) const {
  const int n = static_cast<int>(centres.size());
  std::vector<double> w(examples, 0.0);
  for (int i = 0; i < examples; ++i) {
    double v = a[i][0];
    for (int d = 0; d < dimension; ++d) v += a[i][1 + d] * (p[d] - mean[d]);
    for (int k = 0; k < n; ++k)
      if (n >= 2) v += r[i][k] * reference_cubic_bspline(2.0 * dist(p, centres[k]) / radius[k]) / (2.0 / 3.0);
    w[i] = v;
  }
  return w;
}

}  // namespace ffd::test
