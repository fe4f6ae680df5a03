// A mesh solid (docs/design.md §4): a closed, oriented, 2-manifold triangle mesh bounding a volume (several shells
// allowed, cavities wound inward), behind the Solid concept.
//
// - classify: CGAL AABB tree over the triangles (built once on first use, then queried concurrently); the
//   closest point gives the distance (for the boundary band) and, with the angle-weighted pseudo-normal of the
//   closest feature (Bærentzen & Aanæs 2005), the side; a ray-parity test (CGAL::Side_of_triangle_mesh) decides
//   when the pseudo-normal test is too close to call.
// - classify_deformed: inverse map through the stack, then the source test, with the band measured in the
//   deformed space to first order: d_deformed = d_source / |J^-T g|, g the unit direction from the closest point.
// - mass_properties: the divergence theorem over the original triangles (mass.hpp).
#pragma once

#include "ffd/solids/mesh/mass.hpp"
#include "ffd/solids/core/solid.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <memory>
#include <mutex>

namespace ffd::solids {

namespace detail {
class MeshQuery;
}

class MeshSolid final : public Solid {
 public:
  /// Takes a mesh as repair_polygon_soup() returns it. Throws kernel::InvalidArgument when it is empty, has an
  /// index out of range, a non-finite vertex, or is not closed and 2-manifold (combinatorial check; geometry —
  /// self-intersections, orientation — is the caller's to guarantee, e.g. by repair_polygon_soup()).
  /// `shells` is informative (connected components; 0 = count them).
  explicit MeshSolid(TriangleMesh mesh, std::size_t shells = 0);
  ~MeshSolid() override;
  MeshSolid(const MeshSolid&) = delete;
  MeshSolid& operator=(const MeshSolid&) = delete;

  const TriangleMesh& mesh() const { return mesh_; }
  std::size_t shells() const { return shells_; }
  /// Signed volume of the undeformed mesh, world units^3.
  double volume() const { return volume_; }

  std::string_view kind() const override { return "mesh"; }
  Box3 bounds() const override { return bounds_; }
  void classify(const double* xyz, std::size_t n, double tolerance_world, PointClass* out) const override;
  void classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n, double tolerance_world,
                         PointClass* out) const override;
  MassProperties mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const override;
  /// The vertices (the surface is their piecewise-linear hull, so a box containing them contains the solid).
  std::vector<Vec3> hull_samples() const override { return mesh_.vertices; }
  /// The triangles themselves.
  HullCover hull_cover() const override { return HullCover{&mesh_, {}, 0.0}; }

  /// Distance from each of n source points (row-major n×3) to the surface, the closest surface point (n×3, may be
  /// null) and the side (+1 outside, -1 inside, 0 on the surface). Parallel.
  void closest_points(const double* xyz, std::size_t n, double* distance, double* closest_xyz, signed char* side) const;

 private:
  const detail::MeshQuery& query() const;

  TriangleMesh mesh_;
  Box3 bounds_;
  std::size_t shells_ = 0;
  double volume_ = 0.0;
  mutable std::once_flag query_once_;
  mutable std::unique_ptr<detail::MeshQuery> query_;
};

}  // namespace ffd::solids
