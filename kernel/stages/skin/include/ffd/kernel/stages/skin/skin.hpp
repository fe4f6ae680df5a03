// The skin stage (docs/stack-format.md "skin"): two rigid bones blended by a spatial weight field, by linear blend
// skinning (LBS) or dual-quaternion skinning (DQS, Kavan, Collins, Žára and O'Sullivan 2008, "Geometric skinning
// with approximate dual quaternion blending"; the 2007 I3D paper). Each bone j is the rigid motion
//
//   T_j x = R_j (x - p_j) + p_j + t_j     (rotation by rotation_degrees about axis through the pivot p_j, then t_j),
//
// and the "axis" weight field gives bone 1 the weight w(x) = p(z), z = (x - origin)·axis/|axis|, with p the trim
// profile of ffd/kernel/axial.hpp over the band a <= z <= b (linear, or the smoothstep 3t² - 2t³), and bone 0 the
// weight 1 - w. So below the band the map is bone 0's motion, above it bone 1's, and in the band
//
//   LBS: F(x) = (1 - w) T_0 x + w T_1 x,     J = (1 - w) R_0 + w R_1 + (T_1 x - T_0 x) ⊗ ∇w,
//   DQS: F(x) = the rigid motion of the dual quaternion ĉ = b / |b_r|, b = (1 - w) q̂_0 + w q̂_1 (q̂_1 sign-aligned
//        with q̂_0), J = R(w) + (R'(w) x + t'(w)) ⊗ ∇w,  det J = 1 + p'(z) â·R^T (R' x + t').
//
// ∇w = p'(z) â. det J is affine in the coordinates across the axis for every z (a rank-one update), and in z a
// polynomial (LBS: degree 3, linear profile; 9, smooth) or, for DQS, a polynomial over |b_r|⁶ > 0 (degree 6 and 18):
// the certificate bounds those polynomials' Bernstein coefficients on pieces of the band (certificate.cpp).
//
// A skin is not the identity anywhere in general (bone 0's motion below the band, bone 1's above); like the
// procedural stages its region() is the band's slab (slab_region) and it is local (is_global false): its tails are
// rigid. Every method is const and reads only immutable members: safe from TBB workers concurrently.
#pragma once

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stage.hpp"

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <string_view>

namespace ffd::kernel {

/// How the bones' motions are blended.
enum class SkinMethod { Linear, DualQuaternion };
/// "linear" or "dual_quaternion" (the file's spelling).
std::string_view to_string(SkinMethod method);

/// One bone: rotation by `rotation_degrees` about `axis` through `pivot`, then `translation` (model units).
struct Bone {
  std::string name;
  double rotation_degrees = 0.0;
  Vec3 axis = Vec3::UnitZ();
  Vec3 pivot = Vec3::Zero();
  Vec3 translation = Vec3::Zero();
};

/// A unit dual quaternion: the rotation r = (w, x, y, z) (|r| = 1) and the dual part d; the motion is
/// x -> R(r) x + t with t = 2 vec(d r̄) (Kavan et al.'s formula, which needs r·d = 0 only for d itself to be
/// the motion's dual part; the translation it gives is the same either way).
struct DualQuaternion {
  Eigen::Vector4d r = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector4d d = Eigen::Vector4d::Zero();
};

class SkinStage final : public Stage {
 public:
  /// Two bones and the "axis" weight field (`frame`, `profile`): bone 1's weight is profile.value(z). Throws
  /// InvalidArgument for a non-finite value, a zero bone axis or an angle beyond ±kMaxDegrees.
  SkinStage(SkinMethod method, std::array<Bone, 2> bones, AxialFrame frame, TrimProfile profile,
            std::string name = {});

  /// Largest |rotation_degrees| accepted (a bone is a rigid motion: more turns change nothing but rounding).
  static constexpr double kMaxDegrees = 36000.0;

  SkinMethod method() const { return method_; }
  const std::array<Bone, 2>& bones() const { return bones_; }
  const AxialFrame& frame() const { return frame_; }
  const TrimProfile& profile() const { return profile_; }

  /// Bone j's rotation matrix and its motion of a point.
  const Mat3& rotation(int j) const { return R_[j]; }
  Vec3 bone_map(int j, const Vec3& x) const { return R_[j] * x + c_[j]; }
  /// Bone j's unit dual quaternion (bone 1's sign-aligned with bone 0's: r_0·r_1 >= 0).
  const DualQuaternion& bone_dual_quaternion(int j) const { return q_[j]; }
  /// The DQS blend at weight w (bone 1's) normalised by |b_r|: its r is a unit quaternion.
  DualQuaternion blend(double w) const;
  /// Bone 1's weight at x, in [0, 1].
  double weight(const Vec3& x) const { return profile_.value(frame_.axial(x)); }
  /// det J at x from its closed form (equal to jacobian(x).determinant() up to rounding).
  double det_jacobian(const Vec3& x) const;
  /// True when the two bones are the same motion: the map is that rigid motion.
  bool rigid() const { return rigid_; }

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "skin"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// A preimage: bone 0's motion undone when that lands below the band, bone 1's when above, else damped Newton
  /// (ffd/kernel/newton.hpp) on the band from the inverses of the per-plane blends at a few weights. Converged, or
  /// Failed for a non-finite y or when none was found within options.tolerance_rel·(b - a).
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Every preimage found: both tails' and Newton from starts across the band, verified and deduplicated.
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Valid for rigid bones (rule "skin_rigid"); otherwise Undecided (rule "skin_needs_solid"): det J of a blend
  /// changes sign far enough across the axis, so validity needs the solid (certify_within).
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  /// The certificate for inputs in `box` (certificate.cpp): Fold with a point of the box where det J <= 0; Valid when
  /// det J > 0 is proven on box ∩ band (Bernstein bounds, rule "skin_bernstein_det") and injectivity is shown (the
  /// box meets one rigid part only; every plane z = const is mapped into itself, "skin_plane_preserving"; or det J > 0
  /// wherever preimages of the box's image can lie, "skin_slice_roots"); Undecided otherwise, saying which step
  /// failed. Never Valid where det J <= 0.
  ValidityReport certify_within(const Frame& box, const CertifyOptions& options = {}) const override;
  bool needs_solid() const override { return !rigid_; }
  bool is_global() const override { return false; }
  /// The band's slab (slab_region): the tails are the bones' rigid motions.
  Frame region() const override { return slab_region(frame_, profile_); }
  /// b - a, the tolerance scale.
  double diameter() const override { return profile_.length(); }
  /// 1 for rigid bones, else infinite (|T_1 x - T_0 x| grows across the axis).
  double lipschitz_bound() const override;
  /// An upper bound of |J| over the box: 1 + max p' · max over the box of |∂F/∂w| (docs/stack-format.md "skin").
  double lipschitz_bound_within(const Frame& box) const override;
  /// The band's planes for the linear profile (the weight's gradient jumps there), and for the smooth one too
  /// (the map is only C1 there: its second derivative jumps); none for rigid bones.
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<SkinStage>(*this); }

 private:
  // The map at weight w and the derivative ∂F/∂w at x (J = ∂F/∂x at fixed w + ∂F/∂w ⊗ ∇w).
  void blend_at(const Vec3& x, double w, Vec3* y, Mat3* Jw, Vec3* dFdw) const;
  // An upper bound of |∂F/∂w| over the parallelepiped with these world corners, for every w in [0, 1].
  double dfdw_bound(const std::array<Vec3, 8>& corners) const;
  // The det J bounds and the injectivity rule of the certificate (certificate.cpp).
  friend struct SkinCertifier;

  SkinMethod method_;
  std::array<Bone, 2> bones_;
  AxialFrame frame_;
  TrimProfile profile_;
  std::string name_;
  std::array<Mat3, 2> R_;
  std::array<Vec3, 2> c_;  // T_j x = R_j x + c_j
  std::array<DualQuaternion, 2> q_;
  bool rigid_ = false;
};

}  // namespace ffd::kernel
