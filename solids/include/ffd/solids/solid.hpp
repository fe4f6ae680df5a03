// The solid concept shared by implicit, VDB and mesh solids (DESIGN.md §4–5): classify a point,
// bounds, mass properties through a deformation stack.
//
// Sign convention (stated once, OpenVDB's): signed distance is negative inside.
#pragma once

#include "ffd/kernel/progress.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/types.hpp"

#include <cstddef>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ffd::solids {

using kernel::Box3;
using kernel::Mat3;
using kernel::Vec3;

struct TriangleMesh;
struct HullCover;

enum class PointClass : unsigned char { Inside, Outside, Boundary };
/// "inside", "outside", "boundary".
std::string_view to_string(PointClass c);

/// Mass properties of a solid of uniform density. Inertia is about the centroid:
/// I = ∫ rho (|r|^2 Id - r r^T) dV with r = y - centroid.
struct MassProperties {
  double volume = 0.0;
  double density = 1.0;
  double mass = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
  /// Eigenvalues of `inertia`, ascending.
  Vec3 principal_moments = Vec3::Zero();
  /// Columns are the principal axes (unit, right-handed), in the order of principal_moments.
  Mat3 principal_axes = Mat3::Identity();
  /// Honest bound or estimate of the relative error of `volume`; 0 only when exact in exact arithmetic.
  double error_estimate = 0.0;
  /// How it was computed, e.g. "divergence_theorem_exact_gauss", "adaptive_quadrature".
  std::string method;
};

/// Raw moments of a region: M0 = ∫ dV, M1 = ∫ y dV, M2 = ∫ y y^T dV (world units).
struct Moments {
  double m0 = 0.0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  Moments& operator+=(const Moments& o) {
    m0 += o.m0;
    m1 += o.m1;
    m2 += o.m2;
    return *this;
  }
};

/// Volume, centroid, central inertia, principal moments and axes from raw moments and a density.
MassProperties mass_properties_from_moments(const Moments& moments, double density);

/// Progress and cancellation hook for long operations (ffd/kernel/progress.hpp): called with a fraction in
/// [0,1], only from the thread that started the operation; return false to cancel (the operation then throws
/// Cancelled). May be empty.
using kernel::Cancelled;
using kernel::ProgressFn;

struct MassOptions {
  double density = 1.0;
  /// Target relative accuracy of adaptive methods (exact methods ignore it).
  double relative_tolerance = 1e-10;
  ProgressFn progress;
};

/// Something that can classify points and provide mass properties.
class Solid {
 public:
  virtual ~Solid() = default;
  /// "mesh", "vdb" or "implicit".
  virtual std::string_view kind() const = 0;
  /// World AABB of the undeformed solid.
  virtual Box3 bounds() const = 0;
  /// Classifies n source-space points (row-major n×3) with a band of half-width tolerance_world.
  virtual void classify(const double* xyz, std::size_t n, double tolerance_world, PointClass* out) const = 0;

  /// Classifies n points of the DEFORMED solid stack(Ω) (row-major n×3): inverse map, then the source test,
  /// the boundary band of half-width tolerance_world measured in the deformed space (to first order,
  /// through the Jacobian). Points without a preimage are Outside. The default implementation calls
  /// stack.inverse then classify() with the band scaled by the local Jacobian's smallest singular value.
  virtual void classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                                 double tolerance_world, PointClass* out) const;

  /// Mass properties of the TRUE deformed solid stack(Ω) (an empty stack: the solid itself).
  virtual MassProperties mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const = 0;

  /// Points on or near the boundary (mesh: vertices; level set: surface voxel centres; implicit: a surface
  /// sampling): bounding boxes, sampling around the surface.
  virtual std::vector<Vec3> hull_samples() const = 0;
  /// The boundary as check_solid_fits needs it (see HullCover).
  virtual HullCover hull_cover() const = 0;
};

/// What the containment check knows of a solid's boundary (the image of a closed solid under an injective map
/// lies inside a box, which is convex, when the image of its boundary does). A mesh gives its triangles, the
/// boundary itself; a sampled solid gives points and a radius such that every boundary point lies within
/// `radius` of one of them.
struct HullCover {
  const TriangleMesh* mesh = nullptr;
  std::vector<Vec3> points;
  double radius = 0.0;
};

/// Whether the solid lies strictly inside each global stage's box: the image of the solid under the stages
/// before it. One entry per stage; local stages always fit. Containment is shown, not sampled: with L the
/// product of the earlier stages' Lipschitz bounds, a boundary point within r of a point whose image is inside by
/// more than L r has its image inside too; mesh triangles are subdivided until that holds (at most
/// kFitMaxDepth halvings) and sampled solids are held to their radius. What cannot be shown is a misfit
/// (`undecided`), as an undecided certificate is not valid.
struct StageFit {
  std::size_t stage = 0;
  bool global = false;
  bool fits = true;
  /// Misfit only: no image point was found outside, but the images come too close to the box's faces for
  /// containment to be shown.
  bool undecided = false;
  /// For a misfit: an image point (in that stage's input space) outside the box, or the one nearest its faces.
  Vec3 witness = Vec3::Zero();
  /// Smallest distance of any evaluated image point to the box's faces, world units (negative: outside).
  double margin = std::numeric_limits<double>::infinity();
};
inline constexpr int kFitMaxDepth = 24;
std::vector<StageFit> check_solid_fits(const Solid& solid, const kernel::DeformationStack& stack);
/// Why a misfit is one, for messages: "(a point of the solid's image at (x, y, z) is not strictly inside)" or, when
/// undecided, how close the image comes and where.
std::string describe_misfit(const StageFit& fit);

/// "(x, y, z)" with 6 significant digits, for messages.
std::string format_point(const Vec3& p);

}  // namespace ffd::solids
