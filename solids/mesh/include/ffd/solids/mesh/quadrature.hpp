// Gauss rules for exact integration over triangles (docs/design.md §5), built on the 1-D rules of
// ffd/kernel/quadrature.hpp: triangle rules of a requested total degree: the
// centroid (degree 1), Strang–Fix's 3-point rule (degree 2), Radon's 7-point rule (degree 5), and the
// collapsed (Duffy) product rule otherwise: x = u, y = v (1 - u) maps the unit square onto the unit
// triangle with Jacobian (1 - u), so n-point Gauss–Jacobi (weight 1 - u) times n-point Gauss–Legendre is
// exact for every polynomial of total degree <= 2n - 1. All weights are positive.
#pragma once

#include "ffd/kernel/quadrature.hpp"

#include <array>
#include <vector>

namespace ffd::solids {

using kernel::gauss_jacobi_01;
using kernel::LineRule;

/// A rule on the unit triangle {(x, y): x, y >= 0, x + y <= 1}: points in (x, y), weights summing to 1,
/// so that ∫_T f dA ≈ area(T) * sum_i weights[i] f(points[i]) for any triangle T in the affine parametrisation
/// p = p0 + x (p1 - p0) + y (p2 - p0).
struct TriangleRule {
  int degree = 0;
  std::vector<std::array<double, 2>> points;
  std::vector<double> weights;
};

/// Largest total degree triangle_rule() provides (the second moments of a degree-(12,12,12) lattice need 178).
inline constexpr int kMaxTriangleRuleDegree = 200;

/// The rule of smallest size this library has that is exact for total degree `degree` (0..kMaxTriangleRuleDegree).
/// Computed once per degree on first use (thread-safe) and kept for the program's lifetime.
/// Throws std::invalid_argument for a degree outside the range.
const TriangleRule& triangle_rule(int degree);

}  // namespace ffd::solids
