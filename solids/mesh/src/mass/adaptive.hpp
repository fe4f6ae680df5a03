// Adaptive path of the mesh mass computation (ffd/solids/mesh/mass.hpp, docs/design.md §5): any stack, through
// DeformationStack's map and chain-rule Jacobian, triangles split along the first polynomial stage's box and
// subdivided until two rules agree. Private to solids/mesh/src/mass/.
#pragma once

#include "sums.hpp"

#include "ffd/kernel/progress.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"
#include "ffd/solids/mesh/mass.hpp"

namespace ffd::solids::detail::mass {

struct AdaptiveSums {
  Sums total;               ///< with the estimate sum |Q_p - Q_{p+2}| of the volume in adapt_error
  int max_rule_degree = 0;  ///< the finer rule's degree
};

/// The sums over every triangle. r: the reference point; image_diagonal: the diagonal of the box of the mapped
/// vertices (the scale of the comparisons). Call on the caller's thread: the triangles run on TBB workers, which
/// only read the stack and the mesh and count through `progress`. Throws Cancelled when the hook asks to cancel.
AdaptiveSums adaptive_sums(const TriangleMesh& mesh, const kernel::DeformationStack& stack, const Vec3& r,
                           double image_diagonal, const MassOptions& options, const MeshMassTuning& tuning,
                           kernel::ProgressReporter& progress);

}  // namespace ffd::solids::detail::mass
