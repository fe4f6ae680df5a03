// The solid concept shared by implicit, VDB and mesh solids (docs/design.md §4–5): classify a point,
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
  ProgressFn progress = {};
  /// The caller has already certified the stack for this solid (certify_for, ffd/solids/core/validity.hpp) and
  /// accepts the answer: the mass properties then skip their own check. Also for tests that measure a folded or
  /// uncertified map on purpose (the integrals are computed, but describe no solid).
  bool assume_valid = false;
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
  /// through the Jacobian). Points without a preimage are Outside. Every kind runs classify_pulled_back
  /// (pullback.hpp) with its own source test; this default, for a kind without one, calls classify() on each
  /// preimage with the band widened by |J^-1|_F (>= 1 / sigma_min(J): conservative). Runs on TBB workers.
  virtual void classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                                 double tolerance_world, PointClass* out) const;

  /// Mass properties of the TRUE deformed solid stack(Ω) (an empty stack: the solid itself). Unless
  /// options.assume_valid, every kind first requires certify_for(stack, this) to be valid and throws
  /// InvalidDeformation (ffd/solids/core/validity.hpp) otherwise (docs/design.md §5).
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

/// "(x, y, z)" with 6 significant digits, for messages.
std::string format_point(const Vec3& p);

}  // namespace ffd::solids
