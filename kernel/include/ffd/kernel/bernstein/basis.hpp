// Bernstein bases and trivariate tensor-product Bernstein polynomials on [0,1]^3.
//
// B_i^n(t) = C(n,i) t^i (1-t)^(n-i). A scalar tensor polynomial f(s,t,u) = sum c_ijk B_i^a(s) B_j^b(t) B_k^c(u)
// is stored with k fastest: index = (i*(b+1) + j)*(c+1) + k, the same order as control points
// (docs/stack-format.md). Products use B_i^p B_j^q = C(p,i)C(q,j)/C(p+q,i+j) B_{i+j}^{p+q}; subdivision is de
// Casteljau. These are the tools of the validity certificate (docs/design.md §2) and of exact quadrature.
#pragma once

#include "ffd/kernel/bernstein/eval.hpp"
#include "ffd/kernel/types.hpp"

#include <utility>
#include <vector>

namespace ffd::kernel {

/// Binomial coefficient C(n, k) as a double: computed in integers (n <= 120), exact whenever C(n,k) < 2^53
/// (all n <= 56); 0 when k < 0 or k > n.
double binomial(int n, int k);

/// Bernstein basis of degree n at t: out[0..n] = B_i^n(t), by the stable de Casteljau-like recurrence of the
/// evaluation core (bernstein/eval.hpp), the one place it is written. T is float or double.
template <class T>
inline void bernstein_basis(int n, T t, T* out) {
  bernstein::basis<T>(n, t, out);
}

/// Basis and derivative: b[0..n] = B_i^n(t), db[0..n] = d/dt B_i^n(t) = n (B_{i-1}^{n-1} - B_i^{n-1}).
template <class T>
inline void bernstein_basis_and_derivative(int n, T t, T* b, T* db) {
  bernstein::basis_and_derivative<T>(n, t, b, db);
}

/// Scalar trivariate Bernstein polynomial on [0,1]^3 (degree per direction, coefficients k fastest).
class BernsteinPoly3 {
 public:
  BernsteinPoly3() = default;
  /// Zero polynomial of the given degree (each >= 0).
  explicit BernsteinPoly3(const Degree& degree);
  BernsteinPoly3(const Degree& degree, std::vector<double> coeffs);

  const Degree& degree() const { return degree_; }
  int index(int i, int j, int k) const { return (i * (degree_[1] + 1) + j) * (degree_[2] + 1) + k; }
  double& operator()(int i, int j, int k) { return coeffs_[index(i, j, k)]; }
  double operator()(int i, int j, int k) const { return coeffs_[index(i, j, k)]; }
  const std::vector<double>& coeffs() const { return coeffs_; }
  std::vector<double>& coeffs() { return coeffs_; }

  /// Value at stu (any point; the polynomial extends beyond the cube).
  double evaluate(const Vec3& stu) const;

  /// Exact product (degrees add), by the product rule of the Bernstein basis.
  static BernsteinPoly3 product(const BernsteinPoly3& a, const BernsteinPoly3& b);
  /// Same polynomial written in a higher degree (each target >= current).
  BernsteinPoly3 elevated(const Degree& target) const;
  /// a + b (degrees elevated to the common maximum).
  static BernsteinPoly3 sum(const BernsteinPoly3& a, const BernsteinPoly3& b);
  BernsteinPoly3 scaled(double factor) const;

  /// De Casteljau split along direction dir (0=s,1=t,2=u) at parameter tau: the two halves, each
  /// reparametrised to [0,1].
  std::pair<BernsteinPoly3, BernsteinPoly3> split(int dir, double tau = 0.5) const;

  double min_coefficient() const;
  double max_coefficient() const;
  double max_abs_coefficient() const;
  /// The coefficient at corner (ci,cj,ck) in {0,1}^3 equals the polynomial's value there.
  double corner(int ci, int cj, int ck) const {
    return (*this)(ci * degree_[0], cj * degree_[1], ck * degree_[2]);
  }

 private:
  Degree degree_{0, 0, 0};
  std::vector<double> coeffs_{0.0};
};

/// Vector-valued (3 components) Bernstein volume, e.g. the image of a sub-box of a lattice:
/// control points with the same index order. Supports de Casteljau splitting for the inverse
/// map's subdivision and for hull bounds.
struct BernsteinVolume3 {
  Degree degree{1, 1, 1};
  std::vector<Vec3> points;

  int index(int i, int j, int k) const { return (i * (degree[1] + 1) + j) * (degree[2] + 1) + k; }
  Vec3 evaluate(const Vec3& stu) const;
  std::pair<BernsteinVolume3, BernsteinVolume3> split(int dir, double tau = 0.5) const;
  /// AABB of the control points: contains the image of the whole cube (convex-hull property).
  Box3 hull_bounds() const;
};

}  // namespace ffd::kernel
