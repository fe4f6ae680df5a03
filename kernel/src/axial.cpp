// The axial frame and trim profile of the procedural stages (axial.hpp, docs/stack-format.md "Procedural stages").
#include "ffd/kernel/axial.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ffd::kernel {

namespace {

std::string vec_string(const Vec3& v) {
  std::ostringstream os;
  os.precision(17);
  os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return os.str();
}

}  // namespace

AxialFrame::AxialFrame(const Vec3& origin, const Vec3& axis, const Vec3& toward)
    : origin_(origin), given_axis_(axis), given_toward_(toward) {
  if (!origin.allFinite() || !axis.allFinite() || !toward.allFinite())
    throw InvalidArgument("axial frame: origin, axis and toward must be finite");
  // stableNorm: components near the largest double have a finite length that the plain norm overflows.
  const double na = axis.stableNorm(), nt = toward.stableNorm();
  if (!(na > 0.0)) throw InvalidArgument("axial frame: the axis " + vec_string(axis) + " is zero");
  if (!(nt > 0.0)) throw InvalidArgument("axial frame: toward " + vec_string(toward) + " is zero");
  if (!std::isfinite(na) || !std::isfinite(nt))
    throw InvalidArgument("axial frame: the axis and toward must have a finite length");
  z_ = axis / na;
  const Vec3 t = toward / nt;
  // |sin| of the angle between the two directions; below the threshold `toward` gives no direction across the axis.
  const double sine = z_.cross(t).norm();
  if (!(sine >= kParallel)) {
    std::ostringstream os;
    os << "axial frame: toward " << vec_string(toward) << " is parallel to the axis " << vec_string(axis)
       << " (|sin| of their angle is " << sine << ", below " << kParallel << ")";
    throw InvalidArgument(os.str());
  }
  // Gram–Schmidt, twice: one pass loses orthogonality when toward is nearly parallel to the axis.
  Vec3 d = t - z_.dot(t) * z_;
  d -= z_.dot(d) * z_;
  d_ = d.normalized();
  e_ = z_.cross(d_);
  rotation_.col(0) = d_;
  rotation_.col(1) = e_;
  rotation_.col(2) = z_;
}

std::string_view to_string(ProfileKind kind) { return kind == ProfileKind::Linear ? "linear" : "smooth"; }

TrimProfile::TrimProfile(double a, double b, ProfileKind kind) : a_(a), b_(b), length_(b - a), kind_(kind) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(length_))
    throw InvalidArgument("trim profile: the range [a, b] must be finite");
  if (!(a < b)) {
    std::ostringstream os;
    os.precision(17);
    os << "trim profile: the range [" << a << ", " << b << "] needs a < b";
    throw InvalidArgument(os.str());
  }
  if (!(std::abs(a) <= kMaxCoordinate && std::abs(b) <= kMaxCoordinate)) {
    std::ostringstream os;
    os.precision(17);
    os << "trim profile: the range [" << a << ", " << b << "] goes beyond ±" << kMaxCoordinate << " model units";
    throw InvalidArgument(os.str());
  }
}

double TrimProfile::value(double z) const {
  if (z <= a_) return 0.0;
  if (z >= b_) return 1.0;
  const double t = (z - a_) / length_;
  return kind_ == ProfileKind::Linear ? t : t * t * (3.0 - 2.0 * t);
}

double TrimProfile::derivative(double z) const {
  if (z < a_ || z > b_) return 0.0;
  if (kind_ == ProfileKind::Linear) return 1.0 / length_;
  const double t = (z - a_) / length_;
  return 6.0 * t * (1.0 - t) / length_;
}

double TrimProfile::second_derivative(double z) const {
  if (kind_ == ProfileKind::Linear || z < a_ || z > b_) return 0.0;
  const double t = (z - a_) / length_;
  return (6.0 - 12.0 * t) / (length_ * length_);
}

double TrimProfile::slope(double z) const {
  if (z < a_ || z > b_) return 0.0;
  if (kind_ == ProfileKind::Linear) return 1.0;
  const double t = (z - a_) / length_;
  return 6.0 * t * (1.0 - t);
}

double TrimProfile::slope_derivative(double z) const {
  if (kind_ == ProfileKind::Linear || z < a_ || z > b_) return 0.0;
  return 6.0 - 12.0 * ((z - a_) / length_);
}

double TrimProfile::max_derivative() const { return (kind_ == ProfileKind::Linear ? 1.0 : 1.5) / length_; }

double TrimProfile::max_derivative(double z1, double z2) const {
  const double lo = std::max(z1, a_), hi = std::min(z2, b_);
  if (!(lo <= hi)) return 0.0;
  if (kind_ == ProfileKind::Linear) return 1.0 / length_;
  // 6t(1-t) rises to its peak at t = 1/2 and falls after: the largest value is at the peak or the nearer end.
  const double tl = (lo - a_) / length_, th = (hi - a_) / length_;
  const double t = std::clamp(0.5, tl, th);
  return 6.0 * t * (1.0 - t) / length_;
}

double TrimProfile::max_abs_second_derivative() const {
  return kind_ == ProfileKind::Linear ? 0.0 : 6.0 / (length_ * length_);
}

Frame slab_region(const AxialFrame& frame, const TrimProfile& profile) {
  const double h = kSlabRegionHalfWidth * profile.length();
  Mat3 axes;
  axes.col(0) = 2.0 * h * frame.toward();
  axes.col(1) = 2.0 * h * frame.side();
  axes.col(2) = profile.length() * frame.axis();
  return Frame(frame.to_world(Vec3(-h, -h, profile.a())), axes);
}

std::vector<Plane> trim_planes(const AxialFrame& frame, const TrimProfile& profile) {
  const double at = frame.axis().dot(frame.origin());
  return {Plane{frame.axis(), at + profile.a()}, Plane{frame.axis(), at + profile.b()}};
}

AxialExtent axial_extent(const AxialFrame& frame, const Frame& box) {
  const double inf = std::numeric_limits<double>::infinity();
  AxialExtent x{inf, -inf, inf, -inf, 0.0};
  for (int c = 0; c < 8; ++c) {
    const Vec3 l = frame.to_local(box.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)));
    x.d_lo = std::min(x.d_lo, l.x());
    x.d_hi = std::max(x.d_hi, l.x());
    x.z_lo = std::min(x.z_lo, l.z());
    x.z_hi = std::max(x.z_hi, l.z());
    x.r_max = std::max(x.r_max, std::hypot(l.x(), l.y()));
  }
  return x;
}

double upper_triangular_norm(double a, double b, double c) {
  const double s = a * a + b * b + c * c;
  const double disc = std::max(0.0, (s - 2.0 * a * c) * (s + 2.0 * a * c));
  return std::sqrt(0.5 * (s + std::sqrt(disc)));
}

}  // namespace ffd::kernel
