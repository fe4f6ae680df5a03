// The skin stage with a lattice weight field: the field, the bones, the map, its Jacobian, the inverse and the
// Lipschitz bound (skin_lattice.hpp; docs/stack-format.md "skin"). The DQS derivatives follow skin.cpp: with
// b' = ∂b/∂w_j = q̂_j and n = |b_r|, r' = (q_j.r - r (r·q_j.r)) / n, d' = (q_j.d - d (r·q_j.r)) / n,
// ∂F/∂w_j = R'(r; r') x + 2 vec(d' r̄ + d r̄'). Since Σ_j ∇w_j = 0 only the differences ∂F/∂w_j - ∂F/∂w_0 enter J,
// and those are the same formulas with q̂_j - q̂_0 (b is linear in w).
#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include "ffd/kernel/bernstein/basis.hpp"
#include "ffd/kernel/newton.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include "dual_quaternion.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace ffd::kernel {

namespace {

using namespace skin_detail;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Newton starts tried by inverse() and all_preimages() (the best by self-consistency first).
constexpr std::size_t kInverseStarts = 8;
constexpr std::size_t kPreimageStarts = 64;
// Preimages closer than this (relative to the diameter) are one.
constexpr double kSamePreimage = 1e-9;
// How far outside a face (stu) a point still takes the inside derivative: a box point X0 + M stu found again by
// M⁻¹ (x - X0) may land a few ulps outside, and the derivative there is the inside polynomial's (the face's own).
constexpr double kFaceSlack = 1e-12;
// Slack of the Lipschitz bound for the rounding of its few operations.
constexpr double kBoundSlack = 1e-9;

std::string point_label(const Degree& d, int p) {
  const int k = p % (d[2] + 1), j = (p / (d[2] + 1)) % (d[1] + 1), i = p / ((d[1] + 1) * (d[2] + 1));
  return "control point " + std::to_string(p) + " (i, j, k) = (" + std::to_string(i) + ", " + std::to_string(j) +
         ", " + std::to_string(k) + ")";
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

SkinWeightLattice::SkinWeightLattice(const Frame& frame, const Degree& degree, int bones, std::vector<double> values)
    : frame_(frame), degree_(degree), bones_(bones), given_(std::move(values)) {
  for (int a = 0; a < 3; ++a) {
    if (degree_[a] < 1 || degree_[a] > kMaxDegree - 1) {
      throw InvalidArgument("skin: the weight lattice's degree [" + std::to_string(degree_[0]) + "," +
                            std::to_string(degree_[1]) + "," + std::to_string(degree_[2]) + "] is out of range (each 1.." +
                            std::to_string(kMaxDegree - 1) + ": the LBS map's polynomial has one degree more)");
    }
  }
  if (bones_ < 1 || bones_ > kMaxBones) {
    throw InvalidArgument("skin: a lattice weight field blends 1.." + std::to_string(kMaxBones) + " bones, not " +
                          std::to_string(bones_));
  }
  const int np = num_control_points();
  if (given_.size() != static_cast<std::size_t>(np) * bones_) {
    throw InvalidArgument("skin: the weight lattice has " + std::to_string(given_.size()) + " values, expected " +
                          std::to_string(np) + " control points × " + std::to_string(bones_) + " bones");
  }
  values_ = given_;
  for (int p = 0; p < np; ++p) {
    double sum = 0.0;
    for (int j = 0; j < bones_; ++j) {
      const double v = given_[static_cast<std::size_t>(p) * bones_ + j];
      if (!std::isfinite(v)) {
        throw InvalidArgument("skin: the weight of bone " + std::to_string(j) + " at " + point_label(degree_, p) +
                              " is not finite");
      }
      if (v < 0.0) {
        throw InvalidArgument("skin: the weight of bone " + std::to_string(j) + " at " + point_label(degree_, p) +
                              " is " + number(v) + ", negative (weights are in [0, 1])");
      }
      sum += v;
    }
    if (!(std::abs(sum - 1.0) <= kSumTolerance)) {
      throw InvalidArgument("skin: the weights at " + point_label(degree_, p) + " sum to " + number(sum) +
                            ", not 1 (within " + number(kSumTolerance) + ")");
    }
    for (int j = 0; j < bones_; ++j) values_[static_cast<std::size_t>(p) * bones_ + j] /= sum;
  }
  // The bone owning the whole boundary, if any.
  const auto on_boundary = [&](int i, int j, int k) {
    return i == 0 || i == degree_[0] || j == 0 || j == degree_[1] || k == 0 || k == degree_[2];
  };
  int owner = -2;
  for (int i = 0; i <= degree_[0] && owner != -1; ++i)
    for (int j = 0; j <= degree_[1] && owner != -1; ++j)
      for (int k = 0; k <= degree_[2] && owner != -1; ++k) {
        if (!on_boundary(i, j, k)) continue;
        const int p = (i * (degree_[1] + 1) + j) * (degree_[2] + 1) + k;
        int one = -1;
        for (int b = 0; b < bones_; ++b)
          if (value(p, b) == 1.0) one = b;
        // A row with a 1 has zeros elsewhere (non-negative, summing to 1 up to rounding); check anyway.
        for (int b = 0; b < bones_ && one >= 0; ++b)
          if (b != one && value(p, b) != 0.0) one = -1;
        if (one < 0 || (owner >= 0 && owner != one)) owner = -1;
        else owner = one;
      }
  boundary_bone_ = owner >= 0 ? owner : -1;
  // |∇w_j| <= |M⁻ᵀ|_F · |(∂w/∂s, ∂w/∂t, ∂w/∂u)|, each derivative bounded by degree · max |difference of values|.
  gradient_bounds_.assign(bones_, 0.0);
  const double minv = frame_.inverse_axes().norm();
  for (int b = 0; b < bones_; ++b) {
    double g2 = 0.0;
    for (int dir = 0; dir < 3; ++dir) {
      double m = 0.0;
      for (int i = 0; i <= degree_[0]; ++i)
        for (int j = 0; j <= degree_[1]; ++j)
          for (int k = 0; k <= degree_[2]; ++k) {
            int n[3] = {i, j, k};
            if (n[dir] == degree_[dir]) continue;
            const int p = (i * (degree_[1] + 1) + j) * (degree_[2] + 1) + k;
            n[dir] += 1;
            const int q = (n[0] * (degree_[1] + 1) + n[1]) * (degree_[2] + 1) + n[2];
            m = std::max(m, std::abs(value(q, b) - value(p, b)));
          }
      g2 += (degree_[dir] * m) * (degree_[dir] * m);
    }
    gradient_bounds_[b] = std::sqrt(g2) * minv * (1.0 + kBoundSlack);
  }
}

void SkinWeightLattice::evaluate(const Vec3& x, double* w, Vec3* grad) const {
  const Vec3 raw = frame_.to_local(x);
  Vec3 stu;
  bool clamped[3];
  for (int a = 0; a < 3; ++a) {
    stu[a] = std::clamp(raw[a], 0.0, 1.0);
    clamped[a] = !(raw[a] >= -kFaceSlack && raw[a] <= 1.0 + kFaceSlack);
  }
  double b[3][kMaxDegree + 1], db[3][kMaxDegree + 1];
  for (int a = 0; a < 3; ++a) {
    if (grad) bernstein_basis_and_derivative(degree_[a], stu[a], b[a], db[a]);
    else bernstein_basis(degree_[a], stu[a], b[a]);
  }
  std::fill(w, w + bones_, 0.0);
  // Local gradients first (bones_ <= kMaxBones: no allocation).
  Vec3 local[kMaxBones];
  if (grad) std::fill(local, local + bones_, Vec3::Zero());
  int p = 0;
  for (int i = 0; i <= degree_[0]; ++i)
    for (int j = 0; j <= degree_[1]; ++j) {
      const double bij = b[0][i] * b[1][j];
      for (int k = 0; k <= degree_[2]; ++k, ++p) {
        const double B = bij * b[2][k];
        const double* v = &values_[static_cast<std::size_t>(p) * bones_];
        for (int q = 0; q < bones_; ++q) w[q] += B * v[q];
        if (grad) {
          const Vec3 dB(db[0][i] * b[1][j] * b[2][k], b[0][i] * db[1][j] * b[2][k], bij * db[2][k]);
          for (int q = 0; q < bones_; ++q) local[q] += v[q] * dB;
        }
      }
    }
  if (!grad) return;
  for (int q = 0; q < bones_; ++q) {
    for (int a = 0; a < 3; ++a)
      if (clamped[a]) local[q][a] = 0.0;
    grad[q] = frame_.inverse_axes().transpose() * local[q];
  }
}

SkinLatticeStage::SkinLatticeStage(SkinMethod method, std::vector<Bone> bones, SkinWeightLattice weights,
                                   std::string name)
    : method_(method), bones_(std::move(bones)), weights_(std::move(weights)), name_(std::move(name)) {
  if (static_cast<int>(bones_.size()) != weights_.bones()) {
    throw InvalidArgument("skin: " + std::to_string(bones_.size()) + " bones but the weight lattice gives " +
                          std::to_string(weights_.bones()) + " weights per control point");
  }
  const int nb = num_bones();
  R_.resize(nb);
  c_.resize(nb);
  q_.resize(nb);
  for (int j = 0; j < nb; ++j) {
    const Bone& b = bones_[j];
    const std::string label = "bone " + std::to_string(j);
    if (!(std::abs(b.rotation_degrees) <= SkinStage::kMaxDegrees)) {
      throw InvalidArgument("skin: " + label + "'s rotation_degrees " + number(b.rotation_degrees) +
                            " is not finite or beyond the limit of ±36000");
    }
    if (!b.axis.allFinite() || !b.pivot.allFinite() || !b.translation.allFinite()) {
      throw InvalidArgument("skin: " + label + "'s axis, pivot and translation must be finite");
    }
    const double n = b.axis.stableNorm();
    if (!(n > 0.0) || !std::isfinite(n)) throw InvalidArgument("skin: " + label + "'s axis must be a non-zero vector");
    const double half = 0.5 * b.rotation_degrees * (kPi / 180.0);
    Vec4 r;
    r[0] = std::cos(half);
    r.tail<3>() = std::sin(half) * (b.axis / n);
    R_[j] = rotation_of(r);
    c_[j] = b.pivot - R_[j] * b.pivot + b.translation;
    q_[j].r = r;
    q_[j].d = 0.5 * quat_mul(Vec4(0.0, c_[j].x(), c_[j].y(), c_[j].z()), r);
    if (j > 0 && q_[0].r.dot(q_[j].r) < 0.0) {
      q_[j].r = -q_[j].r;
      q_[j].d = -q_[j].d;
    }
  }
  rigid_ = true;
  for (int j = 1; j < nb; ++j) rigid_ = rigid_ && (R_[j] - R_[0]).norm() == 0.0 && (c_[j] - c_[0]).norm() == 0.0;
  if (method_ == SkinMethod::DualQuaternion) {
    // |Σ w_j r_j| >= e·Σ w_j r_j >= min_j e·r_j for a unit e and convex weights: try r_0 and the normalised mean.
    Vec4 mean = Vec4::Zero();
    for (const DualQuaternion& q : q_) mean += q.r;
    double best = 0.0;
    for (const Vec4& e : {q_[0].r, mean.norm() > 0.0 ? Vec4(mean / mean.norm()) : q_[0].r}) {
      double lo = std::numeric_limits<double>::infinity();
      for (const DualQuaternion& q : q_) lo = std::min(lo, e.dot(q.r));
      best = std::max(best, lo);
    }
    n_min_ = best * (1.0 - 1e-12);
    if (!(n_min_ >= kMinBlendNorm)) {
      throw InvalidArgument("skin: the bones' rotations are too far apart for dual-quaternion blending (no "
                            "direction keeps every sign-aligned rotation quaternion at a positive angle; the blend's "
                            "rotation part could vanish)");
    }
  }
}

void SkinLatticeStage::blend_at(const Vec3& x, const double* w, Vec3* y, Mat3* Jw, Vec3* dFdw) const {
  const int nb = num_bones();
  if (method_ == SkinMethod::Linear) {
    const Vec3 y0 = bone_map(0, x);
    Vec3 acc = Vec3::Zero();
    Mat3 A = Mat3::Zero();
    for (int j = 0; j < nb; ++j) {
      const Vec3 yj = j == 0 ? y0 : bone_map(j, x);
      acc += w[j] * yj;
      A += w[j] * R_[j];
      if (dFdw) dFdw[j] = yj - y0;
    }
    if (y) *y = acc;
    if (Jw) *Jw = A;
    return;
  }
  Vec4 br = Vec4::Zero(), bd = Vec4::Zero();
  for (int j = 0; j < nb; ++j) {
    br += w[j] * q_[j].r;
    bd += w[j] * q_[j].d;
  }
  const double n = br.norm();
  const Vec4 r = br / n, d = bd / n;
  const Mat3 R = rotation_of(r);
  if (y) *y = R * x + translation_of(r, d);
  if (Jw) *Jw = R;
  if (dFdw) {
    dFdw[0] = Vec3::Zero();
    for (int j = 1; j < nb; ++j) {
      const Vec4 dr = q_[j].r - q_[0].r, dd = q_[j].d - q_[0].d;
      const double k = r.dot(dr);
      const Vec4 rp = (dr - k * r) / n, dp = (dd - k * d) / n;
      const Vec3 tp = 2.0 * (quat_mul(dp, conj(r)) + quat_mul(d, conj(rp))).tail<3>();
      dFdw[j] = rotation_derivative(r, rp) * x + tp;
    }
  }
}

Vec3 SkinLatticeStage::map(const Vec3& x) const {
  double w[SkinWeightLattice::kMaxBones];
  weights_.evaluate(x, w, nullptr);
  Vec3 y;
  blend_at(x, w, &y, nullptr, nullptr);
  return y;
}

void SkinLatticeStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const int nb = num_bones();
  double w[SkinWeightLattice::kMaxBones];
  Vec3 g[SkinWeightLattice::kMaxBones], u[SkinWeightLattice::kMaxBones];
  weights_.evaluate(x, w, g);
  Mat3 Jw;
  blend_at(x, w, &y, &Jw, u);
  J = Jw;
  for (int j = 1; j < nb; ++j) J += u[j] * g[j].transpose();
}

Mat3 SkinLatticeStage::jacobian(const Vec3& x) const {
  Vec3 y;
  Mat3 J;
  map_and_jacobian(x, y, J);
  return J;
}

std::vector<Vec3> SkinLatticeStage::starts(const Vec3& y, std::size_t max_starts) const {
  // Candidates: each bone's motion undone, and the inverse of the blend frozen at each control point's weights. A
  // candidate x is the better the closer the field's weights at x are to the weights it was made with.
  const int nb = num_bones(), np = weights_.num_control_points();
  std::vector<std::pair<double, Vec3>> cand;
  std::vector<double> wx(nb), wc(nb);
  const auto consider = [&](const Vec3& x) {
    if (!x.allFinite()) return;
    weights_.evaluate(x, wx.data(), nullptr);
    double e = 0.0;
    for (int j = 0; j < nb; ++j) e += std::abs(wx[j] - wc[j]);
    cand.emplace_back(e, x);
  };
  for (int j = 0; j < nb; ++j) {
    std::fill(wc.begin(), wc.end(), 0.0);
    wc[j] = 1.0;
    consider(R_[j].transpose() * (y - c_[j]));
  }
  for (int p = 0; p < np; ++p) {
    for (int j = 0; j < nb; ++j) wc[j] = weights_.value(p, j);
    Vec3 t;
    Mat3 A;
    blend_at(Vec3::Zero(), wc.data(), &t, &A, nullptr);
    consider(A.fullPivLu().solve(y - t));
  }
  std::stable_sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < cand.size() && out.size() < max_starts; ++i) out.push_back(cand[i].second);
  return out;
}

namespace {

// The weight box grown to hold `x` with a margin of one box in every direction (local coordinates of the box): the
// frame Newton runs in, so that preimages outside the weight box are reachable.
Frame newton_frame(const Frame& box, const Vec3& x) {
  const Vec3 stu = box.to_local(x);
  const Vec3 lo = stu.cwiseMin(Vec3::Zero()) - Vec3::Ones(), hi = stu.cwiseMax(Vec3::Ones()) + Vec3::Ones();
  return Frame(box.to_world(lo), box.axes() * (hi - lo).asDiagonal());
}

}  // namespace

InverseResult SkinLatticeStage::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  if (!y.allFinite()) return r;
  const double tol = options.tolerance_rel * diameter();
  // Where the field is one bone's alone (outside the box when the boundary is that bone's), its motion undone.
  const int owner = weights_.boundary_bone();
  if (owner >= 0 || rigid_) {
    const int j = owner >= 0 ? owner : 0;
    const Vec3 x = R_[j].transpose() * (y - c_[j]);
    if (rigid_ || !in_unit_cube(weights_.frame().to_local(x))) {
      r.point = x;
      r.status = InverseStatus::Converged;
      r.residual = (map(x) - y).norm();
      r.iterations = 0;
      if (r.residual <= tol) return r;
    }
  }
  NewtonOutcome best{Vec3::Zero(), std::numeric_limits<double>::infinity(), 0, false};
  Frame best_frame = weights_.frame();
  for (const Vec3& s : starts(y, kInverseStarts)) {
    const Frame f = newton_frame(weights_.frame(), s);
    const StageLocalMap F{*this, f};
    const NewtonOutcome o = damped_newton(F, y, f.to_local(s), tol, options.max_newton_iterations);
    if (o.converged) return newton_result(o, f, false);
    if (o.residual < best.residual) best = o, best_frame = f;
  }
  r.point = best_frame.to_world(best.stu);
  r.residual = best.residual;
  r.iterations = best.iterations;
  r.status = InverseStatus::Failed;
  return r;
}

std::vector<Vec3> SkinLatticeStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  std::vector<Vec3> out;
  if (!y.allFinite()) return out;
  const double tol = options.tolerance_rel * diameter(), same = kSamePreimage * diameter();
  const auto add = [&](const Vec3& x) {
    if (!((map(x) - y).norm() <= tol)) return;
    for (const Vec3& p : out)
      if ((p - x).norm() <= same) return;
    out.push_back(x);
  };
  for (const Vec3& s : starts(y, kPreimageStarts)) {
    add(s);
    const Frame f = newton_frame(weights_.frame(), s);
    const StageLocalMap F{*this, f};
    const NewtonOutcome o = damped_newton(F, y, f.to_local(s), tol, options.max_newton_iterations);
    if (o.converged) add(f.to_world(o.stu));
  }
  return out;
}

double SkinLatticeStage::lipschitz_bound() const {
  return rigid_ ? 1.0 : std::numeric_limits<double>::infinity();
}

double SkinLatticeStage::dfdw_bound(int j, const std::array<Vec3, 8>& corners) const {
  double u = 0.0;
  if (method_ == SkinMethod::Linear) {
    // T_j x - T_0 x is affine in x: its norm is convex, largest at a corner.
    for (const Vec3& x : corners) u = std::max(u, (bone_map(j, x) - bone_map(0, x)).norm());
    return u * (1.0 + kBoundSlack);
  }
  // As skin.cpp's dfdw_bound with δ = q̂_j - q̂_0 and n >= n_min: |R' x + t'| <= 2|r'||x| + 2(|d'| + |d||r'|), with
  // |d| <= max |d_i| / n (b_d is a convex blend), doubled for the rounding of the few operations.
  double xmax = 0.0;
  for (const Vec3& x : corners) xmax = std::max(xmax, x.norm());
  const Vec4 dr = q_[j].r - q_[0].r, dd = q_[j].d - q_[0].d;
  double dmax = 0.0;
  for (const DualQuaternion& q : q_) dmax = std::max(dmax, q.d.norm());
  const double D = dmax / n_min_, rp = dr.norm() / n_min_, dp = (dd.norm() + D * dr.norm()) / n_min_;
  return 2.0 * (2.0 * rp * xmax + 2.0 * (dp + D * rp));
}

double SkinLatticeStage::lipschitz_bound_within(const Frame& box) const {
  if (rigid_) return 1.0;
  // |J| <= |Jw| + Σ_{j>0} |∂F/∂w_j - ∂F/∂w_0| |∇w_j|, |Jw| <= 1 (a convex blend of rotations, or a rotation).
  std::array<Vec3, 8> corners;
  for (int c = 0; c < 8; ++c) corners[c] = box.to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
  double sum = 0.0;
  for (int j = 1; j < num_bones(); ++j) sum += dfdw_bound(j, corners) * weights_.gradient_bounds()[j];
  return (1.0 + sum) * (1.0 + kBoundSlack);
}

std::vector<Plane> SkinLatticeStage::kink_planes() const {
  if (rigid_) return {};
  std::vector<Plane> out;
  const Frame& f = weights_.frame();
  for (int a = 0; a < 3; ++a) {
    const Vec3 n = f.axes().col((a + 1) % 3).cross(f.axes().col((a + 2) % 3)).normalized();
    for (int side = 0; side < 2; ++side) {
      const Vec3 p = f.origin() + side * f.axes().col(a);
      out.push_back({n, n.dot(p)});
    }
  }
  return out;
}

BernsteinLattice SkinLatticeStage::lbs_lattice(double* net_rounding) const {
  if (method_ != SkinMethod::Linear) throw InvalidArgument("skin: only LBS is a polynomial inside the weight box");
  const Frame& f = weights_.frame();
  const Degree& d = weights_.degree();
  const Degree D{d[0] + 1, d[1] + 1, d[2] + 1};
  const int nb = num_bones(), np = weights_.num_control_points();
  // F = Σ_j w_j A_j, A_j = T_j(X0 + M stu) affine: its degree-(1,1,1) Bernstein coefficients are its corner values.
  BernsteinPoly3 comp[3] = {BernsteinPoly3(D), BernsteinPoly3(D), BernsteinPoly3(D)}, absn(D);
  double corner_scale = 0.0;
  for (int j = 0; j < nb; ++j) {
    BernsteinPoly3 w(d);
    for (int p = 0; p < np; ++p) w.coeffs()[p] = weights_.value(p, j);
    BernsteinPoly3 a[3] = {BernsteinPoly3(Degree{1, 1, 1}), BernsteinPoly3(Degree{1, 1, 1}), BernsteinPoly3(Degree{1, 1, 1})};
    BernsteinPoly3 aabs({1, 1, 1});
    for (int c = 0; c < 8; ++c) {
      const int ci = c & 1, cj = (c >> 1) & 1, ck = (c >> 2) & 1;
      const Vec3 x = f.to_world(Vec3(ci, cj, ck));
      const Vec3 v = bone_map(j, x);
      for (int e = 0; e < 3; ++e) a[e](ci, cj, ck) = v[e];
      aabs(ci, cj, ck) = v.cwiseAbs().maxCoeff();
      corner_scale = std::max(corner_scale, x.norm() + c_[j].norm());
    }
    for (int e = 0; e < 3; ++e) comp[e] = BernsteinPoly3::sum(comp[e], BernsteinPoly3::product(w, a[e]));
    absn = BernsteinPoly3::sum(absn, BernsteinPoly3::product(w, aabs));
  }
  std::vector<Vec3> net(comp[0].coeffs().size());
  for (std::size_t p = 0; p < net.size(); ++p) net[p] = Vec3(comp[0].coeffs()[p], comp[1].coeffs()[p], comp[2].coeffs()[p]);
  // Rounding: each product coefficient is a convex combination of at most 8 terms w·a with binomial weights (about
  // 20 roundings), summed over the bones; the corner values T_j x carry a few roundings of |x| + |c_j| each
  // (weights sum to 1). Generous constants: this bound is scaled into the det J margin.
  if (net_rounding) {
    *net_rounding = kEps * ((24.0 + nb) * absn.max_abs_coefficient() * 1.0001 + 8.0 * corner_scale);
  }
  return BernsteinLattice(f, D, std::move(net));
}

}  // namespace ffd::kernel
