// Private to ffd_solids_mesh: the CGAL spatial index of a mesh solid (AABB tree with its KD-tree for distance
// queries, per-feature pseudo-normals, and a ray-parity fallback), behind a CGAL-free interface.
#pragma once

#include "ffd/solids/triangle_mesh.hpp"

#include <memory>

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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffd::solids::detail
