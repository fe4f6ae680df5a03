// Mass properties of a mesh solid through a blend stage (ffd/kernel/stages/blend/blend.hpp): the stage hands over
// the posed lattice's polynomial piece, so the exact path applies and agrees with the same lattice as a bernstein
// stage to rounding.
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/blend/blend.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

namespace {

using namespace ffd::kernel;

// The two paths run the same arithmetic on the same net but for the order of the certificate's work: rounding.
constexpr double kSameNet = 1e-14;

}  // namespace

TEST_CASE("blend mass: exact mass through a blend equals the mass through the posed bernstein lattice",
          "[solids][mesh][mass][blend]") {
  const Frame frame = Frame::axis_aligned(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const Degree d{3, 3, 3};
  const BernsteinLattice rest(frame, d);
  // Two shapes that move the interior control points only (local for every pose): a bulge in z and a shear in x.
  std::vector<BlendShape> shapes(2);
  for (BlendShape& s : shapes) s.displacements.assign(rest.num_control_points(), Vec3::Zero());
  for (int i = 1; i <= 2; ++i)
    for (int j = 1; j <= 2; ++j)
      for (int k = 1; k <= 2; ++k) {
        shapes[0].displacements[rest.index(i, j, k)] = Vec3(0, 0, 0.15 * (k == 2 ? 1 : 0.5));
        shapes[1].displacements[rest.index(i, j, k)] = Vec3(0.1 * (j - 1.5), 0.05 * i, 0);
      }
  const auto blend = std::make_unique<BlendStage>(rest, shapes, std::vector<double>{0.8, -0.6},
                                                  std::vector<WeightInterval>{{0, 1}, {-1, 1}});
  DeformationStack through_blend, through_lattice;
  through_blend.push_back(blend->clone());
  through_lattice.push_back(std::make_unique<BernsteinStage>(blend->posed().lattice()));

  const ffd::solids::TriangleMesh mesh = ffd::solids::sphere_mesh(Vec3(0.1, -0.05, 0.0), 0.7, 3);
  const ffd::solids::MassOptions options;
  const auto a = ffd::solids::mesh_mass_properties(mesh, through_blend, options);
  const auto b = ffd::solids::mesh_mass_properties(mesh, through_lattice, options);
  CHECK(a.exact);
  CHECK(b.exact);
  CHECK(std::abs(a.properties.volume - b.properties.volume) <= kSameNet * std::abs(b.properties.volume));
  CHECK((a.properties.centroid - b.properties.centroid).norm() <= kSameNet * std::max(1.0, b.properties.centroid.norm()));
  CHECK((a.properties.inertia - b.properties.inertia).norm() <= kSameNet * b.properties.inertia.norm());
  // And the blend moved the solid: the mass differs from the undeformed sphere's.
  DeformationStack none;
  const auto c = ffd::solids::mesh_mass_properties(mesh, none, options);
  CHECK(std::abs(a.properties.volume - c.properties.volume) > 1e-6 * c.properties.volume);
}
