// Quaternion helpers shared by the skin stage's axis and lattice weight fields (skin.cpp, skin_lattice.cpp):
// products, the rotation of a unit quaternion as a quadratic form and its derivative, and the translation of a
// dual quaternion. Quaternions are (w, x, y, z), w the scalar part. Pure functions, private to this folder.
#pragma once

#include "ffd/kernel/types.hpp"

#include <Eigen/Core>

namespace ffd::kernel::skin_detail {

using Vec4 = Eigen::Vector4d;

inline Vec4 quat_mul(const Vec4& a, const Vec4& b) {
  const Vec3 va = a.tail<3>(), vb = b.tail<3>();
  Vec4 out;
  out[0] = a[0] * b[0] - va.dot(vb);
  out.tail<3>() = a[0] * vb + b[0] * va + va.cross(vb);
  return out;
}

inline Vec4 conj(const Vec4& q) { return Vec4(q[0], -q[1], -q[2], -q[3]); }

inline Mat3 cross_matrix(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// R(r) = (r0² - |v|²) I + 2 v vᵀ + 2 r0 [v]×: the rotation of a unit quaternion (a quadratic form in r).
inline Mat3 rotation_of(const Vec4& r) {
  const Vec3 v = r.tail<3>();
  return (r[0] * r[0] - v.squaredNorm()) * Mat3::Identity() + 2.0 * v * v.transpose() + 2.0 * r[0] * cross_matrix(v);
}

// The derivative of that quadratic form at r along dr.
inline Mat3 rotation_derivative(const Vec4& r, const Vec4& dr) {
  const Vec3 v = r.tail<3>(), dv = dr.tail<3>();
  return 2.0 * (r[0] * dr[0] - v.dot(dv)) * Mat3::Identity() + 2.0 * (dv * v.transpose() + v * dv.transpose()) +
         2.0 * (dr[0] * cross_matrix(v) + r[0] * cross_matrix(dv));
}

// 2 vec(d r̄): the translation of r + ε d (bilinear in d and r).
inline Vec3 translation_of(const Vec4& r, const Vec4& d) { return 2.0 * quat_mul(d, conj(r)).tail<3>(); }

}  // namespace ffd::kernel::skin_detail
