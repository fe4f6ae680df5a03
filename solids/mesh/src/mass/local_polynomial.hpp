// The lattice stage as a polynomial on the sub-box of its box the solid occupies: control net of y~ = F - r in
// sub-box coordinates sigma in [0,1]^3 (stu = lo + sigma * extent), vectorised evaluation of y~ and dy/dsigma,
// and the per-mask rule-degree thresholds (ffd/solids/mesh/mass.hpp, docs/design.md §5). Paper notation: s,t,u,
// P, l,m,n. Private to solids/mesh/src/mass/.
#pragma once

#include "ffd/kernel/bernstein/eval.hpp"
#include "ffd/kernel/stage.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

namespace ffd::solids::detail::mass {

using kernel::Frame;
using kernel::Vec3;

class LocalPolynomial {
 public:
  // The net on the sub-box [lo, hi] (stu of piece.box): piece.net restricted by de Casteljau subdivision when the
  // stage hands it over, else interpolated from the stage's map. Returns nullopt when the stage does not reproduce
  // the net on the sub-box (checked at a few points).
  static std::optional<LocalPolynomial> build(const kernel::Stage& stage, const kernel::PolynomialPiece& piece,
                                              const Vec3& lo, const Vec3& hi, const Vec3& r);

  const Frame& box() const { return box_; }
  const Vec3& lo() const { return lo_; }
  const Vec3& inv_extent() const { return inv_ext_; }
  int exact_degree(int mask) const { return exact_[mask]; }
  // Smallest rule degree that is accurate to rounding for a piece of max extent h (sigma units) spanning `mask`.
  int rule_degree(int mask, double h, bool adapt) const {
    const int d = exact_[mask];
    if (!adapt) return d;
    const auto& t = thresholds_[mask];
    for (int p = 1; p < d; ++p)
      if (h <= t[p]) return p;
    return d;
  }
  // Bound of the volume integrand over the sub-box (A_0 of the volume family).
  double volume_integrand_bound() const { return a0_volume_; }

  // y~ at n points (f[c * stride + p]) and dy~/dsigma (d[(3c + a) * stride + p]), by the evaluation core.
  // Called from TBB workers: read-only.
  void eval(const double* s, const double* t, const double* u, std::size_t n, double* f, double* d,
            std::size_t stride) const {
    kernel::bernstein::evaluate_local(lane_net_.view(), s, t, u, n, f, d, stride);
  }
  // The divergence-theorem sums of y~ over n quadrature points (kernel::bernstein::surface_moments: points in
  // sigma, weights, the piece's scaled normal in sigma). Called from TBB workers: read-only.
  void surface_moments(const kernel::bernstein::SurfacePoints& points, std::size_t n,
                       double acc[kernel::bernstein::kSurfaceMoments]) const {
    kernel::bernstein::surface_moments(lane_net_.view(), points, n, acc);
  }

 private:
  void compute_thresholds();

  Frame box_;
  kernel::Degree deg_{1, 1, 1};
  Vec3 lo_, inv_ext_;
  std::array<std::vector<double>, 3> net_;  // y~ control net per component, k fastest
  kernel::bernstein::LaneNet<double> lane_net_;  // the same net for the evaluation core
  std::array<int, 8> exact_{};
  std::array<std::vector<double>, 8> thresholds_;
  double a0_volume_ = 0.0;
};

}  // namespace ffd::solids::detail::mass
