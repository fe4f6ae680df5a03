// The volume gradient with respect to a lattice's control points (ffd/solids/mesh/edit.hpp, docs/editing.md).
#include "clip.hpp"

#include "ffd/solids/mesh/edit.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "ffd/solids/mesh/quadrature.hpp"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace ffd::solids {
namespace {

using kernel::BernsteinLattice;
using kernel::DeformationStack;
using kernel::Mat3;
using kernel::Vec3;

const BernsteinLattice& lattice_of(const DeformationStack& stack, std::size_t stage) {
  if (stage >= stack.size()) throw kernel::InvalidArgument("mesh_volume_gradient: stage " + std::to_string(stage) + " does not exist");
  const auto* bs = dynamic_cast<const kernel::BernsteinStage*>(&stack.stage(stage));
  if (!bs) throw kernel::InvalidArgument("mesh_volume_gradient: stage " + std::to_string(stage) + " is not a bernstein lattice");
  return bs->lattice();
}

struct GradientContext {
  const TriangleMesh* mesh;
  const DeformationStack* stack;
  std::size_t stage;
  const BernsteinLattice* lattice;
  const TriangleRule* rule;
  bool clip;  // the stage is first: triangles are affine in its stu and are clipped to its box
};

// Adds to g the contribution of one point: weight * det DG(F) * B_i(stu) * (D sa) × (D sb), with D = dF/dstu and
// sa, sb the stu images of the parametric edges.
void add_point(const GradientContext& ctx, const Vec3& stu, const Vec3& sa, const Vec3& sb, double weight,
               std::vector<Vec3>& g) {
  const BernsteinLattice& L = *ctx.lattice;
  const kernel::Degree& d = L.degree();
  Vec3 y;
  Mat3 D;
  L.map_and_local_derivatives(stu, y, D);
  // n dA of the surface after this stage; the later stages G weigh the motion of that surface by det DG.
  const Vec3 n = (D * sa).cross(D * sb);
  double h = 1.0;
  if (ctx.stage + 1 < ctx.stack->size()) {
    Mat3 J = Mat3::Identity();
    for (std::size_t s = ctx.stage + 1; s < ctx.stack->size(); ++s) {
      Vec3 ys;
      Mat3 Js;
      ctx.stack->stage(s).map_and_jacobian(y, ys, Js);
      J = Js * J;
      y = ys;
    }
    h = J.determinant();
  }
  double bs[kernel::kMaxDegree + 1], bt[kernel::kMaxDegree + 1], bu[kernel::kMaxDegree + 1];
  kernel::bernstein_basis(d[0], stu.x(), bs);
  kernel::bernstein_basis(d[1], stu.y(), bt);
  kernel::bernstein_basis(d[2], stu.z(), bu);
  const Vec3 wn = (weight * h) * n;
  int idx = 0;
  for (int i = 0; i <= d[0]; ++i)
    for (int j = 0; j <= d[1]; ++j) {
      const double bij = bs[i] * bt[j];
      for (int k = 0; k <= d[2]; ++k) g[idx++] += (bij * bu[k]) * wn;
    }
}

// One triangle (or piece) given by its stu corners, affine in stu.
void integrate_stu_triangle(const GradientContext& ctx, const Vec3& s0, const Vec3& s1, const Vec3& s2,
                            std::vector<Vec3>& g) {
  const Vec3 sa = s1 - s0, sb = s2 - s0;
  if (sa.cross(sb).squaredNorm() == 0.0) return;
  const TriangleRule& rule = *ctx.rule;
  for (std::size_t q = 0; q < rule.weights.size(); ++q)
    add_point(ctx, s0 + rule.points[q][0] * sa + rule.points[q][1] * sb, sa, sb, 0.5 * rule.weights[q], g);
}

void integrate_triangle(const GradientContext& ctx, std::size_t t, std::vector<Vec3>& g,
                        std::vector<detail::mass::Poly>& outside) {
  const auto& tri = ctx.mesh->triangles[t];
  const Vec3 x[3] = {ctx.mesh->vertices[tri[0]], ctx.mesh->vertices[tri[1]], ctx.mesh->vertices[tri[2]]};
  const kernel::Frame& frame = ctx.lattice->frame();
  if (ctx.clip) {
    const Vec3 st[3] = {frame.to_local(x[0]), frame.to_local(x[1]), frame.to_local(x[2])};
    for (int a = 0; a < 3; ++a)
      if ((st[0][a] <= 0 && st[1][a] <= 0 && st[2][a] <= 0) || (st[0][a] >= 1 && st[1][a] >= 1 && st[2][a] >= 1)) return;
    detail::mass::Poly inside;
    outside.clear();
    detail::mass::clip_to_unit_box(st, inside, outside);
    for (int f = 1; f + 1 < inside.n; ++f) integrate_stu_triangle(ctx, inside.v[0], inside.v[f], inside.v[f + 1], g);
    return;
  }
  // Later stage: the earlier stages bend the triangle; points outside the box contribute nothing.
  const TriangleRule& rule = *ctx.rule;
  const Vec3 e1 = x[1] - x[0], e2 = x[2] - x[0];
  for (std::size_t q = 0; q < rule.weights.size(); ++q) {
    Vec3 z = x[0] + rule.points[q][0] * e1 + rule.points[q][1] * e2;
    Mat3 JE = Mat3::Identity();
    for (std::size_t s = 0; s < ctx.stage; ++s) {
      Vec3 zs;
      Mat3 Js;
      ctx.stack->stage(s).map_and_jacobian(z, zs, Js);
      JE = Js * JE;
      z = zs;
    }
    const Vec3 stu = frame.to_local(z);
    if (!kernel::in_unit_cube(stu)) continue;
    const Mat3& Mi = frame.inverse_axes();
    add_point(ctx, stu, Mi * (JE * e1), Mi * (JE * e2), 0.5 * rule.weights[q], g);
  }
}

}  // namespace

bool mesh_volume_gradient_is_exact(const DeformationStack& stack, std::size_t stage) {
  if (stage != 0) return false;
  for (std::size_t s = stage + 1; s < stack.size(); ++s)
    if (stack.stage(s).type() != "twist") return false;
  return true;
}

std::vector<Vec3> mesh_volume_gradient(const TriangleMesh& mesh, const DeformationStack& stack, std::size_t stage) {
  const BernsteinLattice& L = lattice_of(stack, stage);
  const kernel::Degree& d = L.degree();
  const bool exact = mesh_volume_gradient_is_exact(stack, stage);
  const int degree = std::min(kMaxTriangleRuleDegree, 3 * (d[0] + d[1] + d[2]) - 2 + (exact ? 0 : 8));
  GradientContext ctx{&mesh, &stack, stage, &L, &triangle_rule(degree), stage == 0};
  const std::size_t ncp = static_cast<std::size_t>(L.num_control_points());
  const std::size_t nt = mesh.triangles.size();
  // Fixed chunks, summed in order: the same bits on any number of threads.
  const std::size_t chunks = std::max<std::size_t>(1, std::min<std::size_t>(256, nt / 64));
  std::vector<std::vector<Vec3>> partial(chunks, std::vector<Vec3>(ncp, Vec3::Zero()));
  // Runs on TBB workers: each chunk reads the mesh and the stack (const, thread-safe) and writes its own sums.
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    std::vector<detail::mass::Poly> outside;
    outside.reserve(8);
    const std::size_t begin = nt * c / chunks, end = nt * (c + 1) / chunks;
    for (std::size_t t = begin; t < end; ++t) integrate_triangle(ctx, t, partial[c], outside);
  });
  std::vector<Vec3> g(ncp, Vec3::Zero());
  for (const auto& p : partial)
    for (std::size_t i = 0; i < ncp; ++i) g[i] += p[i];
  return g;
}

double MeshVolume::volume(const DeformationStack& stack) const {
  MassOptions o;
  o.assume_valid = true;
  return mesh_mass_properties(mesh_, stack, o).properties.volume;
}

std::vector<Vec3> MeshVolume::gradient(const DeformationStack& stack, std::size_t stage) const {
  return mesh_volume_gradient(mesh_, stack, stage);
}

}  // namespace ffd::solids
