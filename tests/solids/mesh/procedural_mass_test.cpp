// Mass properties of mesh solids through the procedural stages (twist, taper, bend, stretch): the adaptive path
// (split along the first stage's trim planes, subdivided until two rules agree) against the closed forms of the
// deformed solids, to 1e-10 relative. Each solid and stage frame is turned by one rigid motion, so no axis is
// special. The bend is certified through certify_for (its certificate needs the solid's box).
#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bend/bend.hpp"
#include "ffd/kernel/stages/stretch/stretch.hpp"
#include "ffd/kernel/stages/taper/taper.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::DeformationStack;
using ffd::kernel::Mat3;
using ffd::kernel::ProfileKind;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;
using ffd::solids::MassOptions;
using ffd::solids::MassProperties;
using ffd::solids::mesh_mass_properties;
using ffd::solids::TriangleMesh;

constexpr double kPi = 3.14159265358979323846;
// The bound for every closed form below.
constexpr double kClosedForm = 1e-10;

// The rigid motion applied to every solid and stage frame of this file.
struct Motion {
  Mat3 R;
  Vec3 t;
  Motion() : R(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix()), t(0.3, -1.2, 2.0) {}
  Vec3 point(const Vec3& x) const { return R * x + t; }
  Vec3 dir(const Vec3& v) const { return R * v; }
};

TriangleMesh moved(TriangleMesh m, const Motion& g) {
  for (Vec3& v : m.vertices) v = g.point(v);
  return m;
}

// A regular n-gon prism of circumradius r about the z axis, z in [z0, z1], its side split into `layers` bands.
TriangleMesh prism(int n, double r, double z0, double z1, int layers) {
  TriangleMesh m;
  for (int l = 0; l <= layers; ++l) {
    const double z = z0 + (z1 - z0) * l / layers;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * k / n;
      m.vertices.push_back(Vec3(r * std::cos(a), r * std::sin(a), z));
    }
  }
  const auto at = [n](int l, int k) { return static_cast<std::uint32_t>(l * n + (k % n)); };
  for (int l = 0; l < layers; ++l)
    for (int k = 0; k < n; ++k) {
      m.triangles.push_back({at(l, k), at(l, k + 1), at(l + 1, k + 1)});
      m.triangles.push_back({at(l, k), at(l + 1, k + 1), at(l + 1, k)});
    }
  const auto c0 = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3(0, 0, z0));
  const auto c1 = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3(0, 0, z1));
  for (int k = 0; k < n; ++k) {
    m.triangles.push_back({c0, at(0, k + 1), at(0, k)});
    m.triangles.push_back({c1, at(layers, k), at(layers, k + 1)});
  }
  return m;
}

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }
double rel(const Vec3& got, const Vec3& want, double scale) { return (got - want).norm() / scale; }
double rel(const Mat3& got, const Mat3& want) { return (got - want).norm() / want.norm(); }

MassProperties mass(const TriangleMesh& mesh, const DeformationStack& stack) {
  MassOptions o;
  o.relative_tolerance = 1e-12;
  const ffd::solids::MeshMassReport rep = mesh_mass_properties(mesh, stack, o);
  if (std::getenv("FFD_PROCEDURAL_REPORT"))
    std::printf("volume %.17g estimate %.3g pieces %zu points %zu depth %d\n", rep.properties.volume,
                rep.properties.error_estimate, rep.pieces, rep.quadrature_points, rep.max_depth);
  return rep.properties;
}

ffd::solids::HullCover cover_of(const TriangleMesh& mesh) {
  ffd::solids::HullCover c;
  c.mesh = &mesh;
  return c;
}

template <class StageT, class... Args>
DeformationStack one(Args&&... args) {
  DeformationStack s;
  s.push_back(std::make_unique<StageT>(std::forward<Args>(args)...));
  return s;
}

}  // namespace

TEST_CASE("procedural mass: a twist of a prism about its axis keeps volume, centroid and inertia",
          "[solids][mesh_mass][procedural]") {
  const Motion g;
  // A regular 12-gon: its cross-sections' second moments are isotropic, so turning them keeps the inertia too.
  const TriangleMesh part = moved(prism(12, 1.0, 0.0, 4.0, 4), g);
  const MassProperties before = mass(part, DeformationStack{});
  for (ProfileKind kind : {ProfileKind::Linear, ProfileKind::Smooth}) {
    for (double angle : {90.0, -250.0}) {
      INFO("profile " << (kind == ProfileKind::Linear ? "linear" : "smooth") << " angle " << angle);
      const auto stack = one<ffd::kernel::TwistStage>(AxialFrame(g.point(Vec3(0, 0, 0)), g.dir(Vec3(0, 0, 1)),
                                                                g.dir(Vec3(1, 0.3, 0))),
                                                     TrimProfile(1.0, 3.0, kind), angle);
      const MassProperties after = mass(part, stack);
      CHECK(rel(after.volume, before.volume) <= kClosedForm);
      CHECK(rel(after.centroid, before.centroid, 4.0) <= kClosedForm);
      CHECK(rel(after.inertia, before.inertia) <= kClosedForm);
    }
  }
}

TEST_CASE("procedural mass: a linear taper of a box has volume A (integral of s(z)^2)", "[solids][mesh_mass][procedural]") {
  const Motion g;
  // Cross-section [-1, 1] x [-0.5, 0.5] (A = 2) about the axis, z in [0, 4]; slab [1, 3], end scale S.
  const TriangleMesh part = moved(ffd::solids::box_mesh({-1.0, -0.5, 0.0}, {1.0, 0.5, 4.0}, 2), g);
  const double A = 2.0, a = 1.0, b = 3.0, z0 = 0.0, z1 = 4.0;
  for (double S : {1.5, 0.4}) {
    INFO("scale " << S);
    const AxialFrame frame(g.point(Vec3(0, 0, 0)), g.dir(Vec3(0, 0, 1)), g.dir(Vec3(1, 0, 0)));
    // s = 1 + (S - 1) t on the slab: the integral of s^2 is (b - a)(1 + S + S^2)/3, of s (b - a)(1 + S)/2.
    const double both = A * ((a - z0) + (b - a) * (1 + S + S * S) / 3 + S * S * (z1 - b));
    const double toward = A * ((a - z0) + (b - a) * (1 + S) / 2 + S * (z1 - b));
    const auto s_both = one<ffd::kernel::TaperStage>(frame, TrimProfile(a, b, ProfileKind::Linear), S);
    const auto s_toward = one<ffd::kernel::TaperStage>(frame, TrimProfile(a, b, ProfileKind::Linear), S,
                                                      ffd::kernel::TaperDirections::Toward);
    CHECK(rel(mass(part, s_both).volume, both) <= kClosedForm);
    CHECK(rel(mass(part, s_toward).volume, toward) <= kClosedForm);
  }
}

TEST_CASE("procedural mass: a bend of a box symmetric about its neutral plane keeps its volume",
          "[solids][mesh_mass][procedural]") {
  const Motion g;
  // d in [-0.3, 0.3] (toward), e in [-0.5, 0.5], z in [0, 5]; det J = 1 - kappa d integrates to the volume.
  const TriangleMesh part = moved(ffd::solids::box_mesh({-0.3, -0.5, 0.0}, {0.3, 0.5, 5.0}, 2), g);
  const AxialFrame frame(g.point(Vec3(0, 0, 0)), g.dir(Vec3(0, 0, 1)), g.dir(Vec3(1, 0, 0)));
  for (ProfileKind kind : {ProfileKind::Linear, ProfileKind::Smooth}) {
    for (double angle : {90.0, 170.0, -120.0}) {
      INFO("profile " << (kind == ProfileKind::Linear ? "linear" : "smooth") << " angle " << angle);
      const auto stack = one<ffd::kernel::BendStage>(frame, TrimProfile(1.0, 4.0, kind), angle);
      // Alone the bend is undecided; with the part it is valid (the part lies well inside the radius).
      CHECK(stack.certify().verdict != ffd::kernel::Verdict::Valid);
      const ffd::solids::SolidValidity v = ffd::solids::certify_for(stack, cover_of(part));
      INFO(v.message(stack));
      REQUIRE(v.valid());
      CHECK(rel(mass(part, stack).volume, 0.6 * 1.0 * 5.0) <= kClosedForm);
    }
  }
  // The same bend on a part that reaches past the centre of curvature is refused (a fold), not measured.
  const TriangleMesh thick = moved(ffd::solids::box_mesh({-0.3, -0.5, 0.0}, {2.5, 0.5, 5.0}, 2), g);
  const auto stack = one<ffd::kernel::BendStage>(frame, TrimProfile(1.0, 4.0, ProfileKind::Linear), 90.0);
  const ffd::solids::SolidValidity v = ffd::solids::certify_for(stack, cover_of(thick));
  CHECK(v.verdict == ffd::kernel::Verdict::Fold);
  CHECK_THROWS_AS(mass(thick, stack), ffd::solids::InvalidDeformation);
}

TEST_CASE("procedural mass: stretches have the closed-form volume, preserve_volume keeps it",
          "[solids][mesh_mass][procedural]") {
  const Motion g;
  const TriangleMesh part = moved(prism(10, 0.8, -1.0, 3.0, 3), g);
  const double V = mass(part, DeformationStack{}).volume;
  const AxialFrame frame(g.point(Vec3(0, 0, 0)), g.dir(Vec3(0, 0, 1)), g.dir(Vec3(0, 1, 0)));
  // The slab [0, 2] of the part's [-1, 3] becomes factor * 2 long: V (4 + 2 (factor - 1)) / 4.
  for (double factor : {2.0, 0.6}) {
    INFO("factor " << factor);
    for (ProfileKind kind : {ProfileKind::Linear, ProfileKind::Smooth}) {
      const auto plain = one<ffd::kernel::StretchStage>(frame, TrimProfile(0.0, 2.0, kind), factor);
      CHECK(rel(mass(part, plain).volume, V * (4.0 + 2.0 * (factor - 1.0)) / 4.0) <= kClosedForm);
    }
    const auto keep = one<ffd::kernel::StretchStage>(frame, TrimProfile(0.0, 2.0, ProfileKind::Smooth), factor, true);
    CHECK(rel(mass(part, keep).volume, V) <= kClosedForm);
  }
}
