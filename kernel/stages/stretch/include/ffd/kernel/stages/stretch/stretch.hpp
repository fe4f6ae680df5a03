// The stretch stage (docs/stack-format.md "stretch"): in the axial frame (d, e, z) of ffd/kernel/axial.hpp the slab
// a <= z <= b becomes a <= z' <= a + factor (b - a) along the axis,
//
//   z' = g(z) = z + (factor - 1)(b - a) p(z),   g'(z) = 1 + (factor - 1)(b - a) p'(z),
//
// the identity below a and the translation by (factor - 1)(b - a) along the axis above b (the linear profile gives
// g' = factor on the slab). Without `preserve_volume` the cross-section is unchanged and det J = g'; with it the
// cross-section scales by q = 1/sqrt(g') so det J = q² g' ≡ 1. The inverse solves g(z) = z' on the slab: closed form
// for the linear profile, a safeguarded Newton on the cubic g for the smooth one, to rounding.
//
// g' must stay positive: always for the linear profile (factor > 0), for the smooth one when factor > 1/3 (the
// smallest g' is 1 + 1.5 (factor - 1), at the slab's middle). A smooth stretch with factor <= 1/3 folds the slab
// (the certificate says Fold); with preserve_volume it has no cross-section scale there and is refused.
//
// The linear profile with preserve_volume (factor != 1) tears: q jumps from 1 to 1/sqrt(factor) at the trim planes.
// Such a stage is global (is_global): like a lattice that moves its box's boundary, it is valid only for a solid
// strictly inside its region, the slab.
#pragma once

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stage.hpp"

#include <memory>
#include <string>

namespace ffd::kernel {

class StretchStage final : public Stage {
 public:
  /// `factor`: the slab's new length over its old one. Throws InvalidArgument unless it is finite and > 0, and, with
  /// preserve_volume and the smooth profile, > 1/3 (so that g' > 0 and 1/sqrt(g') exists).
  StretchStage(AxialFrame frame, TrimProfile profile, double factor, bool preserve_volume = false,
               std::string name = {});

  const AxialFrame& frame() const { return frame_; }
  const TrimProfile& profile() const { return profile_; }
  double factor() const { return factor_; }
  bool preserve_volume() const { return preserve_volume_; }
  /// g(z) and g'(z) (see above).
  double axial_map(double z) const;
  double axial_derivative(double z) const;
  /// The smallest g' over all z: min(1, factor) (linear) or min(1, 1 + 1.5 (factor - 1)) (smooth).
  double min_axial_derivative() const;

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "stretch"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// Identity below the plane a (x = y), else Converged with the one solution of g(z) = z' (the lowest one for a
  /// folded smooth stretch). Failed for a non-finite y.
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Every solution of g(z) = z' (one unless the smooth profile folds, factor <= 1/3), each with its cross-section.
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Rule "stretch_closed_form": Valid when min g' > 0, with min det J = min g' (1 with preserve_volume); else Fold at
  /// the slab's middle on the axis, det J = min g' there.
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  /// True only for the linear profile with preserve_volume and factor != 1 (it tears at the trim planes).
  bool is_global() const override;
  /// The slab (slab_region): the tails are the identity and a translation.
  Frame region() const override { return slab_region(frame_, profile_); }
  /// b - a, the tolerance scale.
  double diameter() const override { return profile_.length(); }
  /// max(1, max g') without preserve_volume; with it: over the slab max(factor, 1/sqrt(factor)) for the global linear
  /// stage, infinite for the smooth one (dd'/dz = q'(z) d grows with the distance from the axis).
  double lipschitz_bound() const override;
  /// sup of |J| over the box: |[[q_max, |q'|_max r_max], [0, g'_max]]| (docs/stack-format.md); for the tearing linear
  /// preserve_volume stage, infinite when the box crosses a trim plane.
  double lipschitz_bound_within(const Frame& box) const override;
  /// The trim planes where the Jacobian jumps: for the linear profile, and for the smooth one with preserve_volume
  /// (q' involves p'', which jumps at the planes); none for the smooth one without it (C1).
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<StretchStage>(*this); }

 private:
  // Every t in [0, 1] with t + (factor - 1) P(t) = w (P the profile in t), ascending.
  std::vector<double> slab_roots(double w) const;
  // The preimage of y whose axial coordinate is z (given by a root or a tail).
  Vec3 preimage_at(const Vec3& y, double z_image, double z) const;

  AxialFrame frame_;
  TrimProfile profile_;
  double factor_;
  bool preserve_volume_;
  std::string name_;
};

}  // namespace ffd::kernel
