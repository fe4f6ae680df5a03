// The bend stage's map, Jacobian and inverse (bend.hpp; docs/stack-format.md "bend"). Bending-plane vectors are
// (d, z) pairs; φ = θ p(z), T = (sin φ, cos φ), n = (cos φ, -sin φ), κ = θ p'(z).
//
// The bent axis c(z):
// - linear profile: a circular arc, c(z) = (0, a) + ((1 - cos φ)/κ, sin φ/κ), written with s = z - a as
//   (s sin(φ/2) sinc(φ/2), s sinc(φ)), exact to rounding for every θ (no division by a small κ);
// - smooth profile: ∫ (sin φ, cos φ) of a cubic φ has no closed form. The slab is cut into M = max(8, ⌈16|θ|⌉)
//   equal pieces in t = (z - a)/(b - a); c at their ends is tabulated once (compensated sums of 12-point
//   Gauss–Legendre rules), and c(z) is the table entry below t plus one 12-point rule over the rest of its piece.
//   Error: the integrand is entire; on the Bernstein ellipse ρ = 8 of a piece (half-width h/2, h <= 1/(16|θ|),
//   h <= 1/8) |Im φ| <= 0.31, so |sin|, |cos| <= 1.05 there, and the Gauss error bound (64/15) M ρ^(-2n) / (ρ² - 1)
//   (Trefethen 2008) gives below 2e-23 of the piece's length: far below rounding, which is what remains
//   (about 1e-16 (b - a) per tabulated piece summed, compensated).
//
// The inverse looks for every (z, d) with c(z) + d n(z) = Y: the lower tail (Y_z <= a, d = Y_d), the upper tail (the
// rigid motion undone) and the slab's roots of f(z) = (Y - c(z))·T(z), whose derivative is f' = -(1 - κ d)
// (a root is a critical point of the distance from Y to the bent axis; f' < 0 at the near-side ones). Linear: the
// roots are the polar angles of Y about the centre of curvature (R, a), R = (b - a)/θ, and their 2π shifts in
// range, each polished by two Newton steps (the polar form loses digits in d when R is large). Smooth: f is sampled
// on pieces turning by at most π/2 and each sign change is solved by a bracketed Newton (bisection when a step
// leaves the bracket). The inverse returns the candidate with the smallest |d|, the closest point of the bent axis.
#include "ffd/kernel/stages/bend/bend.hpp"

#include "ffd/kernel/quadrature.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

namespace {

using Vec2 = Eigen::Vector2d;

constexpr double kPi = 3.14159265358979323846;
// Gauss–Legendre points per piece of the smooth profile's curve (see above).
constexpr int kCurveRulePoints = 12;
// Newton steps of the bracketed slab root and of the polish.
constexpr int kRootIterations = 100;
constexpr int kPolishSteps = 3;
// Preimages closer than this (relative to b - a) are one.
constexpr double kSamePreimage = 1e-9;

double sinc(double x) {
  if (std::abs(x) < 1e-4) {
    const double x2 = x * x;
    return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0);
  }
  return std::sin(x) / x;
}

// ∫_{t0}^{t1} (sin φ, cos φ) dτ, φ = θ (3τ² - 2τ³), by the 12-point Gauss–Legendre rule.
Vec2 smooth_piece(double theta, double t0, double t1) {
  const LineRule& rule = gauss_legendre_01(kCurveRulePoints);
  const double h = t1 - t0;
  double sd = 0.0, sz = 0.0;
  for (int i = 0; i < kCurveRulePoints; ++i) {
    const double tau = t0 + h * rule.nodes[i];
    const double phi = theta * tau * tau * (3.0 - 2.0 * tau);
    sd += rule.weights[i] * std::sin(phi);
    sz += rule.weights[i] * std::cos(phi);
  }
  return Vec2(h * sd, h * sz);
}

int smooth_pieces(double theta) { return std::max(8, static_cast<int>(std::ceil(16.0 * std::abs(theta)))); }

}  // namespace

BendStage::BendStage(AxialFrame frame, TrimProfile profile, double angle_degrees, std::string name)
    : frame_(std::move(frame)), profile_(profile), angle_degrees_(angle_degrees), theta_(angle_degrees * (kPi / 180.0)),
      name_(std::move(name)) {
  if (!std::isfinite(angle_degrees)) throw InvalidArgument("bend: the angle must be finite");
  if (!(std::abs(angle_degrees) <= kMaxDegrees)) {
    std::ostringstream os;
    os.precision(17);
    os << "bend: the angle " << angle_degrees << " degrees is beyond the limit of ±" << kMaxDegrees << " degrees";
    throw InvalidArgument(os.str());
  }
  if (profile_.kind() == ProfileKind::Smooth) {
    const int m = smooth_pieces(theta_);
    auto table = std::make_shared<std::vector<Vec2>>(static_cast<std::size_t>(m) + 1, Vec2::Zero());
    // Neumaier's compensated sum of the pieces, per component.
    Vec2 sum = Vec2::Zero(), comp = Vec2::Zero();
    for (int k = 0; k < m; ++k) {
      const Vec2 piece = smooth_piece(theta_, double(k) / m, double(k + 1) / m);
      for (int c = 0; c < 2; ++c) {
        const double t = sum[c] + piece[c];
        comp[c] += std::abs(sum[c]) >= std::abs(piece[c]) ? (sum[c] - t) + piece[c] : (piece[c] - t) + sum[c];
        sum[c] = t;
      }
      (*table)[static_cast<std::size_t>(k) + 1] = sum + comp;
    }
    table_ = std::move(table);
  }
  end_ = slab_curve(profile_.b());
}

double BendStage::min_radius() const {
  if (theta_ == 0.0) return std::numeric_limits<double>::infinity();
  return 1.0 / (std::abs(theta_) * profile_.max_derivative());
}

Vec2 BendStage::slab_curve(double z) const {
  const double a = profile_.a(), L = profile_.length();
  if (profile_.kind() == ProfileKind::Linear) {
    const double s = std::clamp(z - a, 0.0, L), phi = tangent_angle(z);
    return Vec2(s * std::sin(0.5 * phi) * sinc(0.5 * phi), a + s * sinc(phi));
  }
  const auto& table = *table_;
  const int m = static_cast<int>(table.size()) - 1;
  const double t = std::clamp((z - a) / L, 0.0, 1.0);
  const int k = std::min(m - 1, static_cast<int>(t * m));
  const Vec2 c = table[static_cast<std::size_t>(k)] + smooth_piece(theta_, double(k) / m, t);
  return Vec2(L * c.x(), a + L * c.y());
}

Vec2 BendStage::axis_curve(double z) const {
  if (!(z > profile_.a())) return Vec2(0.0, z);
  if (z >= profile_.b()) return end_ + (z - profile_.b()) * Vec2(std::sin(theta_), std::cos(theta_));
  return slab_curve(z);
}

Vec3 BendStage::map_local(const Vec3& l) const {
  const double z = l.z();
  if (!(z > profile_.a())) return l;
  const double phi = z >= profile_.b() ? theta_ : tangent_angle(z);
  const double c = std::cos(phi), s = std::sin(phi);
  const Vec2 base = z >= profile_.b() ? Vec2(end_ + (z - profile_.b()) * Vec2(s, c)) : slab_curve(z);
  return Vec3(base.x() + l.x() * c, l.y(), base.y() - l.x() * s);
}

Vec3 BendStage::map(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (!(z > profile_.a())) return x;  // the identity below the slab, bit for bit
  return frame_.to_world(map_local(frame_.to_local(x)));
}

void BendStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const Vec3 l = frame_.to_local(x);
  if (!(l.z() > profile_.a())) {
    y = x;
    J = Mat3::Identity();
    return;
  }
  y = frame_.to_world(map_local(l));
  const double phi = l.z() >= profile_.b() ? theta_ : tangent_angle(l.z());
  const double c = std::cos(phi), s = std::sin(phi);
  // Columns: dF/dd = n, dF/de = ê, dF/dz = (1 - κ d) T (dc/dz = T, dn/dz = -κ T).
  const double stretch = 1.0 - curvature(l.z()) * l.x();
  Mat3 Jl;
  Jl << c, 0.0, stretch * s,  //
      0.0, 1.0, 0.0,            //
      -s, 0.0, stretch * c;
  J = frame_.to_world_jacobian(Jl);
}

Mat3 BendStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

double BendStage::polish(const Vec2& Y, double z, double lo, double hi) const {
  for (int i = 0; i < kPolishSteps; ++i) {
    const Vec2 c = slab_curve(z);
    const double phi = tangent_angle(z), sp = std::sin(phi), cp = std::cos(phi);
    const Vec2 r = Y - c;
    const double f = r.x() * sp + r.y() * cp, d = r.x() * cp - r.y() * sp;
    const double slope = 1.0 - curvature(z) * d;  // -f'
    if (!(std::abs(slope) > 1e-6)) break;             // near a fold the polar value is the better one
    const double next = std::clamp(z + f / slope, lo, hi);
    if (next == z) break;
    z = next;
  }
  return z;
}

void BendStage::circle_roots(const Vec2& Y, std::vector<Candidate>& out) const {
  const double a = profile_.a(), b = profile_.b(), L = profile_.length();
  const double R = L / theta_;
  const Vec2 V = Y - Vec2(R, a);
  if (V.norm() == 0.0) return;  // the centre of curvature: on every normal of the arc (a fold point)
  const double lo = std::min(0.0, theta_), hi = std::max(0.0, theta_);
  const double slack = 1e-12 * std::max(1.0, std::abs(theta_));
  for (const double phi0 : {std::atan2(-V.y(), V.x()), std::atan2(V.y(), -V.x())}) {
    const double k_lo = std::ceil((lo - slack - phi0) / (2.0 * kPi)), k_hi = std::floor((hi + slack - phi0) / (2.0 * kPi));
    for (double k = k_lo; k <= k_hi; k += 1.0) {
      const double phi = phi0 + 2.0 * kPi * k;
      double z = std::clamp(a + L * (phi / theta_), a, b);
      z = polish(Y, z, a, b);
      const double ph = tangent_angle(z);
      const Vec2 r = Y - slab_curve(z);
      out.push_back(Candidate{z, r.x() * std::cos(ph) - r.y() * std::sin(ph), false});
    }
  }
}

void BendStage::slab_roots(const Vec2& Y, int pieces, std::vector<Candidate>& out) const {
  const double a = profile_.a(), L = profile_.length();
  struct Eval {
    double f, d, slope;
  };
  const auto eval = [&](double z) {
    const Vec2 r = Y - slab_curve(z);
    const double phi = tangent_angle(z), sp = std::sin(phi), cp = std::cos(phi);
    const double d = r.x() * cp - r.y() * sp;
    return Eval{r.x() * sp + r.y() * cp, d, 1.0 - curvature(z) * d};
  };
  double z_prev = a;
  Eval e_prev = eval(a);
  for (int j = 1; j <= pieces; ++j) {
    const double z_next = j == pieces ? profile_.b() : a + L * (double(j) / pieces);
    const Eval e_next = eval(z_next);
    if (e_prev.f == 0.0) out.push_back(Candidate{z_prev, e_prev.d, false});
    if (j == pieces && e_next.f == 0.0) out.push_back(Candidate{z_next, e_next.d, false});
    if (e_prev.f != 0.0 && e_next.f != 0.0 && (e_prev.f > 0.0) != (e_next.f > 0.0)) {
      // Bracketed Newton: f' = -(1 - κ d); a step outside the bracket is replaced by bisection.
      double lo = z_prev, hi = z_next, f_lo = e_prev.f;
      double z = lo + (hi - lo) * (e_prev.f / (e_prev.f - e_next.f));
      Eval e = eval(z);
      for (int it = 0; it < kRootIterations && e.f != 0.0; ++it) {
        if ((e.f > 0.0) == (f_lo > 0.0)) {
          lo = z;
          f_lo = e.f;
        } else {
          hi = z;
        }
        double next = e.slope != 0.0 ? z + e.f / e.slope : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (next == z || !(next > lo && next < hi)) break;
        z = next;
        e = eval(z);
      }
      out.push_back(Candidate{z, e.d, false});
    }
    z_prev = z_next;
    e_prev = e_next;
  }
}

std::vector<BendStage::Candidate> BendStage::candidates(const Vec3& l, int refine, double tolerance) const {
  std::vector<Candidate> found;
  const Vec2 Y(l.x(), l.z());
  const double a = profile_.a(), b = profile_.b(), L = profile_.length();
  if (!(Y.y() > a)) found.push_back(Candidate{Y.y(), Y.x(), true});
  {
    const Vec2 u = Y - end_;
    const double c = std::cos(theta_), s = std::sin(theta_);
    const double z = b + (u.x() * s + u.y() * c);
    if (z >= b) found.push_back(Candidate{z, u.x() * c - u.y() * s, false});
  }
  if (theta_ != 0.0) {
    if (profile_.kind() == ProfileKind::Linear && std::isfinite(L / theta_)) {
      circle_roots(Y, found);
    } else {
      const int pieces = std::max(2, static_cast<int>(std::ceil(1.5 * std::abs(theta_) / (0.5 * kPi))));
      slab_roots(Y, pieces * std::max(1, refine), found);
    }
  }
  // Verified and without repeats (a root on a trim plane is also the tail's point).
  std::vector<Candidate> out;
  for (const Candidate& c : found) {
    if (!c.lower && (map_local(Vec3(c.d, l.y(), c.z)) - l).norm() > tolerance) continue;
    const bool repeat = std::any_of(out.begin(), out.end(), [&](const Candidate& o) {
      return std::abs(o.z - c.z) <= kSamePreimage * L && std::abs(o.d - c.d) <= kSamePreimage * L;
    });
    if (!repeat) out.push_back(c);
  }
  return out;
}

namespace {

// The residual the inverse accepts: the contract's tolerance, or the rounding of the map at this distance from the
// origin (64 ulps), whichever is larger.
double accept_tolerance(const InverseOptions& options, double diameter, const Vec3& local) {
  return std::max(options.tolerance_rel * diameter,
                  64.0 * std::numeric_limits<double>::epsilon() * (local.norm() + diameter));
}

}  // namespace

InverseResult BendStage::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  if (!y.allFinite()) return r;  // Failed, NaN
  const Vec3 l = frame_.to_local(y);
  const auto identity = [&] {
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  };
  if (theta_ == 0.0) return identity();
  // The common cases first: a point whose preimage in a tail lies within the reach of the bent axis (turning < 180°,
  // σd < R_min, docs/stack-format.md "bend") has that as its closest preimage; otherwise every candidate is looked at.
  const double sigma = theta_ > 0 ? 1.0 : -1.0;
  const bool within_reach_possible = std::abs(theta_) < kPi;
  if (!(l.z() > profile_.a()) && within_reach_possible && sigma * l.x() < min_radius()) return identity();
  if (within_reach_possible) {
    const double c = std::cos(theta_), s = std::sin(theta_);
    const Eigen::Vector2d u = Eigen::Vector2d(l.x(), l.z()) - end_;
    const double z = profile_.b() + (u.x() * s + u.y() * c), d = u.x() * c - u.y() * s;
    if (z >= profile_.b() && sigma * d < min_radius()) {
      r.point = frame_.to_world(Vec3(d, l.y(), z));
      r.status = InverseStatus::Converged;
      r.residual = (map(r.point) - y).norm();
      return r;
    }
  }
  const std::vector<Candidate> all = candidates(l, 1, accept_tolerance(options, diameter(), l));
  if (all.empty()) return r;  // Failed
  const Candidate* best = &all.front();
  for (const Candidate& c : all)
    if (std::abs(c.d) < std::abs(best->d)) best = &c;
  if (best->lower) return identity();
  r.point = frame_.to_world(Vec3(best->d, l.y(), best->z));
  r.status = InverseStatus::Converged;
  r.residual = (map(r.point) - y).norm();
  return r;
}

std::vector<Vec3> BendStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  std::vector<Vec3> out;
  if (!y.allFinite()) return out;
  const Vec3 l = frame_.to_local(y);
  for (const Candidate& c : candidates(l, 8, accept_tolerance(options, diameter(), l)))
    out.push_back(c.lower ? y : frame_.to_world(Vec3(c.d, l.y(), c.z)));
  return out;
}

ValidityReport BendStage::certify(const CertifyOptions&) const {
  ValidityReport r;
  if (theta_ == 0.0) {
    r.verdict = Verdict::Valid;
    r.rule = "bend_zero_angle";
    r.detail = "angle 0: the identity";
    r.min_det_lower_bound = 1.0;
    r.min_det_found = 1.0;
    r.jacobian_positive = true;
    r.injective = true;
    return r;
  }
  r.verdict = Verdict::Undecided;
  r.rule = "bend_needs_solid";
  std::ostringstream os;
  os.precision(6);
  os << "det J = 1 - κ(z)·d > 0 only for d " << (theta_ > 0 ? "< " : "> ") << (theta_ > 0 ? "" : "-") << min_radius()
     << " (R_min = 1/max κ, model units along toward from the axis line)";
  if (std::abs(theta_) >= kPi) os << ", and for a bend of 180 degrees or more its tails must not meet";
  os << "; the certificate for a solid (certify_within a box holding it, ffd check --solid) decides";
  r.detail = os.str();
  return r;
}

double BendStage::lipschitz_bound() const {
  return theta_ == 0.0 ? 1.0 : std::numeric_limits<double>::infinity();
}

double BendStage::lipschitz_bound_within(const Frame& box) const {
  // J = [n ê T] diag(1, 1, 1 - κ d) with [n ê T] orthogonal: |J| = max(1, |1 - κ d|). With σd the signed distance
  // toward the bend and 0 <= |κ| <= k over the box's z range, 1 - |κ| σd lies in [1 - k max σd⁺, 1 + k max (-σd)⁺].
  const AxialExtent x = axial_extent(frame_, box);
  const double k = std::abs(theta_) * profile_.max_derivative(x.z_lo, x.z_hi);
  const double sd_lo = theta_ > 0 ? x.d_lo : -x.d_hi, sd_hi = theta_ > 0 ? x.d_hi : -x.d_lo;
  const double bound = std::max({1.0, 1.0 + k * std::max(0.0, -sd_lo), k * std::max(0.0, sd_hi) - 1.0});
  return bound * (1.0 + kProceduralBoundSlack);
}

std::vector<Plane> BendStage::kink_planes() const {
  if (theta_ == 0.0) return {};  // the identity (twist, bend) or a map without kinks
  return trim_planes(frame_, profile_);
}

}  // namespace ffd::kernel
