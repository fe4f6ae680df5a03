// Clipping a triangle, in the local coordinates stu of a box, into the part inside [0,1]^3 and convex parts outside
// (the exact path splits triangles along a polynomial stage's box faces, docs/design.md §5). Private to
// solids/mesh/src/mass/; pure functions, safe on TBB workers.
#pragma once

#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/types.hpp"

#include <array>
#include <vector>

namespace ffd::solids::detail::mass {

using kernel::Vec3;

/// A convex polygon in stu.
struct Poly {
  int n = 0;
  std::array<Vec3, 12> v;  // a triangle clipped by 6 planes has at most 9 vertices
  void push(const Vec3& p) { v[n++] = p; }
};

/// Inside part (convex) and up to six outside parts (convex), all in stu, same winding as the triangle.
void clip_to_unit_box(const Vec3 (&tri)[3], Poly& inside, std::vector<Poly>& outside);

/// Most planes split_by_planes takes (each cut adds at most one vertex to a convex piece).
constexpr std::size_t kMaxSplitPlanes = 9;
/// The triangle (any coordinates, here world) cut along up to kMaxSplitPlanes planes into convex pieces, each on
/// one side of every plane, same winding as the triangle (the adaptive path splits along the first stage's kink
/// planes, as the exact path along a box). `pieces` is replaced.
void split_by_planes(const Vec3 (&tri)[3], const std::vector<kernel::Plane>& planes, std::vector<Poly>& pieces);

}  // namespace ffd::solids::detail::mass
