// Mass properties of the TRUE deformed mesh solid F(Ω) by the divergence theorem over the ORIGINAL triangles
// (docs/design.md §5). With y = F(x(a,b)) on a triangle, n dA = y_a × y_b da db = cof(J) N da db, and
//   V = 1/3 ∮ ỹ·n dA,   ∫ ỹ dV = 1/4 ∮ ỹ (ỹ·n) dA,   ∫ ỹ ỹᵀ dV = 1/5 ∮ ỹ ỹᵀ (ỹ·n) dA,
// (ỹ = y − r about a reference point r near the deformed solid, to limit cancellation; div(ỹ_i ỹ) = 4 ỹ_i and
// div(ỹ_i ỹ_j ỹ) = 5 ỹ_i ỹ_j).
//
// Exact path — a stack of one polynomial stage (Stage::polynomial_piece(): a Bernstein lattice) or no stage:
// each triangle is split along the faces of the stage's box (planes in the source space); outside the box the
// map is the identity (integrands of degree 1, 2, 3); inside, F restricted to a triangle is a polynomial of
// total degree L = l+m+n (only the axes the triangle spans count), so the three integrands have degree 3L−2,
// 4L−2 and 5L−2 and a triangle rule of degree 5L−2 integrates all of them exactly. The rule's degree adapts to
// the triangle: the Taylor terms of order k of the integrands on a triangle of extent h (lattice-local units)
// are bounded by A_k h^k, with A_k from the difference nets of the lattice's control points (a majorant
// computed once per solid and stage), so the smallest degree p with sum_{k>p} A_k h^k <= 1e-16 A_0 is
// provably accurate to rounding; large triangles (CAD) get the full degree, small ones a few points.
// The control net on the part of the box the solid occupies is the stage's own net (PolynomialPiece::net)
// restricted to that sub-box by de Casteljau subdivision; a stage that does not hand over its net has it
// recovered from its forward map by interpolation at Chebyshev nodes (the interface promises a polynomial of that
// degree there). Either way it is checked against the map; the integrands are then evaluated from it in
// vectorised batches.
//
// Adaptive path — every other stack (several stages, non-polynomial stages): triangles are split along the
// first polynomial stage's box, then integrated with a fixed-degree rule through the stack's map and chain-rule
// Jacobian, and subdivided (1 → 4) until the change between levels is below the tolerance; the sum of the
// changes is reported as the error estimate.
#pragma once

#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/solid.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <cstddef>

namespace ffd::solids {

/// Knobs of the mesh mass computation beyond MassOptions (defaults are what `Solid::mass_properties` uses).
struct MeshMassTuning {
  /// Choose each triangle's rule degree from the derivative bounds (false: always the full exact degree, the
  /// naive reference of the benchmarks).
  bool adapt_degree = true;
  /// Rule degree of the adaptive path (per level of subdivision).
  int adaptive_rule_degree = 9;
  /// Maximum subdivision depth of the adaptive path (4^depth sub-triangles per triangle at most).
  int max_adaptive_depth = 10;
};

/// The result plus figures a caller may log.
struct MeshMassReport {
  MassProperties properties;
  bool exact = false;                  ///< the exact-degree path was used
  std::size_t triangles = 0;           ///< input triangles
  std::size_t pieces = 0;              ///< triangles after splitting along box faces (and subdivision)
  std::size_t quadrature_points = 0;   ///< integrand evaluations
  int max_rule_degree = 0;             ///< highest rule degree used
  int max_depth = 0;                   ///< deepest subdivision of the adaptive path
  Vec3 reference_point = Vec3::Zero(); ///< r of the file comment (world units, deformed space)
  /// Raw moments about reference_point (deformed space): m0 = V, m1 = ∫ ỹ dV, m2 = ∫ ỹ ỹᵀ dV.
  Moments moments_about_reference;
};

/// Mass properties of stack(Ω) for the solid bounded by `mesh` (closed, outward; several shells allowed).
/// The stack must be certified valid for the mesh (certify_for with HullCover{&mesh}: every stage's certificate,
/// and the solid inside the box of every global stage, across which the map tears): unless
/// options.assume_valid, that is checked first and InvalidDeformation thrown otherwise (docs/design.md §5).
/// Throws kernel::InvalidArgument for an empty mesh, a density that is not finite and positive, or a
/// relative tolerance that is not positive; Cancelled when options.progress returns false.
MeshMassReport mesh_mass_properties(const TriangleMesh& mesh, const kernel::DeformationStack& stack,
                                    const MassOptions& options, const MeshMassTuning& tuning = {});

}  // namespace ffd::solids
