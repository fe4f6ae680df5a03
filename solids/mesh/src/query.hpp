// Private to ffd_solids_mesh: the CGAL spatial index of a mesh solid (AABB tree with its KD-tree for distance
// queries, per-feature pseudo-normals, and a ray-parity fallback), behind a CGAL-free interface.
#pragma once

#include "ffd/solids/core/triangle_mesh.hpp"

#include <memory>
#include <mutex>

namespace ffd::solids::detail {

class MeshQuery {
 public:
  /// Builds the index (the mesh must outlive nothing: what is needed is copied).
  explicit MeshQuery(const TriangleMesh& mesh);
  ~MeshQuery();
  MeshQuery(const MeshQuery&) = delete;
  MeshQuery& operator=(const MeshQuery&) = delete;

  /// Distance from x to the surface, the closest surface point and the side (+1 outside, -1 inside, 0 on it).
  /// Const and thread-safe.
  void closest(const kernel::Vec3& x, double& distance, kernel::Vec3& closest, signed char& side) const;

  /// Builds the classification grid (grid.hpp) if not built yet; thread-safe. Worth it for large batches.
  void ensure_grid() const;
  /// O(1) answer from the classification grid: true and the side when x is farther than `band` from the surface
  /// for sure; false when closest() is needed (always false before ensure_grid()).
  bool fast_side(const kernel::Vec3& x, double band, signed char& side, double& distance_lower_bound) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  mutable std::once_flag grid_once_;
};

}  // namespace ffd::solids::detail
