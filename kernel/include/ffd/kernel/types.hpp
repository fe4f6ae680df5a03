// Basic types of the FFD kernel: vectors, point batches, frames (parallelepipeds) and the kernel's
// exception. Everything here is Eigen only; the kernel never includes CGAL or OpenVDB.
//
// Coordinate spaces: "world" is the space a stage acts on (model units, e.g. mm); "stu" is the
// lattice-local space of Sederberg & Parry 1986, eq. (1): x = X0 + s S + t T + u U.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <array>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace ffd::kernel {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// n×3 row-major point batch (one point per row), world units.
template <class T>
using PointsN3 = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Lattice degrees (l, m, n), each >= 1.
using Degree = std::array<int, 3>;

/// Largest degree per direction a lattice accepts (resource guard; det J then has degree 35).
inline constexpr int kMaxDegree = 12;

/// Thrown at API entry points on caller misuse (bad sizes, NaN, degree out of range, degenerate frame).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Axis-aligned box in world units; empty when lo > hi in any coordinate.
struct Box3 {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());

  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool empty() const { return (lo.array() > hi.array()).any(); }
  bool contains(const Vec3& p) const { return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all(); }
  double diagonal() const { return empty() ? 0.0 : (hi - lo).norm(); }
};

/// A parallelepiped frame: origin X0 and edge vectors S, T, U (columns of `axes`, world units,
/// not necessarily orthogonal). The box is { X0 + s S + t T + u U : s,t,u in [0,1] }.
class Frame {
 public:
  Frame() : Frame(Vec3::Zero(), Mat3::Identity()) {}

  /// Throws InvalidArgument when a value is not finite or |det [S T U]| <= kDegenerate |S||T||U|.
  Frame(const Vec3& origin, const Mat3& axes);

  /// Axis-aligned frame on the box [lo, hi]; throws InvalidArgument when any extent is <= 0.
  static Frame axis_aligned(const Vec3& lo, const Vec3& hi);

  const Vec3& origin() const { return origin_; }
  /// Columns S, T, U.
  const Mat3& axes() const { return axes_; }
  /// M^-1 with M = [S T U]: stu = M^-1 (x - X0).
  const Mat3& inverse_axes() const { return inverse_axes_; }
  double det_axes() const { return det_axes_; }

  Vec3 to_local(const Vec3& x) const { return inverse_axes_ * (x - origin_); }
  Vec3 to_world(const Vec3& stu) const { return origin_ + axes_ * stu; }

  /// World AABB of the box (its eight corners).
  Box3 bounds() const;
  /// Length of the longest box diagonal, world units.
  double diameter() const;

  /// Relative degeneracy threshold on |det M| / (|S||T||U|).
  static constexpr double kDegenerate = 1e-9;

 private:
  Vec3 origin_;
  Mat3 axes_;
  Mat3 inverse_axes_;
  double det_axes_ = 1.0;
};

/// True when stu lies in the closed unit cube (with an optional slack, stu units).
inline bool in_unit_cube(const Vec3& stu, double slack = 0.0) {
  return (stu.array() >= -slack).all() && (stu.array() <= 1.0 + slack).all();
}

}  // namespace ffd::kernel
