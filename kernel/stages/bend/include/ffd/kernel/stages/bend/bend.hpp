// The bend stage (Barr 1984, "Global and local deformations of solid primitives", §"bending"; docs/stack-format.md
// "bend"): in the axial frame (d, e, z) of ffd/kernel/axial.hpp the axis line bends in the (d, z) plane toward +d
// (toward') by the angle θ over the slab, keeping its length. Its tangent angle is φ(z) = θ p(z), its curvature
// κ(z) = θ p'(z), and the bent axis is
//
//   c(z) = (0, z) for z <= a,   c(z) = (0, a) + ∫_a^z (sin φ, cos φ) dt on the slab,   straight beyond b
//
// ((d, z) components). With the unit tangent T = (sin φ, cos φ) and the normal n = (cos φ, -sin φ) (n = +d at the
// plane a), a point goes to
//
//   F(d, e, z) = c(z) + d n(z) + e ê,   det J = 1 - κ(z) d.
//
// Below a this is the identity, above b the rigid motion of the end plane. The linear profile bends the slab into a
// circular arc of radius R = (b - a)/θ about the centre (R, a); the smooth profile's c has no closed form and is
// integrated by Gauss–Legendre rules to rounding (bend.cpp). A negative angle bends toward -d (κ < 0).
//
// The bend is valid only where κ d < 1 — on the near side of the centre of curvature — and, for |θ| >= 180°, where
// its tails do not meet: on all of space it is not, so certify() is Undecided and certify_within(box) decides for a
// box holding the solid (certificate.cpp).
#pragma once

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stage.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace ffd::kernel {

class BendStage final : public Stage {
 public:
  /// `angle_degrees`: the total bend of the axis over the slab, toward `toward` (negative: away from it). Throws
  /// InvalidArgument for a non-finite angle or one beyond ±kMaxDegrees (a resource guard: the smooth profile's
  /// curve table grows with the angle).
  BendStage(AxialFrame frame, TrimProfile profile, double angle_degrees, std::string name = {});

  /// Largest |angle_degrees| accepted: 100 turns.
  static constexpr double kMaxDegrees = 36000.0;

  const AxialFrame& frame() const { return frame_; }
  const TrimProfile& profile() const { return profile_; }
  double angle_degrees() const { return angle_degrees_; }
  double angle_radians() const { return theta_; }
  /// The smallest radius of curvature, 1 / max |κ|: (b - a)/|θ| (linear) or (b - a)/(1.5 |θ|) (smooth); infinite
  /// for angle 0. Model units.
  double min_radius() const;

  /// The bent axis c(z) in the bending plane, (d, z) components (model units).
  Eigen::Vector2d axis_curve(double z) const;
  /// φ(z) and κ(z) = φ'(z).
  double tangent_angle(double z) const { return theta_ * profile_.value(z); }
  double curvature(double z) const { return theta_ * profile_.slope(z) / profile_.length(); }

  using Stage::inverse;
  using Stage::map;
  std::string_view type() const override { return "bend"; }
  const std::string& name() const override { return name_; }
  Vec3 map(const Vec3& x) const override;
  Mat3 jacobian(const Vec3& x) const override;
  void map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const override;
  /// The preimage closest to the bent axis (the smallest |d|): the one preimage of a point whose preimage lies within
  /// the axis curve's reach (|d| < min_radius(), turning < 180°). Identity when that is below the plane a (x = y),
  /// else Converged; Failed for a non-finite y or when no preimage was found. Closed form for the linear profile
  /// (polar coordinates about the centre of curvature, polished by Newton), a bracketed Newton on z along the curve
  /// for the smooth one (bend.cpp).
  InverseResult inverse(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Every preimage (the lower and upper tails' and each root of the slab's projection condition, searched on a
  /// finer split), verified by mapping back.
  std::vector<Vec3> all_preimages(const Vec3& y, const InverseOptions& options = {}) const override;
  /// Undecided (rule "bend_needs_solid") for a non-zero angle, saying the condition d < min_radius(); Valid for
  /// angle 0 (the identity). Never Valid otherwise: that needs the solid (certify_within).
  ValidityReport certify(const CertifyOptions& options = {}) const override;
  /// The certificate for inputs in `box` (certificate.cpp): Valid when the box stays on the near side (max over its
  /// corners of σd, σ the sign of θ, below 1/max κ over its z range) and, when its part of the bend turns by 180° or
  /// more, the images of its parts below, in and above the slab are shown apart; Fold with a point of the box where
  /// det J <= 0; NotInjective with two points of the box with one image; otherwise Undecided saying what failed.
  ValidityReport certify_within(const Frame& box, const CertifyOptions& options = {}) const override;
  bool needs_solid() const override { return theta_ != 0.0; }
  bool is_global() const override { return false; }
  /// The slab (slab_region): the tails are the identity and a rigid motion.
  Frame region() const override { return slab_region(frame_, profile_); }
  /// b - a, the tolerance scale.
  double diameter() const override { return profile_.length(); }
  /// Infinite for a non-zero angle (|J| = max(1, |1 - κ d|) grows with d); 1 for angle 0.
  double lipschitz_bound() const override;
  /// sup of |J| = max(1, |1 - κ d|) over the box, from its range of d and its largest κ.
  double lipschitz_bound_within(const Frame& box) const override;
  /// The trim planes for the linear profile (κ jumps there); none for the smooth one (C1).
  std::vector<Plane> kink_planes() const override;
  std::unique_ptr<Stage> clone() const override { return std::make_unique<BendStage>(*this); }

 private:
  // One solution (z, d) of c(z) + d n(z) = Y in the bending plane, and whether it lies in the lower tail (then the
  // preimage is the point itself).
  struct Candidate {
    double z, d;
    bool lower;
  };
  // Every solution found for the local point (d, e, z) = `local`: the tails' and the slab's roots, those of the
  // slab searched on `refine` times the inverse's split. Verified: each maps back within `tolerance` (world units).
  std::vector<Candidate> candidates(const Vec3& local, int refine, double tolerance) const;
  // c on the closed slab (z in [a, b]), (d, z) components.
  Eigen::Vector2d slab_curve(double z) const;
  // The image of local (d, e, z) in local components.
  Vec3 map_local(const Vec3& l) const;
  // Slab roots of f(z) = (Y - c(z))·T(z) on `pieces` equal pieces of [a, b], each refined by bracketed Newton.
  void slab_roots(const Eigen::Vector2d& Y, int pieces, std::vector<Candidate>& out) const;
  // The polar candidates of the linear profile about the centre of curvature, polished by Newton.
  void circle_roots(const Eigen::Vector2d& Y, std::vector<Candidate>& out) const;
  // Newton on f from z (kept in [lo, hi]); returns the polished z.
  double polish(const Eigen::Vector2d& Y, double z, double lo, double hi) const;

  AxialFrame frame_;
  TrimProfile profile_;
  double angle_degrees_;
  double theta_;
  std::string name_;
  // Smooth profile: c at t_k = k/M of the slab, in units of b - a relative to (0, a); shared by copies.
  std::shared_ptr<const std::vector<Eigen::Vector2d>> table_;
  // c(b), computed once by the slab's own formula so the upper tail meets the slab exactly.
  Eigen::Vector2d end_;
};

}  // namespace ffd::kernel
