// The moment sums of the mesh mass computation (docs/design.md §5) and the constants its paths share: private to
// solids/mesh/src/mass/.
#pragma once

#include "ffd/solids/core/solid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace ffd::solids::detail::mass {

using kernel::Frame;
using kernel::Mat3;
using kernel::Vec3;

/// Rule selection: the Taylor terms a rule of degree p ignores must stay below this fraction of the bound of the
/// integrand itself, i.e. below the rounding error of evaluating it.
constexpr double kRuleTolerance = 1e-16;
/// Partial sums per moment in the integrand loop (independent accumulators: shorter rounding chains, and loops the
/// compiler vectorises on any target).
constexpr int kLanes = 8;

// ---------------------------------------------------------------------------------------------------------------
// Accumulated moments about the reference point: [V, M1 x y z, M2 xx yy zz xy xz yz] before the 1/3, 1/4, 1/5.

struct Sums {
  // Moments and their Neumaier compensation: many small positive contributions added to a large running sum
  // would otherwise drift by up to (number of terms) * eps — 1e-11 relative for a million triangles.
  std::array<double, 10> m{};
  std::array<double, 10> comp{};
  double abs_v = 0.0;       // sum |terms| of the volume (rounding estimate)
  double rule_bound = 0.0;  // bound of neglected Taylor terms of the volume (degree-adaptive rules)
  double adapt_error = 0.0; // sum |level differences| of the volume (adaptive path)
  std::size_t points = 0, pieces = 0;
  int max_degree = 0, max_depth = 0;

  static void neumaier(double& sum, double& c, double x) {
    const double t = sum + x;
    c += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value(int i) const { return m[i] + comp[i]; }
  // Adds another partial sum (compensated). Partial sums are kept small: each covers a few hundred points.
  void add(const Sums& o) {
    for (int i = 0; i < 10; ++i) {
      neumaier(m[i], comp[i], o.m[i]);
      comp[i] += o.comp[i];
    }
    abs_v += o.abs_v;
    rule_bound += o.rule_bound;
    adapt_error += o.adapt_error;
    points += o.points;
    pieces += o.pieces;
    max_degree = std::max(max_degree, o.max_degree);
    max_depth = std::max(max_depth, o.max_depth);
  }
  // One point's contribution (plain sum: callers accumulate a few points, then add() the partial sum):
  // weight w (includes the 1/2 of the unit triangle), y~ and c = y_a × y_b.
  void add_point(double w, const Vec3& y, const Vec3& c) {
    const double wq = w * y.dot(c);
    m[0] += wq;
    m[1] += wq * y.x();
    m[2] += wq * y.y();
    m[3] += wq * y.z();
    m[4] += wq * y.x() * y.x();
    m[5] += wq * y.y() * y.y();
    m[6] += wq * y.z() * y.z();
    m[7] += wq * y.x() * y.y();
    m[8] += wq * y.x() * y.z();
    m[9] += wq * y.y() * y.z();
    abs_v += std::abs(wq);
  }
};

inline Moments to_moments(const Sums& s) {
  Moments mo;
  mo.m0 = s.value(0) / 3.0;
  mo.m1 = Vec3(s.value(1), s.value(2), s.value(3)) / 4.0;
  mo.m2 << s.value(4), s.value(7), s.value(8), s.value(7), s.value(5), s.value(9), s.value(8), s.value(9), s.value(6);
  mo.m2 /= 5.0;
  return mo;
}

/// Sums over the triangles [0, n) in TBB chunks of `grain`: body(range, acc) adds a chunk to acc and returns it.
/// The body runs on TBB workers: it must only read shared state (and count progress through a ProgressReporter).
template <class Body>
Sums reduce_triangles(std::size_t n, std::size_t grain, Body&& body) {
  return tbb::parallel_reduce(tbb::blocked_range<std::size_t>(0, n, grain), Sums{}, body, [](Sums a, const Sums& b) {
    a.add(b);
    return a;
  });
}

}  // namespace ffd::solids::detail::mass
