// The twist stage (twist.hpp; docs/stack-format.md "twist"). With w = (x - origin) - z·axis the part of x across the
// axis, the rotation by φ about the axis is Rodrigues' formula for a vector orthogonal to it:
//   F(x) = x + (cos φ - 1) w + sin φ (axis × w),   cos φ - 1 = -2 sin²(φ/2) (no cancellation for small φ).
#include "ffd/kernel/stages/twist/twist.hpp"

#include <cmath>
#include <limits>

namespace ffd::kernel {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The rotation of x about the frame's axis line by phi.
Vec3 rotate_about_axis(const AxialFrame& f, const Vec3& x, double z, double phi) {
  const Vec3 w = (x - f.origin()) - z * f.axis();
  const double h = std::sin(0.5 * phi);
  return x + (-2.0 * h * h) * w + std::sin(phi) * f.axis().cross(w);
}

}  // namespace

TwistStage::TwistStage(AxialFrame frame, TrimProfile profile, double angle_degrees, std::string name)
    : frame_(std::move(frame)), profile_(profile), angle_degrees_(angle_degrees), theta_(angle_degrees * (kPi / 180.0)),
      name_(std::move(name)) {
  if (!std::isfinite(angle_degrees) || !std::isfinite(theta_)) throw InvalidArgument("twist: the angle must be finite");
}

Vec3 TwistStage::map(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (!(z > profile_.a())) return x;  // the identity below the slab, bit for bit
  return rotate_about_axis(frame_, x, z, theta_ * profile_.value(z));
}

void TwistStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const Vec3 l = frame_.to_local(x);
  if (!(l.z() > profile_.a())) {
    y = x;
    J = Mat3::Identity();
    return;
  }
  const double phi = theta_ * profile_.value(l.z()), dphi = theta_ * profile_.derivative(l.z());
  const double c = std::cos(phi), s = std::sin(phi);
  y = rotate_about_axis(frame_, x, l.z(), phi);
  // Local Jacobian of (d, e, z) -> (c d - s e, s d + c e, z): the rotation, and the z column φ' times the rotated
  // point turned by a quarter.
  Mat3 Jl;
  Jl << c, -s, -dphi * (s * l.x() + c * l.y()),  //
      s, c, dphi * (c * l.x() - s * l.y()),        //
      0.0, 0.0, 1.0;
  J = frame_.to_world_jacobian(Jl);
}

Mat3 TwistStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

InverseResult TwistStage::inverse(const Vec3& y, const InverseOptions&) const {
  InverseResult r;
  if (!y.allFinite()) return r;  // Failed, NaN
  const double z = frame_.axial(y);
  if (!(z > profile_.a())) {
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  }
  // z is unchanged by the map, so φ(z) is known and the rotation is undone exactly.
  r.point = rotate_about_axis(frame_, y, z, -theta_ * profile_.value(z));
  r.status = InverseStatus::Converged;
  r.residual = (map(r.point) - y).norm();
  return r;
}

std::vector<Vec3> TwistStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  const InverseResult r = inverse(y, options);
  return r.ok() ? std::vector<Vec3>{r.point} : std::vector<Vec3>{};
}

ValidityReport TwistStage::certify(const CertifyOptions&) const {
  ValidityReport r;
  r.verdict = Verdict::Valid;
  r.rule = "twist_closed_form";
  r.detail = "det J = 1 everywhere; each plane across the axis is rotated rigidly onto itself";
  r.min_det_lower_bound = 1.0;
  r.min_det_found = 1.0;
  r.jacobian_positive = true;
  r.injective = true;
  return r;
}

double TwistStage::lipschitz_bound() const {
  return theta_ == 0.0 ? 1.0 : std::numeric_limits<double>::infinity();
}

double TwistStage::lipschitz_bound_within(const Frame& box) const {
  // J = Q [[I2, u], [0, 1]] with Q orthogonal (the rotation) and |u| = |φ'| r: its norm is that of [[1, |φ'| r], [0, 1]],
  // monotone in |φ'| r, so the largest |φ'| over the box's z range times the largest r bounds it. The map is
  // continuous and piecewise C1 on the convex box, so sup |J| bounds the Lipschitz constant there.
  const AxialExtent x = axial_extent(frame_, box);
  const double k = std::abs(theta_) * profile_.max_derivative(x.z_lo, x.z_hi) * x.r_max;
  return upper_triangular_norm(1.0, k, 1.0) * (1.0 + kProceduralBoundSlack);
}

std::vector<Plane> TwistStage::kink_planes() const {
  if (theta_ == 0.0) return {};  // the identity (twist, bend) or a map without kinks
  return trim_planes(frame_, profile_);
}

}  // namespace ffd::kernel
