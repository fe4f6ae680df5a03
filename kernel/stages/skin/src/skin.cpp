// The skin stage's bones, map, Jacobian and inverse (skin.hpp; docs/stack-format.md "skin"). Quaternions are
// (w, x, y, z) with w the scalar part.
//
// A bone's motion x -> R x + c (c = p - R p + t) is the unit dual quaternion q̂ = r + ε d, d = ½ (0, c) r. The DQS
// blend b = (1 - w) q̂_0 + w q̂_1 (q̂_1 negated when r_0·r_1 < 0, the shorter way round) is divided by n = |b_r|
// and applied as x -> R(r) x + 2 vec(d r̄). Its derivatives in w, for the Jacobian, come from b' = q̂_1 - q̂_0 = δ:
//   r' = δ_r / n - r (r·δ_r) / n,   d' = δ_d / n - d (r·δ_r) / n,
//   R' = the derivative of the quadratic form R(r) along r',   t' = 2 vec(d' r̄ + d r̄').
#include "ffd/kernel/stages/skin/skin.hpp"

#include "ffd/kernel/newton.hpp"

#include "dual_quaternion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

namespace {

using namespace skin_detail;

constexpr double kPi = 3.14159265358979323846;
// Weights at which the inverse starts Newton (the per-plane blend's inverse at each), and those of all_preimages.
constexpr int kInverseStarts = 4;
constexpr int kPreimageStarts = 16;
// Preimages closer than this (relative to b - a) are one.
constexpr double kSamePreimage = 1e-9;

void require_finite(const Vec3& v, const std::string& what) {
  if (!v.allFinite()) throw InvalidArgument("skin: " + what + " must be finite");
}

}  // namespace

std::string_view to_string(SkinMethod method) {
  return method == SkinMethod::Linear ? "linear" : "dual_quaternion";
}

SkinStage::SkinStage(SkinMethod method, std::array<Bone, 2> bones, AxialFrame frame, TrimProfile profile,
                     std::string name)
    : method_(method), bones_(std::move(bones)), frame_(std::move(frame)), profile_(profile), name_(std::move(name)) {
  for (int j = 0; j < 2; ++j) {
    const Bone& b = bones_[j];
    const std::string label = "bone " + std::to_string(j);
    if (!std::isfinite(b.rotation_degrees)) throw InvalidArgument("skin: " + label + "'s rotation_degrees must be finite");
    if (!(std::abs(b.rotation_degrees) <= kMaxDegrees)) {
      std::ostringstream os;
      os.precision(17);
      os << "skin: " << label << "'s rotation_degrees " << b.rotation_degrees << " is beyond the limit of ±"
         << kMaxDegrees;
      throw InvalidArgument(os.str());
    }
    require_finite(b.axis, label + "'s axis");
    require_finite(b.pivot, label + "'s pivot");
    require_finite(b.translation, label + "'s translation");
    const double n = b.axis.stableNorm();
    if (!(n > 0.0) || !std::isfinite(n)) throw InvalidArgument("skin: " + label + "'s axis must be a non-zero vector");
    const double half = 0.5 * b.rotation_degrees * (kPi / 180.0);
    Vec4 r;
    r[0] = std::cos(half);
    r.tail<3>() = std::sin(half) * (b.axis / n);
    R_[j] = rotation_of(r);
    c_[j] = b.pivot - R_[j] * b.pivot + b.translation;
    Vec4 t(0.0, c_[j].x(), c_[j].y(), c_[j].z());
    q_[j].r = r;
    q_[j].d = 0.5 * quat_mul(t, r);
  }
  if (q_[0].r.dot(q_[1].r) < 0.0) {  // the shorter way round: q̂ and -q̂ are one motion
    q_[1].r = -q_[1].r;
    q_[1].d = -q_[1].d;
  }
  rigid_ = (R_[0] - R_[1]).norm() == 0.0 && (c_[0] - c_[1]).norm() == 0.0;
}

DualQuaternion SkinStage::blend(double w) const {
  DualQuaternion b;
  b.r = (1.0 - w) * q_[0].r + w * q_[1].r;
  b.d = (1.0 - w) * q_[0].d + w * q_[1].d;
  const double n = b.r.norm();  // >= 1/√2: r_0·r_1 >= 0
  b.r /= n;
  b.d /= n;
  return b;
}

void SkinStage::blend_at(const Vec3& x, double w, Vec3* y, Mat3* Jw, Vec3* dFdw) const {
  if (method_ == SkinMethod::Linear) {
    const Vec3 y0 = R_[0] * x + c_[0], y1 = R_[1] * x + c_[1];
    if (y) *y = (1.0 - w) * y0 + w * y1;
    if (Jw) *Jw = (1.0 - w) * R_[0] + w * R_[1];
    if (dFdw) *dFdw = y1 - y0;
    return;
  }
  const DualQuaternion c = blend(w);
  const Mat3 R = rotation_of(c.r);
  const Vec3 t = translation_of(c.r, c.d);
  if (y) *y = R * x + t;
  if (Jw) *Jw = R;
  if (dFdw) {
    const Vec4 dr = q_[1].r - q_[0].r, dd = q_[1].d - q_[0].d;
    const double n = ((1.0 - w) * q_[0].r + w * q_[1].r).norm();
    const double k = c.r.dot(dr);
    const Vec4 rp = (dr - k * c.r) / n, dp = (dd - k * c.d) / n;
    const Vec3 tp = 2.0 * (quat_mul(dp, conj(c.r)) + quat_mul(c.d, conj(rp))).tail<3>();
    *dFdw = rotation_derivative(c.r, rp) * x + tp;
  }
}

Vec3 SkinStage::map(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (!(z > profile_.a())) return bone_map(0, x);
  if (!(z < profile_.b())) return bone_map(1, x);
  Vec3 y;
  blend_at(x, profile_.value(z), &y, nullptr, nullptr);
  return y;
}

void SkinStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const double z = frame_.axial(x);
  // The closed band takes the band's formula (p' = 1/(b - a) at the planes for the linear profile, as TrimProfile
  // says); the map itself is continuous there.
  if (z < profile_.a() || z > profile_.b()) {
    const int j = z < profile_.a() ? 0 : 1;
    y = bone_map(j, x);
    J = R_[j];
    return;
  }
  Mat3 Jw;
  Vec3 u;
  blend_at(x, profile_.value(z), &y, &Jw, &u);
  J = Jw + (profile_.derivative(z) * u) * frame_.axis().transpose();
}

Mat3 SkinStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

double SkinStage::det_jacobian(const Vec3& x) const {
  const double z = frame_.axial(x);
  if (z < profile_.a() || z > profile_.b()) return 1.0;
  Mat3 Jw;
  Vec3 u;
  blend_at(x, profile_.value(z), nullptr, &Jw, &u);
  const Vec3 g = profile_.derivative(z) * frame_.axis();
  // det(Jw + u gᵀ) = det Jw + gᵀ adj(Jw) u; for DQS Jw = R is a rotation: 1 + gᵀ Rᵀ u.
  if (method_ == SkinMethod::DualQuaternion) return 1.0 + g.dot(Jw.transpose() * u);
  return (Jw + u * g.transpose()).determinant();
}

InverseResult SkinStage::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  if (!y.allFinite()) return r;
  const double tol = options.tolerance_rel * diameter();
  const auto accept = [&](const Vec3& x, int iterations) {
    r.point = x;
    r.status = InverseStatus::Converged;
    r.residual = (map(x) - y).norm();
    r.iterations = iterations;
  };
  // The tails: a rigid motion undone in closed form.
  const Vec3 x0 = R_[0].transpose() * (y - c_[0]);
  if (!(frame_.axial(x0) > profile_.a())) {
    accept(x0, 0);
    return r;
  }
  const Vec3 x1 = R_[1].transpose() * (y - c_[1]);
  if (!(frame_.axial(x1) < profile_.b())) {
    accept(x1, 0);
    return r;
  }
  // The band: starts are the preimages under the per-plane maps at a few weights (each an affine map, for DQS a
  // rigid one), most self-consistent (w(z(start)) nearest the weight used) first.
  std::vector<std::pair<double, Vec3>> starts;
  for (int k = 0; k <= kInverseStarts; ++k) {
    const double w = double(k) / kInverseStarts;
    Vec3 t;
    Mat3 A;
    blend_at(Vec3::Zero(), w, &t, &A, nullptr);
    const Vec3 s = A.fullPivLu().solve(y - t);
    if (!s.allFinite()) continue;
    starts.emplace_back(std::abs(profile_.value(frame_.axial(s)) - w), s);
  }
  std::stable_sort(starts.begin(), starts.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
  const Frame band = region();
  const StageLocalMap F{*this, band};
  NewtonOutcome best{Vec3::Zero(), std::numeric_limits<double>::infinity(), 0, false};
  for (const auto& s : starts) {
    const Vec3 stu0 = band.to_local(s.second).cwiseMax(0.0).cwiseMin(1.0);
    const NewtonOutcome o = damped_newton(F, y, stu0, tol, options.max_newton_iterations);
    if (o.converged) return newton_result(o, band, false);
    if (o.residual < best.residual) best = o;
  }
  r.point = band.to_world(best.stu);
  r.residual = best.residual;
  r.iterations = best.iterations;
  r.status = InverseStatus::Failed;
  return r;
}

std::vector<Vec3> SkinStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  std::vector<Vec3> out;
  if (!y.allFinite()) return out;
  const double tol = options.tolerance_rel * diameter(), same = kSamePreimage * diameter();
  const auto add = [&](const Vec3& x) {
    if (!((map(x) - y).norm() <= tol)) return;
    for (const Vec3& p : out)
      if ((p - x).norm() <= same) return;
    out.push_back(x);
  };
  const Vec3 x0 = R_[0].transpose() * (y - c_[0]), x1 = R_[1].transpose() * (y - c_[1]);
  if (!(frame_.axial(x0) > profile_.a())) add(x0);
  if (!(frame_.axial(x1) < profile_.b())) add(x1);
  const Frame band = region();
  const StageLocalMap F{*this, band};
  for (int k = 0; k <= kPreimageStarts; ++k) {
    const double w = double(k) / kPreimageStarts;
    Vec3 t;
    Mat3 A;
    blend_at(Vec3::Zero(), w, &t, &A, nullptr);
    Vec3 s = A.fullPivLu().solve(y - t);
    if (!s.allFinite()) continue;
    // Put the start on the plane whose weight is w, so the starts cover the band.
    s += (profile_.a() + w * profile_.length() - frame_.axial(s)) * frame_.axis();
    const NewtonOutcome o = damped_newton(F, y, band.to_local(s).cwiseMax(0.0).cwiseMin(1.0), tol,
                                          options.max_newton_iterations);
    if (o.converged) add(band.to_world(o.stu));
  }
  return out;
}

ValidityReport SkinStage::certify(const CertifyOptions&) const {
  ValidityReport r;
  if (rigid_) {
    r.verdict = Verdict::Valid;
    r.rule = "skin_rigid";
    r.detail = "both bones are the same rigid motion";
    r.min_det_lower_bound = 1.0 - kProceduralBoundSlack;
    r.min_det_found = 1.0;
    r.jacobian_positive = true;
    r.injective = true;
    return r;
  }
  r.verdict = Verdict::Undecided;
  r.rule = "skin_needs_solid";
  r.detail = "det J of a blend of two different bones changes sign far enough from the bones' pivots across the "
             "weight axis; the certificate for a solid (certify_within a box holding it, ffd check --solid) decides";
  return r;
}

double SkinStage::lipschitz_bound() const {
  return rigid_ ? 1.0 : std::numeric_limits<double>::infinity();
}

double SkinStage::dfdw_bound(const std::array<Vec3, 8>& corners) const {
  double u = 0.0;
  if (method_ == SkinMethod::Linear) {
    // ∂F/∂w = T_1 x - T_0 x, affine in x and free of w: its norm is convex, largest at a corner.
    for (const Vec3& x : corners) u = std::max(u, (bone_map(1, x) - bone_map(0, x)).norm());
    return u * (1.0 + kProceduralBoundSlack);
  }
  // |R' x + t'| <= 2|r'| |x| + |t'| (R' = R [ω]×, |ω| <= 2|r'|) with |r'| <= |δ_r|/n, |t'| <= 2(|d'| + |d||r'|),
  // |d| <= max |d_j| / n, |d'| <= (|δ_d| + |d||δ_r|)/n, and n = |b_r| >= n_min over w in [0, 1] (a quadratic's
  // minimum). Bound doubled for the rounding of the few operations (|x| may be large beside them).
  const Vec4 dr = q_[1].r - q_[0].r, dd = q_[1].d - q_[0].d;
  const double den = dr.squaredNorm();
  const double wmin = den > 0.0 ? std::clamp(-q_[0].r.dot(dr) / den, 0.0, 1.0) : 0.0;
  const double n_min = std::max(((1.0 - wmin) * q_[0].r + wmin * q_[1].r).norm() * (1.0 - 1e-12), 0.5);
  const double D = std::max(q_[0].d.norm(), q_[1].d.norm()) / n_min;
  const double rp = dr.norm() / n_min;
  const double dp = (dd.norm() + D * dr.norm()) / n_min;
  double xmax = 0.0;
  for (const Vec3& x : corners) xmax = std::max(xmax, x.norm());
  return 2.0 * (2.0 * rp * xmax + 2.0 * (dp + D * rp));
}

double SkinStage::lipschitz_bound_within(const Frame& box) const {
  if (rigid_) return 1.0;
  // |J| <= |∂F/∂x at fixed w| + p' |∂F/∂w|, the first <= 1 (a convex blend of rotations, or one rotation).
  const AxialExtent ext = axial_extent(frame_, box);
  const double pmax = profile_.max_derivative(ext.z_lo, ext.z_hi);
  if (pmax == 0.0) return 1.0 + kProceduralBoundSlack;
  std::array<Vec3, 8> corners;
  for (int c = 0; c < 8; ++c) corners[c] = box.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
  return (1.0 + pmax * dfdw_bound(corners)) * (1.0 + kProceduralBoundSlack);
}

std::vector<Plane> SkinStage::kink_planes() const {
  if (rigid_) return {};
  return trim_planes(frame_, profile_);
}

}  // namespace ffd::kernel
