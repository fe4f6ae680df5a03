// Exact path of the mesh mass computation (ffd/solids/mesh/mass.hpp, docs/design.md §5): no stage, or one
// polynomial stage whose local net reproduces it; triangles split along the stage's box faces, the identity outside,
// Gauss rules of the degree the derivative bounds ask for inside, evaluated in vectorised batches. Private to
// solids/mesh/src/mass/.
#pragma once

#include "local_polynomial.hpp"
#include "sums.hpp"

#include "ffd/kernel/progress.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <optional>
#include <vector>

namespace ffd::solids::detail::mass {

/// What the exact path needs of the stack, computed once per call.
struct ExactPlan {
  std::optional<LocalPolynomial> poly;  ///< empty: the identity everywhere (no stage, or the solid misses the box)
  std::vector<Vec3> stu;                ///< per vertex, the stage's box coordinates (filled when there is a stage)
};

/// The plan for `stack`, or nullopt when the adaptive path must be used (several stages, a stage that is not
/// polynomial, or a local net that does not reproduce the stage). r: the reference point (deformed space).
std::optional<ExactPlan> plan_exact(const TriangleMesh& mesh, const kernel::DeformationStack& stack, const Vec3& r);

/// The sums over every triangle. Call on the caller's thread: the triangles run on TBB workers, which only read
/// the plan and the mesh and count through `progress`. Throws kernel::InvalidArgument when the lattice degree needs
/// rules above kMaxTriangleRuleDegree, Cancelled when the progress hook asks to cancel.
Sums exact_sums(const TriangleMesh& mesh, const ExactPlan& plan, const Vec3& r, bool adapt_degree,
                kernel::ProgressReporter& progress);

}  // namespace ffd::solids::detail::mass
