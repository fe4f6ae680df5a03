// Majorant polynomials (see majorant.hpp).
#include "majorant.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace ffd::solids::detail::mass {

Poly1 conv(const Poly1& a, const Poly1& b) {
  if (a.empty() || b.empty()) return {};
  Poly1 r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
void add_to(Poly1& a, const Poly1& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
}
void max_to(Poly1& a, const Poly1& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] = std::max(a[i], b[i]);
}
double tail(const Poly1& a, int p, double h) {
  double s = 0.0, hk = 1.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (static_cast<int>(k) > p) s += a[k] * hk;
    hk *= h;
  }
  return s;
}
double threshold(const Poly1& a, int p, double target) {
  if (tail(a, p, 1.0) <= target) return std::numeric_limits<double>::infinity();
  double lo = -70.0, hi = 0.0;  // log2 h
  if (tail(a, p, std::exp2(lo)) > target) return 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tail(a, p, std::exp2(mid)) <= target ? lo : hi) = mid;
  }
  return std::exp2(lo);
}

double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}
double falling(int d, int a) {
  double f = 1.0;
  for (int i = 0; i < a; ++i) f *= d - i;
  return f;
}

}  // namespace ffd::solids::detail::mass
