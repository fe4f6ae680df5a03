// Mass properties from raw moments (parallel-axis theorem), the PointClass names and the default deformed
// classification.
#include "ffd/solids/core/solid.hpp"

#include "ffd/solids/core/pullback.hpp"

#include "ffd/solids/core/triangle_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

namespace ffd::solids {

std::string format_point(const Vec3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return buf;
}

std::string_view to_string(PointClass c) {
  switch (c) {
    case PointClass::Inside: return "inside";
    case PointClass::Outside: return "outside";
    case PointClass::Boundary: return "boundary";
  }
  return "outside";
}

MassProperties mass_properties_from_moments(const Moments& mo, double density) {
  MassProperties r;
  r.volume = mo.m0;
  r.density = density;
  r.mass = density * mo.m0;
  if (mo.m0 != 0.0) r.centroid = mo.m1 / mo.m0;
  // Central second moment C = ∫ (y-c)(y-c)^T dV = M2 - M0 c c^T; inertia = rho (tr(C) Id - C).
  const Mat3 C = mo.m2 - mo.m0 * r.centroid * r.centroid.transpose();
  Mat3 Cs = 0.5 * (C + C.transpose());
  r.inertia = density * (Cs.trace() * Mat3::Identity() - Cs);
  Eigen::SelfAdjointEigenSolver<Mat3> es(r.inertia);
  r.principal_moments = es.eigenvalues();
  r.principal_axes = es.eigenvectors();
  if (r.principal_axes.determinant() < 0) r.principal_axes.col(2) *= -1.0;
  return r;
}

}  // namespace ffd::solids

namespace ffd::solids {

void Solid::classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                              double tolerance_world, PointClass* out) const {
  // |J^-1|_F >= 1 / sigma_min(J): a deformed distance d is at most d |J^-1|_F in the source, so the source band
  // is conservative (wider), and "boundary" is measured in the deformed space.
  classify_pulled_back(stack, xyz, n, 1024, out, [&] {
    return [&](const Vec3& x, kernel::InverseStatus st) {
      const double scale = st == kernel::InverseStatus::Identity ? 1.0 : stack.jacobian(x).inverse().norm();
      PointClass c;
      classify(x.data(), 1, tolerance_world * scale, &c);
      return c;
    };
  });
}

}  // namespace ffd::solids
