// Sample closed triangle meshes with known volumes and moments, shared by tests, benchmarks and examples
// (Manifold's "shared library of sample shapes"). All are outward oriented, closed and 2-manifold. Test support:
// never linked into the program.
#pragma once

#include "ffd/solids/core/triangle_mesh.hpp"

#include <array>

namespace ffd::solids {

/// Axis-aligned box [lo, hi] with each face split into n×n squares of 2 triangles (12 n^2 triangles).
/// Throws kernel::InvalidArgument when n < 1 or the box is empty.
TriangleMesh box_mesh(const kernel::Vec3& lo, const kernel::Vec3& hi, int n = 1);
/// The same with n[a] squares along axis a (each face n[u] x n[v] squares).
TriangleMesh box_mesh(const kernel::Vec3& lo, const kernel::Vec3& hi, const std::array<int, 3>& n);

/// Sphere by subdividing an icosahedron `levels` times (20 * 4^levels triangles), vertices on the sphere.
TriangleMesh sphere_mesh(const kernel::Vec3& center, double radius, int levels);

/// Torus around the z axis through `center`: major radius R, minor radius r, nu × nv quads (2 nu nv triangles).
TriangleMesh torus_mesh(const kernel::Vec3& center, double major_radius, double minor_radius, int nu, int nv);

/// Concatenation (several shells in one mesh); `flip_second` reverses the second mesh (a cavity).
TriangleMesh merge_meshes(const TriangleMesh& a, const TriangleMesh& b, bool flip_second = false);

/// Naive reference point-in-solid test: Möller–Trumbore ray parity along a fixed generic direction against every
/// triangle (O(triangles) per point). True inside.
bool inside_by_ray_parity(const TriangleMesh& mesh, const kernel::Vec3& p);

}  // namespace ffd::solids
