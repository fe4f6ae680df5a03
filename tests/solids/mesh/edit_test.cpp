// Tests of the mesh volume functional (ffd/solids/mesh/edit.hpp) and the edits through it: the exact gradient against
// central differences of the exact volume (exact up to rounding: the volume is linear in each single control point
// coordinate), for a global lattice around the solid and a local one whose box the solid crosses; the approximate
// gradient of a lattice after a twist; preserve_volume to 1e-12 in one pass; drag with the volume kept.
#include "support/mesh_shapes.hpp"
#include "support/random_lattice.hpp"

#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"
#include "ffd/solids/mesh/edit.hpp"
#include "ffd/solids/mesh/mass.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

namespace {

using namespace ffd::kernel;
using ffd::solids::MeshVolume;
using ffd::solids::TriangleMesh;

DeformationStack one_stage(const BernsteinLattice& L) {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(L));
  return s;
}

// Central differences of the exact volume for every control point coordinate of stage `stage`.
std::vector<Vec3> fd_gradient(const MeshVolume& vol, const DeformationStack& stack, std::size_t stage, double h) {
  const auto& L = dynamic_cast<const BernsteinStage&>(stack.stage(stage)).lattice();
  std::vector<Vec3> g(L.num_control_points());
  for (int i = 0; i < L.num_control_points(); ++i)
    for (int a = 0; a < 3; ++a) {
      std::vector<Vec3> d(L.num_control_points(), Vec3::Zero());
      d[i][a] = h;
      g[i][a] = (vol.volume(apply_move(stack, stage, d, 1.0)) - vol.volume(apply_move(stack, stage, d, -1.0))) / (2 * h);
    }
  return g;
}

// Over the control points `which` (all when empty).
double max_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double& scale, std::vector<int> which = {}) {
  double m = 0.0;
  scale = 0.0;
  if (which.empty())
    for (std::size_t i = 0; i < a.size(); ++i) which.push_back(static_cast<int>(i));
  for (int i : which) {
    m = std::max(m, (a[i] - b[i]).cwiseAbs().maxCoeff());
    scale = std::max(scale, b[i].cwiseAbs().maxCoeff());
  }
  return m;
}

}  // namespace

TEST_CASE("volume gradient: exact against central differences, global lattice around a sphere", "[edit][gradient]") {
  ffd::test::Rng rng(5);
  const TriangleMesh mesh = ffd::solids::sphere_mesh(Vec3(0.1, -0.2, 0.3), 0.8, 2);
  const Frame frame = Frame::axis_aligned(Vec3(-1, -1.2, -0.7), Vec3(1.2, 0.9, 1.4));
  const DeformationStack stack = one_stage(ffd::test::random_global_lattice(rng, frame, {2, 3, 2}, 0.15));
  const MeshVolume vol(mesh);
  REQUIRE(ffd::solids::mesh_volume_gradient_is_exact(stack, 0));
  const auto g = ffd::solids::mesh_volume_gradient(mesh, stack, 0);
  double scale = 0.0;
  const double d = max_diff(g, fd_gradient(vol, stack, 0, 0.05), scale);
  CHECK(scale > 1e-3);
  INFO("relative difference " << d / scale);
  CHECK(d <= 1e-11 * scale);
}

TEST_CASE("volume gradient: exact when the solid crosses a local lattice's box", "[edit][gradient]") {
  ffd::test::Rng rng(6);
  const TriangleMesh mesh = ffd::solids::box_mesh(Vec3(0, 0, 0), Vec3(4, 2, 2), 3);
  const Frame frame = Frame::axis_aligned(Vec3(1.3, -0.5, 0.4), Vec3(3.1, 1.1, 2.7));  // cuts the box's faces
  const DeformationStack stack =
      one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.3, ffd::test::uniform_layers(1)));
  const MeshVolume vol(mesh);
  const auto g = ffd::solids::mesh_volume_gradient(mesh, stack, 0);
  // The free points only: moving a rest point tears the map at the box, where the solid crosses it.
  const FreePoints fp = free_control_points(dynamic_cast<const BernsteinStage&>(stack.stage(0)).lattice());
  double scale = 0.0;
  const double d = max_diff(g, fd_gradient(vol, stack, 0, 0.05), scale, fp.indices);
  CHECK(scale > 1e-3);
  INFO("relative difference " << d / scale);
  CHECK(d <= 1e-11 * scale);
}

TEST_CASE("volume gradient: a lattice after a twist, approximate but close", "[edit][gradient]") {
  ffd::test::Rng rng(8);
  const TriangleMesh mesh = ffd::solids::box_mesh(Vec3(-0.5, -0.5, 0), Vec3(0.5, 0.5, 3), 4);
  DeformationStack stack;
  stack.push_back(std::make_unique<TwistStage>(AxialFrame(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0)),
                                               TrimProfile(0.0, 3.0, ProfileKind::Smooth), 45.0));
  const Frame frame = Frame::axis_aligned(Vec3(-1, -1, -0.5), Vec3(1, 1, 3.5));
  stack.push_back(std::make_unique<BernsteinStage>(ffd::test::random_global_lattice(rng, frame, {2, 2, 2}, 0.1)));
  CHECK_FALSE(ffd::solids::mesh_volume_gradient_is_exact(stack, 1));
  const MeshVolume vol(mesh);
  const auto g = ffd::solids::mesh_volume_gradient(mesh, stack, 1);
  double scale = 0.0;
  const double d = max_diff(g, fd_gradient(vol, stack, 1, 1e-3), scale);
  CHECK(d <= 1e-6 * scale);
}

TEST_CASE("preserve_volume: a mesh through a local lattice back to its volume in one pass", "[edit][volume]") {
  ffd::test::Rng rng(9);
  const TriangleMesh mesh = ffd::solids::sphere_mesh(Vec3(0, 0, 0), 1.0, 2);
  const Frame frame = Frame::axis_aligned(Vec3(-0.2, -1.3, -1.3), Vec3(1.5, 1.3, 1.3));
  const DeformationStack stack =
      one_stage(ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.4, ffd::test::uniform_layers(1)));
  const MeshVolume vol(mesh);
  const double v0 = vol.volume(DeformationStack());
  const EditResult r = preserve_volume(stack, 0, vol);
  CHECK(std::abs(*r.volume_before - v0) > 1e-3 * v0);
  CHECK(std::abs(*r.volume_after - v0) <= 1e-12 * v0);
  CHECK(r.volume_steps <= 2);
  CHECK(r.path.verdict == Verdict::Valid);
  // A target volume instead of the undeformed one.
  const EditResult t = preserve_volume(stack, 0, vol, 1.05 * v0);
  CHECK(std::abs(*t.volume_after - 1.05 * v0) <= 1e-12 * v0);
}

TEST_CASE("drag with the mesh volume: the target hit, the volume kept", "[edit][volume]") {
  const TriangleMesh mesh = ffd::solids::box_mesh(Vec3(0, 0, 0), Vec3(4, 2, 2), 2);
  const Frame frame = Frame::axis_aligned(Vec3(-0.1, -0.1, -0.1), Vec3(4.1, 2.1, 2.1));
  const DeformationStack stack = one_stage(BernsteinLattice(frame, {3, 2, 2}));
  const MeshVolume vol(mesh);
  EditOptions o;
  o.rest_layers = 0;  // a global lattice around the part
  const std::vector<DragPair> pairs = {{Vec3(4, 1, 1), Vec3(4.6, 1.1, 1)}};
  const EditResult r = drag(stack, 0, pairs, &vol, o);
  CHECK(r.solvable);
  CHECK(r.residual_max <= 1e-12 * frame.diameter());
  CHECK(std::abs(*r.volume_after - 16.0) <= 1e-12 * 16.0);
  CHECK(r.path.verdict == Verdict::Valid);
}
