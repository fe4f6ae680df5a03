// Naive reference free-form deformation, written from Sederberg & Parry 1986 (eqs. 1–2) and docs/design.md §1
// independently of the kernel's implementation: the oracle every optimised kernel path is checked against.
//
// Everything is the literal formula: B_i^n(t) = C(n,i) t^i (1-t)^(n-i) with C and the powers by plain loops,
// F(s,t,u) = sum_ijk B_i^l(s) B_j^m(t) B_k^n(u) P_ijk as a triple sum, dF/ds etc. by differentiating that
// triple sum term by term (d/dt B_i^n = C(n,i) [i t^(i-1) (1-t)^(n-i) - (n-i) t^i (1-t)^(n-i-1)]), the
// world Jacobian J = [dF/ds dF/dt dF/du] M^-1 and det J by the 3×3 cofactor expansion. Local coordinates
// solve M stu = x - X0 with the reference's own inverse of M; outside the closed box F(x) = x.
// Only the lattice's *data* (origin, axes, degree, control points) is taken from the kernel.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace ffd::test {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// C(n, k) by the multiplicative formula; 0 outside 0 <= k <= n.
double reference_binomial(int n, int k);
/// B_i^n(t) = C(n,i) t^i (1-t)^(n-i), literally (any t; no recurrence).
double reference_bernstein(int n, int i, double t);
/// d/dt B_i^n(t) from the analytic derivative of t^i (1-t)^(n-i).
double reference_bernstein_derivative(int n, int i, double t);

/// A lattice as plain data: frame origin X0, axes M = [S T U] (columns), degrees (l,m,n), control points
/// with k fastest (index (i*(m+1)+j)*(n+1)+k), and the reference's own M^-1.
struct ReferenceLattice {
  Vec3 origin = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
  Mat3 inverse_axes = Mat3::Identity();
  std::array<int, 3> degree{1, 1, 1};
  std::vector<Vec3> points;
  /// C(degree[a], i), tabulated once (the binomials are the same for every point).
  std::array<std::array<double, kernel::kMaxDegree + 1>, 3> binomials{};

  ReferenceLattice() = default;
  /// Copies the data of a kernel lattice (frame origin and axes, degree, control points).
  explicit ReferenceLattice(const kernel::BernsteinLattice& lattice);
  ReferenceLattice(const Vec3& origin, const Mat3& axes, const std::array<int, 3>& degree,
                   std::vector<Vec3> points);

  const Vec3& point(int i, int j, int k) const {
    return points[static_cast<std::size_t>((i * (degree[1] + 1) + j) * (degree[2] + 1) + k)];
  }
  /// stu = M^-1 (x - X0).
  Vec3 local(const Vec3& x) const { return inverse_axes * (x - origin); }
  /// Closed unit cube test of stu (no slack).
  static bool inside(const Vec3& stu);

  /// The triple sum at any stu (the polynomial, also outside the cube).
  Vec3 map_local(const Vec3& stu) const;
  /// [dF/ds dF/dt dF/du] at stu by the derivative of the triple sum (world units per stu unit).
  Mat3 local_derivatives(const Vec3& stu) const;

  /// F(x): the triple sum inside the closed box, x outside.
  Vec3 map(const Vec3& x) const;
  /// dF/dx: [dF/ds dF/dt dF/du] M^-1 inside the closed box, I outside.
  Mat3 jacobian(const Vec3& x) const;
  /// det of jacobian(x) by cofactor expansion.
  double det_jacobian(const Vec3& x) const;
  /// det of the world Jacobian at stu (polynomial extension, any stu).
  double det_jacobian_local(const Vec3& stu) const;

  /// Longest box diagonal, world units.
  double diameter() const;
};

/// det by cofactor expansion along the first row.
double reference_det(const Mat3& a);

/// Naive evaluation of a scalar tensor Bernstein polynomial: triple sum of c_ijk B_i^a B_j^b B_k^c.
double reference_poly_evaluate(const kernel::BernsteinPoly3& poly, const Vec3& stu);
/// Naive evaluation of a vector Bernstein volume.
Vec3 reference_volume_evaluate(const kernel::BernsteinVolume3& volume, const Vec3& stu);

}  // namespace ffd::test
