// Private to ffd_solids_mesh: a uniform grid over a mesh solid that answers most classification queries in O(1).
// Cells that no triangle touches (exact triangle/box overlap test, conservatively enlarged) are grouped into
// face-connected regions; a segment between two such cells' centres never crosses the surface, so each region
// is wholly inside or outside and one robust side query per region labels it. Each free cell also keeps a lower
// bound of the distance from any of its points to the surface (from the Chebyshev distance to the nearest
// surface cell), so a query in a free cell farther than the tolerance band is answered by the label alone;
// the rest go to the exact closest-point query.
#pragma once

#include "ffd/solids/core/triangle_mesh.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace ffd::solids::detail {

class MeshGrid {
 public:
  /// `side_of(p)` returns -1 inside, +1 outside (0 on the surface) for a point p (called once per region).
  /// `max_cells` bounds the grid size (memory: 2 bytes per cell).
  MeshGrid(const TriangleMesh& mesh, const std::function<signed char(const kernel::Vec3&)>& side_of,
           std::size_t max_cells);

  /// For a point: true and the side (-1 inside, +1 outside) when the point lies in a free cell whose distance
  /// bound is at least `band` (world units) — or outside the grid and farther than `band` from it; false when
  /// the exact query is needed. `distance_lower_bound` is set in both cases (0 when unknown).
  bool lookup(const kernel::Vec3& p, double band, signed char& side, double& distance_lower_bound) const;

  std::size_t cells() const { return label_.size(); }
  /// Fraction of cells that touch the surface (diagnostics).
  double surface_fraction() const;

 private:
  kernel::Vec3 lo_, inv_h_;
  double h_min_ = 0.0;
  int n_[3] = {1, 1, 1};
  // label_: 0 surface cell, 1 inside, 2 outside; ring_: Chebyshev distance (cells) to the nearest surface cell.
  std::vector<std::uint8_t> label_;
  std::vector<std::uint8_t> ring_;
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n_[1] + j) * n_[0] + i; }
};

}  // namespace ffd::solids::detail
