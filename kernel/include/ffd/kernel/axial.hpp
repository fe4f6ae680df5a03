// The axial frame and the trim profile shared by the procedural stages (Barr 1984, "Global and local deformations
// of solid primitives"; trim planes as in SolidWorks Flex): twist, taper, bend and stretch all act in the local
// coordinates (d, e, z) of an axis line and deform the slab a <= z <= b between two trim planes, with a profile
// p(z) that grows from 0 at a to 1 at b (docs/stack-format.md, "Procedural stages").
//
// Coordinates: z = (x - origin)·axis, d = (x - origin)·toward', e = (x - origin)·(axis × toward'), model units;
// (d, e, z) is right-handed. Everything here is a pure function of its arguments: safe from TBB workers.
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/types.hpp"

#include <Eigen/Geometry>

#include <string_view>
#include <vector>

namespace ffd::kernel {

/// The frame of a procedural stage: a point on the axis line, the axis direction and a second direction `toward`
/// that fixes d (toward made orthogonal to the axis) and e = axis × d.
class AxialFrame {
 public:
  /// `axis` and `toward` need not be unit or orthogonal; they are kept as given (writers emit them unchanged) and
  /// the unit frame is derived. Throws InvalidArgument (a std::invalid_argument) when a value is not finite,
  /// `axis` or `toward` is zero, or `toward` is parallel to `axis` (|sin| of their angle below kParallel).
  AxialFrame(const Vec3& origin, const Vec3& axis, const Vec3& toward);

  /// The values as given to the constructor (world units / any length).
  const Vec3& origin() const { return origin_; }
  const Vec3& given_axis() const { return given_axis_; }
  const Vec3& given_toward() const { return given_toward_; }

  /// Unit vectors of the local frame, world components: z (the axis), d (toward'), e = z × d.
  const Vec3& axis() const { return z_; }
  const Vec3& toward() const { return d_; }
  const Vec3& side() const { return e_; }
  /// The rotation [d e z] (columns): world = origin + rotation() * local.
  const Mat3& rotation() const { return rotation_; }

  /// (d, e, z) of a world point (three dot products, so z is bit for bit axial(x)).
  Vec3 to_local(const Vec3& x) const {
    const Vec3 v = x - origin_;
    return Vec3(d_.dot(v), e_.dot(v), z_.dot(v));
  }
  /// The world point of local (d, e, z).
  Vec3 to_world(const Vec3& local) const { return origin_ + rotation_ * local; }
  /// z of a world point alone.
  double axial(const Vec3& x) const { return z_.dot(x - origin_); }
  /// A Jacobian given in local components (rows and columns d, e, z) in world components: R J R^T.
  Mat3 to_world_jacobian(const Mat3& local) const { return rotation_ * local * rotation_.transpose(); }

  /// The refusal threshold on |sin(angle(axis, toward))|.
  static constexpr double kParallel = 1e-9;

 private:
  Vec3 origin_, given_axis_, given_toward_;
  Vec3 z_, d_, e_;
  Mat3 rotation_;
};

/// How the profile grows over the slab: linear (C0 at the trim planes) or the smoothstep 3t² - 2t³ (C1).
enum class ProfileKind { Linear, Smooth };

/// "linear" or "smooth" (the file's spelling).
std::string_view to_string(ProfileKind kind);

/// The trim profile p(z) over the range [a, b] (model units along the axis): 0 for z <= a, 1 for z >= b, with
/// t = (z - a) / (b - a) in between p = t (linear) or 3t² - 2t³ (smooth).
class TrimProfile {
 public:
  /// Throws InvalidArgument unless a < b and both lie within ±kMaxCoordinate.
  TrimProfile(double a, double b, ProfileKind kind);

  /// The largest |a|, |b| accepted, model units: a guard that keeps the slab's region (slab_region) and the
  /// stages' arithmetic finite.
  static constexpr double kMaxCoordinate = 1e15;

  double a() const { return a_; }
  double b() const { return b_; }
  /// b - a.
  double length() const { return length_; }
  ProfileKind kind() const { return kind_; }

  /// p(z), in [0, 1].
  double value(double z) const;
  /// p'(z), per model unit. The linear profile's derivative jumps at the planes; it is 1/(b - a) on the closed
  /// slab a <= z <= b (the slab side's value at the planes) and 0 outside.
  double derivative(double z) const;
  /// p''(z): 0 for the linear profile, (6 - 12t)/(b - a)² on the closed slab for the smooth one, 0 outside.
  double second_derivative(double z) const;
  /// dp/dt with t = (z - a)/(b - a): 1 (linear) or 6t(1 - t) (smooth) on the closed slab, 0 outside; formed without
  /// dividing by b - a, so p'(z) = slope(z) / (b - a) exactly as the stages use it.
  double slope(double z) const;
  /// d²p/dt²: 0 (linear) or 6 - 12t (smooth) on the closed slab, 0 outside.
  double slope_derivative(double z) const;
  /// The largest p' over all z: 1/(b - a) (linear) or 1.5/(b - a) (smooth, at the slab's middle).
  double max_derivative() const;
  /// The largest p' over [z1, z2] ∩ [a, b]; 0 when that is empty (z1 > z2 allowed: empty).
  double max_derivative(double z1, double z2) const;
  /// The largest |p''| over all z: 0 (linear) or 6/(b - a)² (smooth, at the planes).
  double max_abs_second_derivative() const;

 private:
  double a_, b_, length_;
  ProfileKind kind_;
};

/// Half-width of a procedural stage's region across the axis, in units of b - a (slab_region).
inline constexpr double kSlabRegionHalfWidth = 1e3;

/// The region of a procedural stage (Stage::region): the slab a <= z <= b of the frame, cut across the axis to
/// ±kSlabRegionHalfWidth·(b - a) in d and e. The stage differs from the identity on the whole half-space z > a;
/// the tails beyond the slab are the identity (z < a) and the end plane's motion (z > b), so the slab is where the
/// deformation happens and its size is the tolerance scale.
Frame slab_region(const AxialFrame& frame, const TrimProfile& profile);

/// The two trim planes {axis·x = axis·origin + a} and {... + b} (Stage::kink_planes).
std::vector<Plane> trim_planes(const AxialFrame& frame, const TrimProfile& profile);

/// Where a parallelepiped lies in a frame's local coordinates: the ranges of d and z over its corners (the
/// extremes of an affine function over a parallelepiped are at corners), and the largest distance from the axis
/// line (a convex function: also at a corner).
struct AxialExtent {
  double d_lo, d_hi, z_lo, z_hi;
  double r_max;
};
AxialExtent axial_extent(const AxialFrame& frame, const Frame& box);

/// Relative slack the procedural stages add to their closed-form bounds (Lipschitz constants, det J lower bounds) to
/// cover the rounding of the few operations that compute them.
inline constexpr double kProceduralBoundSlack = 1e-12;

/// The spectral norm of the 2×2 upper-triangular matrix [[a, b], [0, c]]:
/// sqrt((a² + b² + c² + sqrt((a² + b² + c²)² - 4 a² c²)) / 2). For a, b, c >= 0 it is non-decreasing in each
/// (a non-negative matrix's norm is monotone in its entries), which the stages' Lipschitz bounds rely on.
double upper_triangular_norm(double a, double b, double c);

}  // namespace ffd::kernel
