// The volume of a deformed mesh solid as a function of one lattice stage's control points: the functional the
// kernel's edits need (ffd/kernel/stages/bernstein/edit.hpp: drag with --preserve-volume, preserve_volume).
//
// With z = F(E(x)) (E the stages before the lattice F = sum_i B_i P_i, G those after) the volume is the integral of
// det DG over F(E(Ω)); moving P_i moves that solid's boundary by B_i, so by the divergence theorem over the ORIGINAL
// triangles x(a, b)
//   dV/dP_i = ∮ det DG(z) B_i(E(x)) (z_a × z_b) da db,   z_a = DF DE x_a,
// (docs/editing.md). When F is the first stage and the stages after it keep volume (det DG = 1, or none), the
// integrand is a polynomial of total degree 3(l+m+n) - 2 on each piece of a triangle clipped to the lattice box, and
// a Gauss rule of that degree makes the gradient exact; otherwise the rule is that degree plus 8, unclipped, and
// the gradient is approximate (the edits then take Newton steps on the exact or adaptive volume).
#pragma once

#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <vector>

namespace ffd::solids {

/// dV/dP for every control point of stage `stage` (a BernsteinStage; else kernel::InvalidArgument), in the control
/// point order. Parallel over triangles (TBB); the workers only read the mesh and the stack. Deterministic: the
/// partial sums are added in a fixed order.
std::vector<kernel::Vec3> mesh_volume_gradient(const TriangleMesh& mesh, const kernel::DeformationStack& stack,
                                               std::size_t stage);

/// True when mesh_volume_gradient is exact for this stack and stage: the stage is the first and every later stage
/// is a twist (det J = 1), or there is none.
bool mesh_volume_gradient_is_exact(const kernel::DeformationStack& stack, std::size_t stage);

/// The volume functional of a closed mesh: mesh_mass_properties (exact path where it applies, without the validity
/// check: an edit's intermediate stacks are certified by the edit itself) and mesh_volume_gradient. Keeps a
/// reference to `mesh`, which must outlive it.
class MeshVolume final : public kernel::VolumeFunctional {
 public:
  explicit MeshVolume(const TriangleMesh& mesh) : mesh_(mesh) {}
  double volume(const kernel::DeformationStack& stack) const override;
  std::vector<kernel::Vec3> gradient(const kernel::DeformationStack& stack, std::size_t stage) const override;

 private:
  const TriangleMesh& mesh_;
};

}  // namespace ffd::solids
