// Naive reference skinning with a lattice weight field (reference_skin.hpp).
#include "support/reference_skin.hpp"

#include "support/reference_ffd.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace ffd::test {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d motion(const kernel::Bone& b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(b.translation + b.pivot);
  T.rotate(Eigen::AngleAxisd(b.rotation_degrees * kPi / 180.0, b.axis.normalized()));
  T.translate(-b.pivot);
  return T;
}

}  // namespace

std::vector<double> reference_skin_weights(const kernel::SkinLatticeStage& stage, const Eigen::Vector3d& x) {
  const kernel::SkinWeightLattice& W = stage.weights();
  const Eigen::Matrix3d Minv = W.frame().axes().inverse();
  Eigen::Vector3d stu = Minv * (x - W.frame().origin());
  for (int a = 0; a < 3; ++a) stu[a] = std::min(1.0, std::max(0.0, stu[a]));
  const auto& d = W.degree();
  const int nb = W.bones();
  std::vector<double> w(nb, 0.0);
  const std::vector<double>& v = W.given_values();
  for (int i = 0; i <= d[0]; ++i)
    for (int j = 0; j <= d[1]; ++j)
      for (int k = 0; k <= d[2]; ++k) {
        const int p = (i * (d[1] + 1) + j) * (d[2] + 1) + k;
        double sum = 0.0;
        for (int b = 0; b < nb; ++b) sum += v[p * nb + b];
        const double B = reference_bernstein(d[0], i, stu[0]) * reference_bernstein(d[1], j, stu[1]) *
                         reference_bernstein(d[2], k, stu[2]);
        for (int b = 0; b < nb; ++b) w[b] += B * v[p * nb + b] / sum;
      }
  return w;
}

Eigen::Vector3d reference_skin_map(const kernel::SkinLatticeStage& stage, const Eigen::Vector3d& x) {
  const std::vector<double> w = reference_skin_weights(stage, x);
  const auto& bones = stage.bones();
  if (stage.method() == kernel::SkinMethod::Linear) {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < bones.size(); ++j) y += w[j] * (motion(bones[j]) * x);
    return y;
  }
  Eigen::Quaterniond r0;
  Eigen::Vector4d br = Eigen::Vector4d::Zero(), bd = Eigen::Vector4d::Zero();
  for (std::size_t j = 0; j < bones.size(); ++j) {
    const Eigen::Isometry3d T = motion(bones[j]);
    Eigen::Quaterniond r(T.rotation());
    if (j == 0) r0 = r;
    if (r.coeffs().dot(r0.coeffs()) < 0.0) r.coeffs() = -r.coeffs();
    const Eigen::Vector3d t = T.translation();
    Eigen::Quaterniond d = Eigen::Quaterniond(0.0, t.x(), t.y(), t.z()) * r;
    d.coeffs() *= 0.5;
    br += w[j] * r.coeffs();
    bd += w[j] * d.coeffs();
  }
  const double n = br.norm();
  Eigen::Quaterniond qr, qd;
  qr.coeffs() = br / n;
  qd.coeffs() = bd / n;
  return qr.toRotationMatrix() * x + 2.0 * (qd * qr.conjugate()).vec();
}

}  // namespace ffd::test
