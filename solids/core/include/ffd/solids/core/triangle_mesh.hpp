// A plain indexed triangle mesh: the CGAL-free exchange type between modules (CGAL's Surface_mesh stays
// inside the mesh library's translation units). Vertices in world units; triangles index vertices,
// counter-clockwise seen from outside (outward orientation).
#pragma once

#include "ffd/kernel/types.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace ffd::solids {

struct TriangleMesh {
  std::vector<kernel::Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

/// Signed volume enclosed by a closed triangle mesh (divergence theorem: signed tetrahedra about a vertex of the
/// mesh, to limit cancellation), world units^3; positive when outward.
double signed_volume(const TriangleMesh& mesh);

}  // namespace ffd::solids
