// Mass properties from raw moments (parallel-axis theorem) and the PointClass names.
#include "ffd/solids/solid.hpp"

#include <Eigen/Eigenvalues>

namespace ffd::solids {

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
  std::vector<double> src(3 * n);
  std::vector<kernel::InverseStatus> status(n);
  stack.inverse(xyz, src.data(), status.data(), n);
  // Band in source space: a deformed distance d corresponds to at most d / sigma_min(J) in the source; we use
  // the band per point scaled by the inverse Jacobian's norm so "boundary" is measured in the deformed space.
  std::vector<double> pt(3);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(status[i] == kernel::InverseStatus::Converged || status[i] == kernel::InverseStatus::Identity)) {
      out[i] = PointClass::Outside;
      continue;
    }
    const Vec3 x(src[3 * i], src[3 * i + 1], src[3 * i + 2]);
    const Mat3 J = stack.jacobian(x);
    // |J^-1| (operator norm) bounded by its Frobenius norm: a conservative (wider) source band.
    const double inv_norm = J.inverse().norm();
    classify(x.data(), 1, tolerance_world * inv_norm, &out[i]);
  }
}

std::vector<StageFit> check_solid_fits(const Solid& solid, const kernel::DeformationStack& stack) {
  std::vector<Vec3> pts = solid.hull_samples();
  std::vector<StageFit> fits;
  for (std::size_t s = 0; s < stack.size(); ++s) {
    const kernel::Stage& st = stack.stage(s);
    StageFit f;
    f.stage = s;
    f.global = st.is_global();
    if (f.global) {
      const kernel::Frame box = st.region();
      // Strictly inside: a small relative margin so points on the face count as crossing.
      constexpr double kStrictMargin = 1e-9;
      for (const Vec3& p : pts) {
        const Vec3 stu = box.to_local(p);
        if (!((stu.array() > kStrictMargin).all() && (stu.array() < 1.0 - kStrictMargin).all())) {
          f.fits = false;
          f.witness = p;
          break;
        }
      }
    }
    fits.push_back(f);
    for (Vec3& p : pts) p = st.map(p);
  }
  return fits;
}

}  // namespace ffd::solids
