// The twist stage (Barr 1984, "Global and local deformations of solid primitives", §"twisting"; docs/stack-format.md
// "twist"): in the axial frame (d, e, z) of ffd/kernel/axial.hpp the plane z = const rotates about the axis line by
// φ(z) = θ p(z), right-handed, z unchanged:
//
//   (d', e') = R(φ(z)) (d, e),   z' = z,   det J = 1.
//
// Below the trim plane a the map is the identity, above b the rigid rotation by θ. The inverse is the rotation
// back by -φ(z') (z is unchanged), in closed form.
#pragma once

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stage.hpp"

#include <memory>
#include <string>

namespace ffd::kernel {

class TwistStage final : public Stage {
 public:
  /// `angle_degrees`: the total rotation over the slab (any finite value, negative turns the other way). Throws
  /// InvalidArgument for a non-finite angle.
  TwistStage(AxialFrame frame, TrimProfile profile, double angle_degrees, std::string name = {});

  const AxialFrame& frame() const { return frame_; }
  const TrimProfile& profile() const { return profile_; }
  /// The angle as given (degrees) and in radians.
  double angle_degrees() const { return angle_degrees_; }
  double angle_radians() const { return theta_; }

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "twist"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// Closed form: Identity below the plane a (x = y), else Converged with the rotation back. Failed for a
  /// non-finite y.
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  /// The twist is a bijection of space: the one inverse.
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Always valid (rule "twist_closed_form"): det J = 1 everywhere, and each plane z = const is rotated onto itself.
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  bool is_global() const override { return false; }
  /// The slab (slab_region): the tails are the identity and a rigid rotation.
  Frame region() const override { return slab_region(frame_, profile_); }
  /// b - a, the tolerance scale.
  double diameter() const override { return profile_.length(); }
  /// Infinite for a non-zero angle: the speed of a point grows with its distance from the axis (1 for angle 0).
  double lipschitz_bound() const override;
  /// sup of |J| over the box: |J| = |[[1, φ' r], [0, 1]]| with r the distance from the axis (docs/stack-format.md).
  double lipschitz_bound_within(const Frame& box) const override;
  /// The trim planes for the linear profile (the Jacobian jumps there); none for the smooth one (C1).
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<TwistStage>(*this); }

 private:
  AxialFrame frame_;
  TrimProfile profile_;
  double angle_degrees_;
  double theta_;
  std::string name_;
};

}  // namespace ffd::kernel
