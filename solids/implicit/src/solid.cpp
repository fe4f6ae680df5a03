// The implicit solid: classification directly and through a deformation stack (phi(F^-1(y)), docs/design.md
// §4), and surface samples for bounds and containment.
#include "ffd/solids/implicit/solid.hpp"

#include "ffd/solids/core/pullback.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ffd::solids {

using kernel::InvalidArgument;

// ---------------------------------------------------------------------------------------------- solid

ImplicitSolid::ImplicitSolid(ImplicitShape shape, ImplicitQuadratureOptions quadrature)
    : function_(std::move(shape)), quadrature_(quadrature) {}

namespace {
PointClass classify_value(double d, double tol) {
  if (d > tol) return PointClass::Outside;
  if (d < -tol) return PointClass::Inside;
  return PointClass::Boundary;
}
constexpr std::size_t kParallelGrain = 2048;
}  // namespace

void ImplicitSolid::classify(const double* xyz, std::size_t n, double tol, PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw InvalidArgument("classify: tolerance must be finite and >= 0");
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kParallelGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      const double v = function_.value(p);
      // |v| <= distance: |v| > tol already decides; near the surface use the first-order distance.
      out[i] = std::abs(v) > tol ? classify_value(v, tol) : classify_value(function_.first_order_distance(p), tol);
    }
  });
}

void ImplicitSolid::classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                                      double tol, PointClass* out) const {
  if (!(tol >= 0.0) || !std::isfinite(tol)) throw InvalidArgument("classify: tolerance must be finite and >= 0");
  classify_pulled_back(stack, xyz, n, 4096, out, [&] {
    return [&](const Vec3& x, kernel::InverseStatus) {
      const double v = function_.value(x);
      if (tol == 0.0) return classify_value(v, 0.0);
      // First-order distance in the deformed space: psi = phi∘F^-1, grad psi = J^-T grad phi.
      const Mat3 J = stack.jacobian(x);
      const Vec3 g = J.transpose().partialPivLu().solve(function_.gradient(x));
      const double gn = g.norm();
      return classify_value(gn > 0.0 ? v / gn : v, tol);
    };
  });
}

double ImplicitSolid::deformed_distance(const kernel::DeformationStack& stack, const Vec3& y) const {
  const kernel::InverseResult r = stack.inverse(y);
  if (!r.ok()) return std::numeric_limits<double>::infinity();
  const double v = function_.value(r.point);
  const Mat3 J = stack.jacobian(r.point);
  const Vec3 g = J.transpose().partialPivLu().solve(function_.gradient(r.point));
  const double gn = g.norm();
  return gn > 0.0 ? v / gn : v;
}

std::vector<Vec3> implicit_surface_samples(const ImplicitFunction& f, int cells_across) {
  const Box3& b = f.bounds();
  if (b.empty()) return {};
  const Vec3 ext = b.hi - b.lo;
  const double cell = std::max(ext.maxCoeff(), 1e-300) / std::max(cells_across, 1);
  const Eigen::Vector3i n = (ext / cell).array().ceil().cast<int>().cwiseMax(1);
  const Vec3 lo = 0.5 * (b.lo + b.hi) - 0.5 * cell * n.cast<double>();
  // Coarse-to-fine descent: only cells that may meet the surface (|phi(c)| <= half diagonal) are split.
  struct C {
    Vec3 lo;
    double size;
  };
  const int coarse = 8;
  const double top = cell * coarse;
  std::vector<C> work;
  for (int i = 0; i < (n.x() + coarse - 1) / coarse; ++i)
    for (int j = 0; j < (n.y() + coarse - 1) / coarse; ++j)
      for (int k = 0; k < (n.z() + coarse - 1) / coarse; ++k) work.push_back({lo + top * Vec3(i, j, k), top});
  std::vector<Vec3> out;
  while (!work.empty()) {
    const C c = work.back();
    work.pop_back();
    const Vec3 centre = c.lo + Vec3::Constant(0.5 * c.size);
    const double r = 0.5 * std::sqrt(3.0) * c.size;
    if (std::abs(f.value(centre)) > f.lipschitz() * r) continue;
    if (c.size > cell * 1.5) {
      const double h = 0.5 * c.size;
      for (int q = 0; q < 8; ++q) work.push_back({c.lo + h * Vec3(q & 1, (q >> 1) & 1, (q >> 2) & 1), h});
      continue;
    }
    Vec3 p = centre;
    for (int it = 0; it < 6; ++it) {
      const double v = f.value(p);
      const Vec3 g = f.gradient(p);
      const double g2 = g.squaredNorm();
      if (g2 <= 1e-12) break;
      p -= v * g / g2;
    }
    constexpr double kOnSurface = 1e-6;  // relative to the cell size: Newton reached the zero set
    if (std::abs(f.value(p)) <= kOnSurface * cell) out.push_back(p);
  }
  return out;
}

namespace {
constexpr int kHullCellsAcross = 64;
}

std::vector<Vec3> ImplicitSolid::hull_samples() const { return implicit_surface_samples(function_, kHullCellsAcross); }

HullCover ImplicitSolid::hull_cover() const {
  // Finer than hull_samples(): the radius, times the earlier stages' Lipschitz bound, is the margin a global box
  // must leave. A surface point lies in some kept cell, whose Newton point is taken to be within the cell's
  // diagonal of it.
  constexpr int kCoverCellsAcross = 4 * kHullCellsAcross;
  HullCover c;
  c.points = implicit_surface_samples(function_, kCoverCellsAcross);
  const Box3& b = function_.bounds();
  const double cell = b.empty() ? 0.0 : (b.hi - b.lo).maxCoeff() / kCoverCellsAcross;
  c.radius = std::sqrt(3.0) * cell;
  return c;
}

}  // namespace ffd::solids
