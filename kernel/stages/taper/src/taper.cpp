// The taper stage (taper.hpp; docs/stack-format.md "taper"). With w = (x - origin) - z·axis the part of x across the
// axis (or its d component alone for "toward"), F(x) = x + (s(z) - 1) w with s - 1 = (scale - 1) p(z) formed directly,
// so a small taper keeps its precision; the inverse is x = y - ((s - 1) / s) w(y).
#include "ffd/kernel/stages/taper/taper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

std::string_view to_string(TaperDirections directions) {
  return directions == TaperDirections::Both ? "both" : "toward";
}

TaperStage::TaperStage(AxialFrame frame, TrimProfile profile, double scale, TaperDirections directions,
                       std::string name)
    : frame_(std::move(frame)), profile_(profile), scale_(scale), directions_(directions), name_(std::move(name)) {
  if (!std::isfinite(scale) || !(scale > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << "taper: the scale " << scale << " must be finite and > 0";
    throw InvalidArgument(os.str());
  }
}

namespace {

// The part of x - origin the taper scales: across the axis (both) or along toward' only.
Vec3 scaled_part(const AxialFrame& f, TaperDirections dirs, const Vec3& x, double z) {
  const Vec3 v = x - f.origin();
  return dirs == TaperDirections::Both ? Vec3(v - z * f.axis()) : Vec3(f.toward().dot(v) * f.toward());
}

}  // namespace

Vec3 TaperStage::map(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (!(z > profile_.a())) return x;  // the identity below the slab, bit for bit
  return x + ((scale_ - 1.0) * profile_.value(z)) * scaled_part(frame_, directions_, x, z);
}

void TaperStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const Vec3 l = frame_.to_local(x);
  if (!(l.z() > profile_.a())) {
    y = x;
    J = Mat3::Identity();
    return;
  }
  const double sm1 = (scale_ - 1.0) * profile_.value(l.z()), s = 1.0 + sm1;
  const double ds = (scale_ - 1.0) * profile_.derivative(l.z());
  y = x + sm1 * scaled_part(frame_, directions_, x, l.z());
  const bool both = directions_ == TaperDirections::Both;
  Mat3 Jl;
  Jl << s, 0.0, ds * l.x(),                         //
      0.0, both ? s : 1.0, both ? ds * l.y() : 0.0,  //
      0.0, 0.0, 1.0;
  J = frame_.to_world_jacobian(Jl);
}

Mat3 TaperStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

InverseResult TaperStage::inverse(const Vec3& y, const InverseOptions&) const {
  InverseResult r;
  if (!y.allFinite()) return r;  // Failed, NaN
  const double z = frame_.axial(y);
  if (!(z > profile_.a())) {
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  }
  // z is unchanged by the map, so s(z) is known; s >= min(1, scale) > 0.
  const double sm1 = (scale_ - 1.0) * profile_.value(z);
  r.point = y - (sm1 / (1.0 + sm1)) * scaled_part(frame_, directions_, y, z);
  r.status = InverseStatus::Converged;
  r.residual = (map(r.point) - y).norm();
  return r;
}

std::vector<Vec3> TaperStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  const InverseResult r = inverse(y, options);
  return r.ok() ? std::vector<Vec3>{r.point} : std::vector<Vec3>{};
}

ValidityReport TaperStage::certify(const CertifyOptions&) const {
  ValidityReport r;
  const double smin = std::min(1.0, scale_);
  const double det_min = directions_ == TaperDirections::Both ? smin * smin : smin;
  r.verdict = Verdict::Valid;
  r.rule = "taper_closed_form";
  r.detail = std::string("det J = ") + (directions_ == TaperDirections::Both ? "s(z)^2" : "s(z)") +
             " with s between 1 and the scale > 0; each plane across the axis is scaled onto itself";
  r.min_det_lower_bound = det_min * (1.0 - kProceduralBoundSlack);
  r.min_det_found = det_min;  // attained below the slab (1) or above it (the end scale)
  r.jacobian_positive = true;
  r.injective = true;
  return r;
}

double TaperStage::lipschitz_bound() const {
  return scale_ == 1.0 ? 1.0 : std::numeric_limits<double>::infinity();
}

double TaperStage::lipschitz_bound_within(const Frame& box) const {
  // Turning the (d, e) plane so that the z column's cross part lies along d, J becomes [[s, 0, s'|w|], [0, s or 1, 0],
  // [0, 0, 1]], whose norm is that of [[s, s'|w|], [0, 1]] (>= s and >= 1): monotone in s and s'|w|. s is monotone in
  // z, so its largest value over the box's z range is at an end; |w| <= r (both) or |d| (toward), largest at a corner.
  const AxialExtent x = axial_extent(frame_, box);
  const double s_max = std::max({1.0, scale_at(x.z_lo), scale_at(x.z_hi)});
  const double reach = directions_ == TaperDirections::Both ? x.r_max : std::max(std::abs(x.d_lo), std::abs(x.d_hi));
  const double k = std::abs(scale_ - 1.0) * profile_.max_derivative(x.z_lo, x.z_hi) * reach;
  return upper_triangular_norm(s_max, k, 1.0) * (1.0 + kProceduralBoundSlack);
}

std::vector<Plane> TaperStage::kink_planes() const {
  if (scale_ == 1.0) return {};  // the identity (twist, bend) or a map without kinks
  return trim_planes(frame_, profile_);
}

}  // namespace ffd::kernel
