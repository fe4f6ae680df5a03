// Implicit solids (docs/design.md §4): analytic signed functions, negative inside, combined by CSG and placed
// rigidly. A shape is stored as a flat post-order program (no pointer tree), so arbitrarily deep CSG
// expressions are built, copied, evaluated and destroyed without recursion.
//
// Every primitive's function is 1-Lipschitz (|phi(p) - phi(q)| <= |p - q|) and vanishes on the surface, so
// |phi(p)| never exceeds the distance from p to the surface. Sphere, box, rounded box, cylinder, capsule and
// torus are exact signed distances; the superellipsoid |x/a|^e + |y/b|^e + |z/c|^e <= 1 (e >= 1) uses its
// e-norm gauge scaled down to Lipschitz 1. Union (min), intersection (max) and difference (max(a, -b)) keep
// the Lipschitz bound, and rigid placements keep distances. That bound is what the adaptive quadrature
// (solids/implicit/src/mass.cpp) uses to prove a whole cell inside or outside.
//
// A deformed implicit solid is lazy (docs/design.md §4): a point y of F(Ω) is classified by phi(F^-1(y)).
#pragma once

#include "ffd/solids/core/solid.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ffd::solids {

/// A rigid motion: world = rotation * local + translation. The rotation is orthonormal with det +1.
struct RigidTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  /// Throws kernel::InvalidArgument when `rotation` is not a rotation (|R^T R - I| or |det R - 1| > 1e-9)
  /// or a value is not finite.
  RigidTransform(const Mat3& rotation, const Vec3& translation);
  RigidTransform() = default;

  static RigidTransform translate(const Vec3& t) { return RigidTransform(Mat3::Identity(), t); }
  /// Rotation by `degrees` about `axis` (any non-zero length), through the origin.
  static RigidTransform rotate(const Vec3& axis, double degrees);

  Vec3 to_world(const Vec3& local) const { return rotation * local + translation; }
  Vec3 to_local(const Vec3& world) const { return rotation.transpose() * (world - translation); }
  /// this ∘ inner: first inner, then this.
  RigidTransform operator*(const RigidTransform& inner) const;
  bool is_identity() const { return rotation == Mat3::Identity() && translation == Vec3::Zero(); }
};

enum class ImplicitPrimitive : std::uint8_t {
  Sphere,          ///< params: radius
  Box,             ///< params: half extents a, b, c
  RoundedBox,      ///< params: half extents a, b, c, edge radius r (r <= min(a,b,c))
  Superellipsoid,  ///< params: radii a, b, c, exponent e >= 1 (2: ellipsoid; large: a rounded bar)
  Cylinder,        ///< params: radius, half height (axis z, capped)
  Capsule,         ///< params: radius, half length of the axis segment (axis z)
  Torus            ///< params: major radius R, minor radius r < R (in the xy-plane, axis z)
};
enum class CsgOperation : std::uint8_t {
  Union,         ///< min
  Intersection,  ///< max
  Difference     ///< first minus all others: max(a, -b1, -b2, ...)
};

/// "sphere", "box", "rounded_box", "superellipsoid", "cylinder", "capsule", "torus".
std::string_view to_string(ImplicitPrimitive p);
/// "union", "intersection", "difference".
std::string_view to_string(CsgOperation op);

/// One step of a shape's post-order program.
struct ImplicitInstruction {
  enum class Code : std::uint8_t {
    Primitive,      ///< push phi_primitive(current point)
    Operation,      ///< pop `arity` values, push their combination
    PushPlacement,  ///< current point := placement^-1(current point) (pushed on the point stack)
    PopPlacement    ///< pop the point stack
  };
  Code code = Code::Primitive;
  ImplicitPrimitive primitive = ImplicitPrimitive::Sphere;
  CsgOperation operation = CsgOperation::Union;
  std::uint32_t arity = 0;
  std::array<double, 4> params{0, 0, 0, 0};
  RigidTransform placement;
};

/// An implicit shape: a CSG expression over placed primitives. Value type; cheap to move.
class ImplicitShape {
 public:
  /// Factories. Throw kernel::InvalidArgument on non-finite or non-positive sizes (and r > min half extent
  /// for a rounded box, exponent < 1 for a superellipsoid, minor >= major radius for a torus).
  static ImplicitShape sphere(double radius);
  static ImplicitShape box(const Vec3& half_extents);
  static ImplicitShape rounded_box(const Vec3& half_extents, double edge_radius);
  static ImplicitShape superellipsoid(const Vec3& radii, double exponent);
  static ImplicitShape cylinder(double radius, double half_height);
  static ImplicitShape capsule(double radius, double half_length);
  static ImplicitShape torus(double major_radius, double minor_radius);

  /// n-ary CSG over one or more operands (difference: the first minus all others). Throws
  /// kernel::InvalidArgument when `operands` is empty.
  static ImplicitShape combine(CsgOperation op, std::vector<ImplicitShape> operands);

  /// This shape moved rigidly by t (applied after any placement it already has).
  ImplicitShape placed(const RigidTransform& t) const&;
  ImplicitShape placed(const RigidTransform& t) &&;

  const std::vector<ImplicitInstruction>& program() const { return program_; }
  /// Number of primitives.
  std::size_t primitive_count() const;
  /// Largest nesting depth of CSG operations and placements.
  std::size_t depth() const;

  /// Builds a shape from a post-order program; throws kernel::InvalidArgument when it is malformed
  /// (stack underflow, unbalanced placements, not exactly one result, bad primitive parameters).
  static ImplicitShape from_program(std::vector<ImplicitInstruction> program);

 private:
  std::vector<ImplicitInstruction> program_;
};

/// Evaluates a shape: value, gradient, bounds. Thread-safe for concurrent const use.
class ImplicitFunction {
 public:
  explicit ImplicitFunction(ImplicitShape shape);

  const ImplicitShape& shape() const { return shape_; }
  /// Signed function, negative inside, world units, 1-Lipschitz; |value| <= distance to the surface.
  double value(const Vec3& p) const;
  /// Gradient by central differences of step `step_world` (> 0; default: 1e-6 of the bounds' diagonal).
  Vec3 gradient(const Vec3& p, double step_world = 0.0) const;
  /// First-order signed distance value / |gradient| (equal to value for the exact-distance primitives
  /// away from CSG creases); value itself when the gradient vanishes.
  double first_order_distance(const Vec3& p) const;
  /// Lipschitz constant of value() (1 by construction).
  double lipschitz() const { return 1.0; }
  /// World AABB containing the solid (exact for single primitives up to rotation).
  const Box3& bounds() const { return bounds_; }

 private:
  ImplicitShape shape_;
  Box3 bounds_;
  std::size_t max_points_ = 1;
  std::size_t max_values_ = 1;
  double default_step_ = 1e-6;
};

/// Options of the adaptive quadrature behind ImplicitSolid::mass_properties.
struct ImplicitQuadratureOptions {
  /// Stop when the estimated absolute error of the weighted moments is below this fraction of the volume
  /// (the effective tolerance is max(this, MassOptions::relative_tolerance)).
  double relative_tolerance = 1e-6;
  /// Resource guard: at most this many cells are evaluated; the estimate then says how far it got.
  std::size_t max_cells = 100000;
  /// Cells are never split below this depth below the initial grid.
  int max_depth = 14;
  /// Initial grid: this many cells along the longest side of the bounds.
  int initial_cells = 8;
};

/// Statistics of the last adaptive quadrature (for logs and tests).
struct ImplicitQuadratureReport {
  std::size_t cells_evaluated = 0;
  std::size_t inside_cells = 0;
  std::size_t boundary_cells = 0;
  std::size_t unresolved_cells = 0;  ///< reached max_depth with a non-negligible error
  double error_estimate_abs = 0.0;   ///< absolute, volume units
  bool converged = false;
};

/// An implicit shape as a Solid.
class ImplicitSolid final : public Solid {
 public:
  explicit ImplicitSolid(ImplicitShape shape, ImplicitQuadratureOptions quadrature = {});

  const ImplicitFunction& function() const { return function_; }
  const ImplicitShape& shape() const { return function_.shape(); }
  const ImplicitQuadratureOptions& quadrature_options() const { return quadrature_; }
  void set_quadrature_options(const ImplicitQuadratureOptions& o) { quadrature_ = o; }

  std::string_view kind() const override { return "implicit"; }
  Box3 bounds() const override { return function_.bounds(); }
  /// Inside when the first-order distance < -tolerance_world, outside when > tolerance_world, else boundary.
  void classify(const double* xyz, std::size_t n, double tolerance_world, PointClass* out) const override;
  /// Lazy deformation: phi(F^-1(y)); the band is measured in the deformed space through J^-T grad phi.
  void classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                         double tolerance_world, PointClass* out) const override;

  /// ∫_Ω g(F(x)) det J(x) dx, g in {1, y, y y^T}, by adaptive quadrature over an octree of the source bounds:
  /// cells proven inside (Lipschitz bound) get a tensor Gauss rule, boundary cells a height-function rule
  /// (roots of phi along the steepest axis); each cell's error is the difference of two rule orders, the
  /// cell with the largest error is split first. method "adaptive_octree_quadrature"; error_estimate is the
  /// summed cell estimate relative to the volume.
  MassProperties mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const override;
  /// Same, with the quadrature statistics.
  MassProperties mass_properties(const kernel::DeformationStack& stack, const MassOptions& options,
                                 ImplicitQuadratureReport* report) const;

  /// Surface points: centres of boundary cells of a 64-cells-across octree, projected onto phi = 0.
  std::vector<Vec3> hull_samples() const override;
  /// Surface samples four times finer than hull_samples(), radius one cell diagonal: every cell that can meet the
  /// surface (|phi(centre)| <= half its diagonal, phi 1-Lipschitz) contributes the point Newton reaches from its
  /// centre.
  HullCover hull_cover() const override;

  /// phi(F^-1(y)) and its first-order distance in the deformed space, phi / |J^-T grad phi|
  /// (+infinity when y has no preimage).
  double deformed_distance(const kernel::DeformationStack& stack, const Vec3& y) const;

 private:
  ImplicitFunction function_;
  ImplicitQuadratureOptions quadrature_;
};

/// Surface samples of an implicit function: about `cells_across` cells along the longest side, boundary
/// cells' centres projected onto phi = 0 by a few Newton steps.
std::vector<Vec3> implicit_surface_samples(const ImplicitFunction& f, int cells_across);

}  // namespace ffd::solids
