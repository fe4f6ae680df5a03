// The stretch stage (stretch.hpp; docs/stack-format.md "stretch"). In t = (z - a)/(b - a) the slab's axial map is
// h(t) = t + (factor - 1) P(t), with P(t) = t or 3t² - 2t³: z' = a + (b - a) h(t). The map moves x along the axis by
// g(z) - z and, with preserve_volume, scales the part w across the axis by q = 1/sqrt(g'):
//   F(x) = x + (g(z) - z) axis + (q - 1) w,   q - 1 = -(g' - 1) / (sqrt(g') (1 + sqrt(g')))  (no cancellation).
// Derivatives: g' = 1 + (factor - 1) P'(t), g'' = (factor - 1) P''(t) / (b - a), q' = -g'' / (2 g'^(3/2)).
#include "ffd/kernel/stages/stretch/stretch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

namespace {

// Newton steps before the bracketed root of h(t) = w is taken as found (bisection halves the bracket each time
// Newton leaves it; 200 halvings reach any double).
constexpr int kRootIterations = 200;
// Roots closer than this (in t) are one.
constexpr double kSameRoot = 1e-13;

}  // namespace

StretchStage::StretchStage(AxialFrame frame, TrimProfile profile, double factor, bool preserve_volume, std::string name)
    : frame_(std::move(frame)), profile_(profile), factor_(factor), preserve_volume_(preserve_volume),
      name_(std::move(name)) {
  if (!std::isfinite(factor) || !(factor > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << "stretch: the factor " << factor << " must be finite and > 0";
    throw InvalidArgument(os.str());
  }
  if (preserve_volume && !(min_axial_derivative() > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << "stretch: with preserve_volume the smooth profile needs factor > 1/3 (dz'/dz = 1 + 1.5 (factor - 1) = "
       << min_axial_derivative() << " at the slab's middle must stay positive), not " << factor;
    throw InvalidArgument(os.str());
  }
}

double StretchStage::axial_map(double z) const {
  if (!(z > profile_.a())) return z;
  return z + (factor_ - 1.0) * profile_.length() * profile_.value(z);
}

double StretchStage::axial_derivative(double z) const { return 1.0 + (factor_ - 1.0) * profile_.slope(z); }

double StretchStage::min_axial_derivative() const {
  return profile_.kind() == ProfileKind::Linear ? std::min(1.0, factor_) : std::min(1.0, 1.0 + 1.5 * (factor_ - 1.0));
}

bool StretchStage::is_global() const {
  return preserve_volume_ && profile_.kind() == ProfileKind::Linear && factor_ != 1.0;
}

namespace {

// q - 1 for q = 1/sqrt(g'), from g' - 1 (formed directly by the caller).
double cross_scale_minus_one(double gp_minus_one) {
  const double r = std::sqrt(1.0 + gp_minus_one);
  return -gp_minus_one / (r * (1.0 + r));
}

}  // namespace

Vec3 StretchStage::map(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (!(z > profile_.a())) return x;  // the identity below the slab, bit for bit
  const double c = factor_ - 1.0;
  Vec3 y = x + (c * profile_.length() * profile_.value(z)) * frame_.axis();
  if (preserve_volume_) {
    const Vec3 w = (x - frame_.origin()) - z * frame_.axis();
    y += cross_scale_minus_one(c * profile_.slope(z)) * w;
  }
  return y;
}

void StretchStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const Vec3 l = frame_.to_local(x);
  if (!(l.z() > profile_.a())) {
    y = x;
    J = Mat3::Identity();
    return;
  }
  y = map(x);
  const double c = factor_ - 1.0;
  const double gp_minus_one = c * profile_.slope(l.z()), gp = 1.0 + gp_minus_one;
  Mat3 Jl = Mat3::Identity();
  Jl(2, 2) = gp;
  if (preserve_volume_) {
    const double q = 1.0 + cross_scale_minus_one(gp_minus_one);
    const double gpp = c * profile_.slope_derivative(l.z()) / profile_.length();
    const double dq = -0.5 * gpp * q * q * q;  // -g'' / (2 g'^(3/2)), q³ = g'^(-3/2)
    Jl(0, 0) = q;
    Jl(1, 1) = q;
    Jl(0, 2) = dq * l.x();
    Jl(1, 2) = dq * l.y();
  }
  J = frame_.to_world_jacobian(Jl);
}

Mat3 StretchStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

std::vector<double> StretchStage::slab_roots(double w) const {
  const double c = factor_ - 1.0;
  std::vector<double> roots;
  if (profile_.kind() == ProfileKind::Linear) {
    const double t = w / factor_;
    if (t >= 0.0 && t <= 1.0) roots.push_back(t);
    return roots;
  }
  const auto h = [c](double t) { return t + c * t * t * (3.0 - 2.0 * t); };
  const auto dh = [c](double t) { return 1.0 + 6.0 * c * t * (1.0 - t); };
  // Monotone pieces of h: split at its critical points, 1 + 6c t(1-t) = 0, which lie in (0, 1) when c < -2/3.
  std::vector<double> ends{0.0};
  if (c < -2.0 / 3.0) {
    const double r = std::sqrt(std::max(0.0, 0.25 + 1.0 / (6.0 * c)));
    ends.push_back(0.5 - r);
    ends.push_back(0.5 + r);
  }
  ends.push_back(1.0);
  for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
    double lo = ends[k], hi = ends[k + 1];
    double flo = h(lo) - w, fhi = h(hi) - w;
    if (flo == 0.0 || fhi == 0.0) {
      const double t = flo == 0.0 ? lo : hi;
      if (roots.empty() || std::abs(roots.back() - t) > kSameRoot) roots.push_back(t);
      continue;
    }
    if ((flo > 0.0) == (fhi > 0.0)) continue;
    // Safeguarded Newton: a Newton step that leaves the bracket is replaced by its midpoint; the bracket shrinks
    // every step, and the loop ends when it no longer can (adjacent doubles) or the value is exact.
    double t = lo + (hi - lo) * (-flo) / (fhi - flo);
    for (int it = 0; it < kRootIterations; ++it) {
      const double f = h(t) - w;
      if (f == 0.0) break;
      if ((f > 0.0) == (flo > 0.0)) {
        lo = t;
        flo = f;
      } else {
        hi = t;
      }
      const double d = dh(t);
      double next = d != 0.0 ? t - f / d : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == t || !(next > lo && next < hi)) break;
      t = next;
    }
    if (roots.empty() || std::abs(roots.back() - t) > kSameRoot) roots.push_back(t);
  }
  return roots;
}

Vec3 StretchStage::preimage_at(const Vec3& y, double z_image, double z) const {
  Vec3 x = y + (z - z_image) * frame_.axis();
  if (preserve_volume_) {
    // The cross part of y is q(z) times that of x: multiply back by sqrt(g'(z)).
    const double gp_minus_one = (factor_ - 1.0) * profile_.slope(z);
    const double r = std::sqrt(1.0 + gp_minus_one);
    const Vec3 w = (y - frame_.origin()) - z_image * frame_.axis();
    x += (gp_minus_one / (r + 1.0)) * w;
  }
  return x;
}

std::vector<Vec3> StretchStage::all_preimages(const Vec3& y, const InverseOptions&) const {
  std::vector<Vec3> out;
  if (!y.allFinite()) return out;
  const double a = profile_.a(), L = profile_.length();
  const double zi = frame_.axial(y), tail_shift = (factor_ - 1.0) * L;
  if (!(zi > a)) out.push_back(y);
  for (const double t : slab_roots((zi - a) / L)) {
    const double z = a + t * L;
    if (t == 0.0 && !(zi > a)) continue;  // the lower tail's point again
    if (t == 1.0 && zi - tail_shift >= profile_.b()) continue;  // the upper tail's, added below
    out.push_back(preimage_at(y, zi, z));
  }
  if (zi - tail_shift >= profile_.b()) out.push_back(y - tail_shift * frame_.axis());
  return out;
}

InverseResult StretchStage::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  if (!y.allFinite()) return r;  // Failed, NaN
  const double zi = frame_.axial(y);
  if (!(zi > profile_.a())) {
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  }
  const double a = profile_.a(), L = profile_.length(), tail_shift = (factor_ - 1.0) * L;
  if (min_axial_derivative() > 0.0) {
    // g is increasing: the upper tail holds z' >= g(b), the slab the rest, one root.
    if (zi - tail_shift >= profile_.b()) {
      r.point = y - tail_shift * frame_.axis();
    } else {
      const std::vector<double> roots = slab_roots((zi - a) / L);
      if (roots.empty()) return r;  // cannot happen for a finite y: h maps [0, 1] onto [0, factor]
      r.point = preimage_at(y, zi, a + roots.front() * L);
    }
  } else {
    const std::vector<Vec3> all = all_preimages(y, options);
    if (all.empty()) return r;
    r.point = all.front();
  }
  r.status = InverseStatus::Converged;
  r.residual = (map(r.point) - y).norm();
  return r;
}

ValidityReport StretchStage::certify(const CertifyOptions&) const {
  ValidityReport r;
  r.rule = "stretch_closed_form";
  const double gmin = min_axial_derivative();
  if (!(gmin > 0.0)) {
    // Only the smooth profile without preserve_volume gets here (the constructor refuses the rest): g' is smallest
    // at the slab's middle, on every point of that plane.
    const double mid = 0.5 * (profile_.a() + profile_.b());
    const Vec3 at = frame_.to_world(Vec3(0.0, 0.0, mid));
    r.verdict = Verdict::Fold;
    r.folds.push_back(Fold{at, axial_derivative(mid)});
    r.min_det_found = axial_derivative(mid);
    std::ostringstream os;
    os.precision(6);
    os << "dz'/dz = 1 + 1.5 (factor - 1) = " << r.min_det_found
       << " <= 0 at the slab's middle: the smooth profile folds the slab for factor <= 1/3";
    r.detail = os.str();
    return r;
  }
  r.verdict = Verdict::Valid;
  const double det_min = preserve_volume_ ? 1.0 : gmin;
  r.min_det_lower_bound = det_min * (1.0 - kProceduralBoundSlack);
  r.min_det_found = det_min;
  r.jacobian_positive = true;
  r.injective = true;
  if (preserve_volume_) {
    r.detail = "det J = 1: dz'/dz >= " + std::to_string(gmin) + " > 0 and the cross-section scales by 1/sqrt(dz'/dz)";
    if (is_global())
      r.detail += "; the linear profile tears at the trim planes, so the stage is global: the solid must lie strictly "
                  "between them";
  } else {
    r.detail = "det J = dz'/dz >= " + std::to_string(gmin) + " > 0: each plane across the axis moves along it in order";
  }
  return r;
}

double StretchStage::lipschitz_bound() const {
  const double c = factor_ - 1.0;
  if (c == 0.0) return 1.0;
  if (!preserve_volume_) {
    // J = diag(1, 1, g'), |g'| <= max(1, largest g') since the smallest g' is >= 1 - 1.5 > -1.
    return std::max(1.0, 1.0 + c * (profile_.kind() == ProfileKind::Linear ? 1.0 : 1.5)) *
           (1.0 + kProceduralBoundSlack);
  }
  if (profile_.kind() == ProfileKind::Smooth) return std::numeric_limits<double>::infinity();
  // The global linear stage, over its region (the closed slab): J = diag(q, q, factor), q = 1/sqrt(factor).
  return std::max(factor_, 1.0 / std::sqrt(factor_)) * (1.0 + kProceduralBoundSlack);
}

double StretchStage::lipschitz_bound_within(const Frame& box) const {
  const double c = factor_ - 1.0;
  if (c == 0.0) return 1.0;
  const AxialExtent x = axial_extent(frame_, box);
  const double a = profile_.a(), b = profile_.b(), L = profile_.length();
  const bool meets_slab = x.z_hi >= a && x.z_lo <= b;
  if (!meets_slab) return 1.0;  // the identity or a translation
  // g' over the box's z range lies between 1 and 1 + c·(largest P' there).
  const double pmax = profile_.max_derivative(x.z_lo, x.z_hi) * L;
  const double g_hi = std::max(1.0, 1.0 + c * pmax), g_lo = std::min(1.0, 1.0 + c * pmax);
  if (!preserve_volume_) return g_hi * (1.0 + kProceduralBoundSlack);
  if (profile_.kind() == ProfileKind::Linear) {
    // The tearing stage: Lipschitz only on one side of each trim plane.
    if (x.z_lo < a || x.z_hi > b) return std::numeric_limits<double>::infinity();
    return std::max(factor_, 1.0 / std::sqrt(factor_)) * (1.0 + kProceduralBoundSlack);
  }
  // Turning the (d, e) plane so that the z column's cross part lies along d: the norm of [[q, |q'| r], [0, g']],
  // monotone in q, |q'| r and g'; q <= 1/sqrt(g_lo), |q'| = |g''| / (2 g'^(3/2)) with |g''| <= 6|c| / (b - a).
  const double q_max = 1.0 / std::sqrt(g_lo);
  const double dq_max = 0.5 * (6.0 * std::abs(c) / L) * q_max * q_max * q_max;
  return upper_triangular_norm(q_max, dq_max * x.r_max, g_hi) * (1.0 + kProceduralBoundSlack);
}

std::vector<Plane> StretchStage::kink_planes() const {
  if (factor_ == 1.0) return {};  // the identity
  return trim_planes(frame_, profile_);
}

}  // namespace ffd::kernel
