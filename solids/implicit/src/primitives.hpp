// The primitives of implicit shapes: their exact signed distances (inline: the evaluator's inner loop), their
// half extents, and validation (solids/implicit/src).
//
// Primitive distances follow the usual exact formulas (e.g. box: |max(q,0)| + min(max_i q_i, 0) with
// q = |p| - b). The superellipsoid uses N(p) = ||(x/a, y/b, z/c)||_e; since ||v||_e <= C_e ||v||_2 with
// C_e = max(1, 3^(1/e - 1/2)) for e >= 1, phi = min(a,b,c) (N - 1) / C_e is 1-Lipschitz.
#pragma once

#include "ffd/solids/implicit/solid.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace ffd::solids::detail {

inline constexpr double kPi = 3.14159265358979323846;

inline double superellipsoid_lipschitz_divisor(double e) { return std::max(1.0, std::pow(3.0, 1.0 / e - 0.5)); }

inline double eval_primitive(const ImplicitInstruction& in, const Vec3& p) {
  const auto& q = in.params;
  switch (in.primitive) {
    case ImplicitPrimitive::Sphere:
      return p.norm() - q[0];
    case ImplicitPrimitive::Box:
    case ImplicitPrimitive::RoundedBox: {
      const double r = in.primitive == ImplicitPrimitive::RoundedBox ? q[3] : 0.0;
      const Vec3 d = p.cwiseAbs() - Vec3(q[0] - r, q[1] - r, q[2] - r);
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0) - r;
    }
    case ImplicitPrimitive::Superellipsoid: {
      const double e = q[3];
      const Vec3 v(std::abs(p.x()) / q[0], std::abs(p.y()) / q[1], std::abs(p.z()) / q[2]);
      const double m = v.maxCoeff();
      double n = 0.0;
      if (m > 0.0) {
        // Scaled by the largest component so large exponents neither overflow nor underflow.
        const double s = std::pow(v.x() / m, e) + std::pow(v.y() / m, e) + std::pow(v.z() / m, e);
        n = m * std::pow(s, 1.0 / e);
      }
      const double rmin = std::min({q[0], q[1], q[2]});
      return rmin * (n - 1.0) / superellipsoid_lipschitz_divisor(e);
    }
    case ImplicitPrimitive::Cylinder: {
      const double dx = std::hypot(p.x(), p.y()) - q[0];
      const double dz = std::abs(p.z()) - q[1];
      return std::min(std::max(dx, dz), 0.0) + std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
    }
    case ImplicitPrimitive::Capsule: {
      const double zc = std::clamp(p.z(), -q[1], q[1]);
      return Vec3(p.x(), p.y(), p.z() - zc).norm() - q[0];
    }
    case ImplicitPrimitive::Torus: {
      const double a = std::hypot(p.x(), p.y()) - q[0];
      return std::hypot(a, p.z()) - q[1];
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

inline Vec3 primitive_half_extents(const ImplicitInstruction& in) {
  const auto& q = in.params;
  switch (in.primitive) {
    case ImplicitPrimitive::Sphere: return Vec3::Constant(q[0]);
    case ImplicitPrimitive::Box:
    case ImplicitPrimitive::RoundedBox:
    case ImplicitPrimitive::Superellipsoid: return Vec3(q[0], q[1], q[2]);
    case ImplicitPrimitive::Cylinder: return Vec3(q[0], q[0], q[1]);
    case ImplicitPrimitive::Capsule: return Vec3(q[0], q[0], q[1] + q[0]);
    case ImplicitPrimitive::Torus: return Vec3(q[0] + q[1], q[0] + q[1], q[1]);
  }
  return Vec3::Zero();
}

/// Throws kernel::InvalidArgument naming the parameter when a primitive's parameters are out of range.
void validate_primitive(const ImplicitInstruction& in);
/// A validated primitive instruction.
ImplicitInstruction primitive(ImplicitPrimitive p, std::array<double, 4> params);

}  // namespace ffd::solids::detail
