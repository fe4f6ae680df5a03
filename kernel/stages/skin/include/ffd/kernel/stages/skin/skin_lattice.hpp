// The skin stage with a "lattice" weight field (docs/stack-format.md "skin"): any number of rigid bones blended by
// a Bernstein scalar lattice per bone, by linear blend skinning (LBS) or dual-quaternion skinning (DQS, Kavan et al.
// 2008; skin.hpp). The field shares one frame (the box X0 + s S + t T + u U, s,t,u in [0,1]) and one degree (l,m,n)
// for all bones:
//
//   w_j(x) = Σ_ijk B_i^l(s) B_j^m(t) B_k^n(u) v_{ijk,j},   (s,t,u) = clamp(M⁻¹ (x - X0), 0, 1),
//
// with the control point values v (k fastest, as for bernstein lattices) non-negative and each control point's row
// summing to 1, so the field is a partition of unity. Outside the box the field is the weight of the nearest box
// point (each of s, t, u clamped to [0, 1]): continuous, with kinks on the six face planes (kink_planes). Then
//
//   LBS: F(x) = Σ_j w_j(x) T_j x,      J = Σ_j w_j R_j + Σ_j (T_j x) ⊗ ∇w_j,
//   DQS: F(x) = the rigid motion of b / |b_r|, b = Σ_j w_j q̂_j (each q̂_j sign-aligned with q̂_0),
//        J = R(w) + Σ_j (∂F/∂w_j) ⊗ ∇w_j.
//
// Inside the box the LBS map is a polynomial of degree (l+1, m+1, n+1) in (s, t, u): a Bernstein lattice, whose det J
// the certificate bounds with the kernel's Bernstein machinery (skin_lattice_certificate.cpp,
// docs/certificates.md "Skinning"). Every method is const and reads only immutable members: safe from TBB workers.
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/stages/skin/skin.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ffd::kernel {

class BernsteinLattice;

/// A Bernstein scalar lattice per bone over one frame and degree: the "lattice" weight field.
class SkinWeightLattice {
 public:
  /// `values`: (l+1)(m+1)(n+1) rows of `bones` (1..kMaxBones) weights, row-major, rows in the lattice order (k fastest). Throws
  /// InvalidArgument, naming the control point, for a wrong count, a degree outside 1..kMaxDegree - 1 (the LBS map's
  /// polynomial has one degree more), a non-finite or negative value, or a row whose sum differs from 1 by more than
  /// kSumTolerance (the values are fractions of 1, so absolute is relative); a row within it is divided by its sum (the given values are kept for writing).
  SkinWeightLattice(const Frame& frame, const Degree& degree, int bones, std::vector<double> values);

  /// How far a control point's weights may sum away from 1 and still be read as normalised (then renormalised).
  static constexpr double kSumTolerance = 1e-9;
  /// Most bones a field blends (a resource guard: the evaluation keeps one weight and gradient per bone on the stack).
  static constexpr int kMaxBones = 64;

  const Frame& frame() const { return frame_; }
  const Degree& degree() const { return degree_; }
  int bones() const { return bones_; }
  int num_control_points() const { return (degree_[0] + 1) * (degree_[1] + 1) * (degree_[2] + 1); }
  /// The values as given (written back unchanged: a write/read round trip is bit-exact).
  const std::vector<double>& given_values() const { return given_; }
  /// The renormalised value of bone j at control point p (rows sum to 1 up to rounding).
  double value(int p, int j) const { return values_[static_cast<std::size_t>(p) * bones_ + j]; }

  /// The weights w[0..bones) at x and, when `grad` is not null, their world gradients grad[0..bones) (zero along a
  /// clamped direction: outside the box beyond a face the field does not change across it). On a face, and within
  /// 1e-12 (stu) outside it (the rounding of finding a face point again), the inside derivative is taken.
  void evaluate(const Vec3& x, double* w, Vec3* grad) const;
  /// The bone whose weight is 1 at every control point of the box's boundary, or -1: then the field is that bone's
  /// alone on the boundary and everywhere outside the box (the skin is that bone's rigid motion there).
  int boundary_bone() const { return boundary_bone_; }
  /// The largest |∂w_j/∂x| over all space (from the differences of the control values), per bone.
  const std::vector<double>& gradient_bounds() const { return gradient_bounds_; }

 private:
  Frame frame_;
  Degree degree_;
  int bones_;
  std::vector<double> given_, values_;
  int boundary_bone_ = -1;
  std::vector<double> gradient_bounds_;
};

/// The skin stage with a lattice weight field: `bones` (at least 1) blended by `weights` (one weight per bone).
class SkinLatticeStage final : public Stage {
 public:
  /// Throws InvalidArgument for a bone count that differs from the field's, a bone as SkinStage refuses it, or (DQS)
  /// bones whose rotations may not blend: neither e = r_0 nor e = their normalised mean has e·r_j >= kMinBlendNorm for
  /// every sign-aligned r_j (then |Σ w_j r_j| >= min_j e·r_j is not proven away from 0).
  SkinLatticeStage(SkinMethod method, std::vector<Bone> bones, SkinWeightLattice weights, std::string name = {});

  /// The DQS guard above: the blend's |b_r| is at least this lower bound's value.
  static constexpr double kMinBlendNorm = 1e-3;

  SkinMethod method() const { return method_; }
  const std::vector<Bone>& bones() const { return bones_; }
  const SkinWeightLattice& weights() const { return weights_; }
  int num_bones() const { return static_cast<int>(bones_.size()); }
  const Mat3& rotation(int j) const { return R_[j]; }
  Vec3 bone_map(int j, const Vec3& x) const { return R_[j] * x + c_[j]; }
  /// Bone j's unit dual quaternion, sign-aligned with bone 0's (r_0·r_j >= 0).
  const DualQuaternion& bone_dual_quaternion(int j) const { return q_[j]; }
  /// A proven lower bound of |b_r| over every convex blend of the bones (DQS; 1 for LBS).
  double min_blend_norm() const { return n_min_; }
  bool rigid() const { return rigid_; }

  /// LBS inside the weight box as a Bernstein lattice of degree (l+1, m+1, n+1) over the weight frame (its net from
  /// the product rule of the basis), and a bound of how far each computed control point may be from the exact one
  /// (world units). Throws InvalidArgument for DQS (rational).
  BernsteinLattice lbs_lattice(double* net_rounding) const;

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "skin"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// A bone's motion undone where the field is that bone's alone; else damped Newton (ffd/kernel/newton.hpp) from
  /// the bones' inverses and the per-control-point blends' inverses, on the weight box grown to hold the start.
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Valid for rigid bones ("skin_rigid"); when the boundary control points are one bone's, the whole-box
  /// certificate (it needs no solid, skin_lattice_certificate.cpp); otherwise Undecided ("skin_needs_solid").
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  /// The certificate for inputs in `box` (skin_lattice_certificate.cpp, docs/certificates.md "Skinning"). Never Valid
  /// where det J <= 0.
  ValidityReport certify_within(const Frame& box, const CertifyOptions& options = {}) const override;
  bool needs_solid() const override { return !rigid_; }
  bool is_global() const override { return false; }
  /// The weight lattice's box; outside it the field is the nearest box point's (not the identity).
  Frame region() const override { return weights_.frame(); }
  double diameter() const override { return weights_.frame().diameter(); }
  /// 1 for rigid bones, else infinite (|T_j x - T_0 x| grows with x).
  double lipschitz_bound() const override;
  /// 1 + Σ_j max |∇w_j| · max over the box of |∂F/∂w_j| (LBS: |T_j x - T_0 x| at the corners), times a slack.
  double lipschitz_bound_within(const Frame& box) const override;
  /// The six face planes of the weight box (the field's gradient jumps there); none for rigid bones.
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<SkinLatticeStage>(*this); }

 private:
  // The blend at weights w (bones_.size() of them): y, the Jacobian at fixed weights, and ∂F/∂w_j - ∂F/∂w_0 for
  // each j (J = Jw + Σ_j dFdw[j] ⊗ ∇w_j; the ∂F/∂w_0 part cancels since Σ ∇w_j = 0).
  void blend_at(const Vec3& x, const double* w, Vec3* y, Mat3* Jw, Vec3* dFdw) const;
  // An upper bound of |∂F/∂w_j - ∂F/∂w_0| over the parallelepiped with these world corners, for every convex weight.
  double dfdw_bound(int j, const std::array<Vec3, 8>& corners) const;
  // Newton starts for y: the bones' inverses and the per-control-point blends' inverses, best first.
  std::vector<Vec3> starts(const Vec3& y, std::size_t max_starts) const;
  friend struct SkinLatticeCertifier;

  SkinMethod method_;
  std::vector<Bone> bones_;
  SkinWeightLattice weights_;
  std::string name_;
  std::vector<Mat3> R_;
  std::vector<Vec3> c_;
  std::vector<DualQuaternion> q_;
  double n_min_ = 1.0;
  bool rigid_ = false;
};

}  // namespace ffd::kernel
