// The taper stage (Barr 1984, "Global and local deformations of solid primitives", §"tapering";
// docs/stack-format.md "taper"): in the axial frame (d, e, z) of ffd/kernel/axial.hpp the cross-section scales about
// the axis line by s(z) = 1 + (scale - 1) p(z), z unchanged:
//
//   both:    d' = s d, e' = s e, z' = z,   det J = s²
//   toward:  d' = s d, e' = e,   z' = z,   det J = s
//
// Below the trim plane a the map is the identity, above b the cross-section keeps the end scale. With scale > 0,
// s >= min(1, scale) > 0 everywhere; the inverse divides by s(z') (z is unchanged), in closed form.
#pragma once

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stage.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace ffd::kernel {

/// Which directions across the axis a taper scales: both d and e, or only d (toward).
enum class TaperDirections { Both, Toward };

/// "both" or "toward" (the file's spelling).
std::string_view to_string(TaperDirections directions);

class TaperStage final : public Stage {
 public:
  /// `scale`: the cross-section scale at the plane b (1 at a). Throws InvalidArgument unless it is finite and > 0.
  TaperStage(AxialFrame frame, TrimProfile profile, double scale, TaperDirections directions = TaperDirections::Both,
             std::string name = {});

  const AxialFrame& frame() const { return frame_; }
  const TrimProfile& profile() const { return profile_; }
  double scale() const { return scale_; }
  TaperDirections directions() const { return directions_; }
  /// s(z) = 1 + (scale - 1) p(z).
  double scale_at(double z) const { return 1.0 + (scale_ - 1.0) * profile_.value(z); }

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "taper"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// Closed form: Identity below the plane a (x = y), else Converged, dividing by s(z). Failed for a non-finite y.
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  /// The taper is a bijection of space (s > 0): the one inverse.
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Valid (rule "taper_closed_form"): det J = s² (or s) >= min(1, scale)² (or min(1, scale)) > 0, and each plane
  /// z = const is scaled onto itself.
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  bool is_global() const override { return false; }
  /// The slab (slab_region): the tails are the identity and the end scale.
  Frame region() const override { return slab_region(frame_, profile_); }
  /// b - a, the tolerance scale.
  double diameter() const override { return profile_.length(); }
  /// Infinite unless scale = 1: dd'/dz = s'(z) d grows with the distance from the axis.
  double lipschitz_bound() const override;
  /// sup of |J| over the box: |J| <= |[[s_max, |s'|_max |d|_max], [0, 1]]| (docs/stack-format.md).
  double lipschitz_bound_within(const Frame& box) const override;
  /// The trim planes for the linear profile (the Jacobian jumps there); none for the smooth one (C1).
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<TaperStage>(*this); }

 private:
  AxialFrame frame_;
  TrimProfile profile_;
  double scale_;
  TaperDirections directions_;
  std::string name_;
};

}  // namespace ffd::kernel
