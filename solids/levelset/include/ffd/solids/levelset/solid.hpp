// Level-set solids (docs/design.md §4–5): an OpenVDB narrow-band signed distance field (openvdb::FloatGrid,
// negative inside) behind the Solid concept, its warp through a deformation stack by inverse resampling, and
// conversions between level sets, implicit solids and triangle meshes.
//
// This header does not include OpenVDB; code that needs the grid itself includes ffd/solids/levelset/grid.hpp.
// Units: world units (model units, e.g. mm) unless a name says voxels.
#pragma once

#include "ffd/solids/implicit/solid.hpp"
#include "ffd/solids/core/solid.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <cstddef>
#include <memory>
#include <string>

namespace ffd::solids {

namespace detail {
struct VdbGridHolder;  // defined in grid.hpp
struct VdbSolidAccess;  // grid.hpp: the grid behind a VdbSolid, for the translation units that link OpenVDB
}

/// Thrown when a level-set operation would exceed its voxel budget (a voxel size too small for the solid).
class ResourceLimit : public kernel::InvalidArgument {
 public:
  using kernel::InvalidArgument::InvalidArgument;
};

/// A level set as a Solid. Immutable; cheap to share. Made from a grid by make_vdb_solid (grid.hpp), which is
/// also where the grid is read back (vdb_grid).
class VdbSolid final : public Solid {
 public:
  ~VdbSolid() override;

  /// Voxel edge length, world units.
  double voxel_size() const { return voxel_size_; }
  /// Narrow-band half width (background / voxel size), voxels.
  double half_width_voxels() const { return half_width_voxels_; }
  std::size_t active_voxels() const { return active_voxels_; }
  const std::string& grid_name() const { return name_; }

  /// Trilinearly interpolated signed distance at a world point (±background beyond the narrow band).
  double value(const Vec3& x) const;
  /// Value and world-space gradient of the trilinear interpolant.
  double value_and_gradient(const Vec3& x, Vec3& gradient) const;

  std::string_view kind() const override { return "vdb"; }
  Box3 bounds() const override { return bounds_; }
  /// Interpolated distance: inside below -tolerance_world, outside above, else boundary.
  void classify(const double* xyz, std::size_t n, double tolerance_world, PointClass* out) const override;
  /// Inverse map (batched, parallel), then the interpolated distance; the band is measured in the deformed space
  /// to first order (phi / |J^-T grad phi|). Points without a preimage are outside.
  void classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                         double tolerance_world, PointClass* out) const override;
  /// ∫ H(-phi(x)) g(F(x)) det J(x) dx over the source by voxel quadrature: interior tiles by tensor Gauss rules,
  /// leaf voxels by the midpoint rule with a smoothed Heaviside of width 1.5 voxels. method
  /// "voxel_quadrature_smoothed_heaviside"; error_estimate from the change between widths 1.5 and 3 voxels plus
  /// the level set's own O(h^2) representation error (see solids/levelset/src/solid.cpp).
  MassProperties mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const override;
  /// Centres of active voxels with |phi| <= one voxel (the surface, to within a voxel).
  std::vector<Vec3> hull_samples() const override;
  /// hull_samples() with radius sqrt(3)/2 voxels: the nearest voxel centre to a zero-crossing point is that
  /// close, so its |phi| is at most that (phi a distance) and it is a sample.
  HullCover hull_cover() const override;

 private:
  friend struct detail::VdbSolidAccess;
  explicit VdbSolid(std::shared_ptr<const detail::VdbGridHolder> grid);

  std::shared_ptr<const detail::VdbGridHolder> grid_;
  double voxel_size_ = 0.0;
  double half_width_voxels_ = 0.0;
  std::size_t active_voxels_ = 0;
  std::string name_;
  Box3 bounds_;
};

/// How a warped level set is made a proper signed distance field again.
enum class Renormalization {
  Tracker,  ///< openvdb::tools::LevelSetTracker: Eikonal normalisation iterations, then trimming to the band
  Rebuild   ///< openvdb::tools::levelSetRebuild: zero crossing -> mesh -> exact narrow band of the source's width
};

struct VdbWarpOptions {
  Renormalization renormalization = Renormalization::Tracker;
  /// Extra widening of the band edges' forward images beyond the cells' images, voxels (0 suffices: target
  /// voxels outside the images map outside the source band and would be switched off).
  int extra_dilation_voxels = 0;
  /// Accuracy of the inverse map at each target voxel, voxels (the trilinear source values are far coarser).
  double inverse_tolerance_voxels = 1e-3;
  /// Eikonal iterations of the tracker renormalisation; negative: the band's half width minus one (at least 1).
  int normalize_iterations = -1;
  /// Resource guard on the candidate target voxels.
  std::size_t max_voxels = 400000000;
  ProgressFn progress;
  /// The caller has already certified the stack for the source (certify_for, ffd/solids/core/validity.hpp): skip
  /// the check.
  bool assume_valid = false;
};

struct VdbWarpResult {
  std::unique_ptr<VdbSolid> solid;
  std::size_t source_active_voxels = 0;
  /// Target voxels evaluated (forward image of the source band, dilated).
  std::size_t candidate_voxels = 0;
  std::size_t target_active_voxels = 0;
  /// Candidate voxels whose inverse failed (kernel status Failed); they are taken as outside.
  std::size_t inverse_failures = 0;
  /// Widening of the band edges' images (options.extra_dilation_voxels), voxels.
  int dilation_voxels = 0;
  /// Extreme singular values of J seen over the source band (leaf centres).
  double min_stretch = 1.0, max_stretch = 1.0;
  /// Voxels added after the renormalisation where the map compresses, so the band keeps the source's width
  /// there (the image of the source band is thinner than a band by the compression); first-order Eikonal values.
  std::size_t band_restored_voxels = 0;
  double seconds = 0.0;
  /// The three phases: forward topology, resampled values (inverse map), renormalisation.
  double seconds_topology = 0.0, seconds_values = 0.0, seconds_renormalize = 0.0;
};

/// Warps a level set through the stack by inverse resampling (docs/design.md §4): the target topology is the
/// forward image of the source's active voxels (each voxel's image box from J at its leaf), widened at the band's
/// edges by what the band's compression needs — never a dense scan; each target voxel takes phi(F^-1(y)) / |J^-T grad phi|; then
/// OpenVDB renormalises (options.renormalization) to a narrow band with the source's voxel size and width (with the
/// tracker, the band is grown back to that width where the map compressed it: band_restored_voxels).
/// Unless options.assume_valid, the stack must be certified valid for the source (certify_for): otherwise throws
/// InvalidDeformation before any work (docs/design.md §5). Throws ResourceLimit when the guard is exceeded,
/// Cancelled when progress returns false.
VdbWarpResult warp_level_set(const VdbSolid& source, const kernel::DeformationStack& stack,
                             const VdbWarpOptions& options = {});

struct LevelSetOptions {
  /// Voxel edge length, world units (> 0).
  double voxel_size = 1.0;
  /// Narrow-band half width, voxels (>= 2).
  double half_width_voxels = 3.0;
  /// Resource guard: refuse when the estimated number of narrow-band voxels exceeds this.
  std::size_t max_voxels = 200000000;
  /// implicit_to_level_set only: how the first-order distances become a distance field.
  Renormalization renormalization = Renormalization::Tracker;
  /// Progress and cancellation (ffd/kernel/progress.hpp): called from the calling thread only, with fractions
  /// that never decrease; returning false makes the conversion throw Cancelled.
  ProgressFn progress;
};

/// Level set of an implicit solid. Topology by octree descent over leaf-sized blocks (Lipschitz test, never a
/// dense box), values by first-order distance, then options.renormalization. Throws kernel::InvalidArgument on a bad
/// voxel size, ResourceLimit when the guard is exceeded, Cancelled when options.progress returns false.
std::unique_ptr<VdbSolid> implicit_to_level_set(const ImplicitFunction& f, const LevelSetOptions& options);

/// Level set of a closed triangle mesh (openvdb::tools::meshToLevelSet; orientation is not used). Throws
/// kernel::InvalidArgument on a bad voxel size or an empty mesh, ResourceLimit when the guard is exceeded, Cancelled
/// when options.progress returns false.
std::unique_ptr<VdbSolid> mesh_to_level_set(const TriangleMesh& mesh, const LevelSetOptions& options);

/// Estimated narrow-band voxel count of a surface of `area` (world units^2): 2 w area / h^2.
double estimate_band_voxels(double area, double voxel_size, double half_width_voxels);

/// The zero level as a closed triangle mesh (openvdb::tools::volumeToMesh, quads split along the shorter
/// diagonal), wound outward (OpenVDB's output is inward; it is flipped here). adaptivity in [0, 1].
TriangleMesh level_set_to_mesh(const VdbSolid& solid, double adaptivity = 0.0);

}  // namespace ffd::solids
