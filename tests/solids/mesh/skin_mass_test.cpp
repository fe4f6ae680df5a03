// Volumes of the seed's elbow under the skin stage (kernel/stages/skin): a bar along x of unit cross-section (a
// box, and a regular 16-gon prism) from x = -3 to 3, two bones about the origin, the weight blended over the band
// |x| <= h. The adaptive mass path (split along the skin's band planes) against the closed forms, to 1e-10:
//
//   LBS bend by θ (bone 1 turned about z): the band loses (1 - cos θ)/6 of its volume A·2h;
//   LBS twist by θ (bone 1 turned about x): the band loses (1 - cos θ)/3;
//   DQS keeps the signed volume: det J = 1 - φ'(w) y/(2h) (bend; odd in y) or 1 (twist).
//
// Derivation (docs/stack-format.md "skin"): with u = w = (x + h)/(2h), the LBS Jacobian's determinant averaged over a
// cross-section symmetric about the x axis is 1 - 2(1 - cos θ) u(1 - u) + (1 - cos θ)(2u - 1)²/2 for the bend (the
// terms odd in y drop) and 1 - 2(1 - cos θ) u(1 - u) for the twist; over u in [0, 1] these average 1 - (1 - cos θ)/6
// and 1 - (1 - cos θ)/3. The tails are rigid. So the loss is relative to the band's volume, whatever h and A.
//
// The lattice weight field: a field that reproduces the linear axis weights (degree 1 or 3 along the axis over the
// band) gives the axis skin's volumes to 1e-12, split at the weight box's six face planes; and a field whose boundary
// is one bone's, certified valid, gives the volume of a box inside it equal to the Gauss–Legendre integral of its
// polynomial det J (exact at 5 points per direction for degree (2, 2, 2) weights: det J has degree 8).
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/skin/skin.hpp"
#include "ffd/kernel/stages/skin/skin_lattice.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/mass.hpp"
#include "support/mesh_shapes.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::Bone;
using ffd::kernel::DeformationStack;
using ffd::kernel::ProfileKind;
using ffd::kernel::SkinMethod;
using ffd::kernel::SkinStage;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;
using ffd::solids::TriangleMesh;

constexpr double kPi = 3.14159265358979323846;
// The bound for every closed form below.
constexpr double kClosedForm = 1e-10;
constexpr double kHalfLength = 3.0;

DeformationStack elbow(SkinMethod method, double degrees, const Vec3& axis, double h) {
  Bone b0, b1;
  b1.rotation_degrees = degrees;
  b1.axis = axis;
  DeformationStack s;
  s.push_back(std::make_unique<SkinStage>(method, std::array<Bone, 2>{b0, b1},
                                          AxialFrame(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()),
                                          TrimProfile(-h, h, ProfileKind::Linear), "elbow"));
  return s;
}

// A regular n-gon prism of circumradius r about the x axis, x in [x0, x1].
TriangleMesh prism_x(int n, double r, double x0, double x1) {
  TriangleMesh m;
  for (int l = 0; l <= 1; ++l)
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * k / n;
      m.vertices.push_back(Vec3(l ? x1 : x0, r * std::cos(a), r * std::sin(a)));
    }
  const auto at = [n](int l, int k) { return static_cast<std::uint32_t>(l * n + (k % n)); };
  for (int k = 0; k < n; ++k) {
    m.triangles.push_back({at(0, k), at(0, k + 1), at(1, k + 1)});
    m.triangles.push_back({at(0, k), at(1, k + 1), at(1, k)});
  }
  const auto c0 = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3(x0, 0, 0));
  const auto c1 = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(Vec3(x1, 0, 0));
  for (int k = 0; k < n; ++k) {
    m.triangles.push_back({c0, at(0, k + 1), at(0, k)});
    m.triangles.push_back({c1, at(1, k), at(1, k + 1)});
  }
  return m;
}

double volume(const TriangleMesh& mesh, const DeformationStack& stack, bool assume_valid) {
  ffd::solids::MassOptions o;
  o.relative_tolerance = 1e-12;
  o.assume_valid = assume_valid;
  const ffd::solids::MeshMassReport rep = ffd::solids::mesh_mass_properties(mesh, stack, o);
  if (std::getenv("FFD_SKIN_REPORT"))
    std::printf("volume %.17g estimate %.3g pieces %zu depth %d\n", rep.properties.volume, rep.properties.error_estimate,
                rep.pieces, rep.max_depth);
  return rep.properties.volume;
}

ffd::kernel::Verdict verdict(const TriangleMesh& mesh, const DeformationStack& stack) {
  ffd::solids::HullCover cover;
  cover.mesh = &mesh;
  const ffd::solids::SolidValidity v = ffd::solids::certify_for(stack, cover);
  if (std::getenv("FFD_SKIN_REPORT")) std::printf("verdict %s: %s\n", std::string(to_string(v.verdict)).c_str(),
                                                  v.message(stack).c_str());
  return v.verdict;
}

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace

TEST_CASE("skin mass: the elbow's LBS volume loss is (1 - cos θ)/6 of the band (bend), (1 - cos θ)/3 (twist)",
          "[solids][mesh_mass][skin]") {
  const double h = 1.0;
  const TriangleMesh box = ffd::solids::box_mesh({-kHalfLength, -0.5, -0.5}, {kHalfLength, 0.5, 0.5}, 2);
  const TriangleMesh cyl = prism_x(16, 0.5, -kHalfLength, kHalfLength);
  const double A_cyl = 8.0 * 0.25 * std::sin(2 * kPi / 16);
  REQUIRE(rel(volume(cyl, DeformationStack{}, false), A_cyl * 2 * kHalfLength) <= kClosedForm);
  for (const auto& [mesh, A] : {std::pair<const TriangleMesh*, double>{&box, 1.0}, {&cyl, A_cyl}}) {
    const double V0 = A * 2 * kHalfLength, band = A * 2 * h;
    for (double deg : {30.0, 60.0, 90.0, 120.0, 150.0}) {
      INFO("bend " << deg << " area " << A);
      const double c = std::cos(deg * kPi / 180.0);
      const auto stack = elbow(SkinMethod::Linear, deg, Vec3::UnitZ(), h);
      // Certified up to 90° (rule skin_slice_roots); at 150° the joint collapses (det J < 0 at its middle): the
      // signed volume still has the closed form, measured as assumed valid.
      const ffd::kernel::Verdict v = verdict(*mesh, stack);
      if (deg <= 90.0) CHECK(v == ffd::kernel::Verdict::Valid);
      if (deg == 150.0) CHECK(v == ffd::kernel::Verdict::Fold);
      CHECK(rel(volume(*mesh, stack, v != ffd::kernel::Verdict::Valid), V0 - band * (1 - c) / 6) <= kClosedForm);
    }
    for (double deg : {90.0, 180.0}) {
      INFO("twist " << deg << " area " << A);
      const double c = std::cos(deg * kPi / 180.0);
      const auto stack = elbow(SkinMethod::Linear, deg, Vec3::UnitX(), h);
      if (deg < 180.0) {
        // Certified (rule skin_plane_preserving): measured without assuming.
        CHECK(rel(volume(*mesh, stack, false), V0 - band * (1 - c) / 3) <= kClosedForm);
      } else {
        // At 180° the blend collapses the band's middle cross-section to the axis: det J = 0 there, not valid.
        CHECK(verdict(*mesh, stack) != ffd::kernel::Verdict::Valid);
        CHECK(rel(volume(*mesh, stack, true), V0 - band * (1 - c) / 3) <= kClosedForm);
      }
    }
  }
}

TEST_CASE("skin mass: DQS keeps the elbow's signed volume at every bend and twist", "[solids][mesh_mass][skin]") {
  const TriangleMesh box = ffd::solids::box_mesh({-kHalfLength, -0.5, -0.5}, {kHalfLength, 0.5, 0.5}, 2);
  for (double deg : {30.0, 60.0, 90.0, 120.0, 150.0}) {
    INFO("bend " << deg);
    const auto stack = elbow(SkinMethod::DualQuaternion, deg, Vec3::UnitZ(), 1.0);
    const ffd::kernel::Verdict v = verdict(box, stack);
    if (deg <= 90.0) CHECK(v == ffd::kernel::Verdict::Valid);
    CHECK(rel(volume(box, stack, v != ffd::kernel::Verdict::Valid), 6.0) <= kClosedForm);
  }
  for (double deg : {90.0, 180.0}) {
    INFO("twist " << deg);
    CHECK(rel(volume(box, elbow(SkinMethod::DualQuaternion, deg, Vec3::UnitX(), 1.0), false), 6.0) <= kClosedForm);
  }
}

TEST_CASE("skin mass: a DQS fold at a sharp bend with a narrow band is refused, though its volume looks right",
          "[solids][mesh_mass][skin]") {
  const TriangleMesh box = ffd::solids::box_mesh({-kHalfLength, -0.5, -0.5}, {kHalfLength, 0.5, 0.5}, 2);
  const auto stack = elbow(SkinMethod::DualQuaternion, 150.0, Vec3::UnitZ(), 0.1);
  // The signed volume is still 6: the figure alone hides the fold.
  CHECK(rel(volume(box, stack, true), 6.0) <= kClosedForm);
  CHECK(verdict(box, stack) == ffd::kernel::Verdict::Fold);
  CHECK_THROWS_AS(volume(box, stack, false), ffd::solids::InvalidDeformation);
}

namespace {

using ffd::kernel::Degree;
using ffd::kernel::Frame;
using ffd::kernel::SkinLatticeStage;
using ffd::kernel::SkinWeightLattice;

// The elbow's weights as a lattice over the band [-h, h] × [-1, 1]², degree `along` in x (values i/along reproduce
// w = (x + h)/2h exactly), 1 across.
DeformationStack lattice_elbow(SkinMethod method, double degrees, const Vec3& axis, double h, int along) {
  Bone b0, b1;
  b1.rotation_degrees = degrees;
  b1.axis = axis;
  std::vector<double> v;
  for (int i = 0; i <= along; ++i)
    for (int p = 0; p < 4; ++p) v.insert(v.end(), {1.0 - double(i) / along, double(i) / along});
  DeformationStack s;
  s.push_back(std::make_unique<SkinLatticeStage>(
      method, std::vector<Bone>{b0, b1},
      SkinWeightLattice(Frame::axis_aligned(Vec3(-h, -1, -1), Vec3(h, 1, 1)), Degree{along, 1, 1}, 2, v), "elbow"));
  return s;
}

}  // namespace

TEST_CASE("skin mass: a lattice field reproducing the axis weights gives the axis skin's volume to 1e-12",
          "[solids][mesh_mass][skin][skin_lattice]") {
  // The same-path figure for both fields, and the closed form (1e-10): the lattice skin's kinks are its box's faces.
  constexpr double kSameField = 1e-12;
  const double h = 1.0;
  const TriangleMesh box = ffd::solids::box_mesh({-kHalfLength, -0.5, -0.5}, {kHalfLength, 0.5, 0.5}, 2);
  for (int along : {1, 3})
    for (double deg : {30.0, 90.0, 150.0}) {
      INFO("bend " << deg << " degree along the axis " << along);
      const double c = std::cos(deg * kPi / 180.0);
      const double axis_volume = volume(box, elbow(SkinMethod::Linear, deg, Vec3::UnitZ(), h), true);
      const double lattice_volume = volume(box, lattice_elbow(SkinMethod::Linear, deg, Vec3::UnitZ(), h, along), true);
      CHECK(rel(lattice_volume, axis_volume) <= kSameField);
      CHECK(rel(lattice_volume, 6.0 - 2.0 * (1 - c) / 6) <= kClosedForm);
    }
  const double twist = volume(box, lattice_elbow(SkinMethod::Linear, 90.0, Vec3::UnitX(), h, 1), true);
  CHECK(rel(twist, 6.0 - 2.0 / 3) <= kClosedForm);
  const double dqs = volume(box, lattice_elbow(SkinMethod::DualQuaternion, 90.0, Vec3::UnitZ(), h, 1), true);
  CHECK(rel(dqs, 6.0) <= kClosedForm);
}

TEST_CASE("skin mass: a certified lattice skin's volume equals the Gauss-Legendre integral of det J",
          "[solids][mesh_mass][skin][skin_lattice]") {
  // Bone 0 fixed on the boundary of the weight box [-1, 1]³, bone 1 (turned 25° about a tilted axis through
  // (0.1, 0, 0)) owning the middle control point of a degree (2, 2, 2) field: LBS det J is a polynomial of degree
  // (8, 8, 8) in the box, so 5-point Gauss–Legendre per direction integrates it exactly over the solid [-0.6, 0.7]³.
  Bone b0, b1;
  b1.rotation_degrees = 25.0;
  b1.axis = Vec3(0.3, -0.2, 1.0);
  b1.pivot = Vec3(0.1, 0.0, 0.0);
  std::vector<double> v;
  for (int p = 0; p < 27; ++p) v.insert(v.end(), {p == 13 ? 0.0 : 1.0, p == 13 ? 1.0 : 0.0});
  DeformationStack stack;
  stack.push_back(std::make_unique<SkinLatticeStage>(
      SkinMethod::Linear, std::vector<Bone>{b0, b1},
      SkinWeightLattice(Frame::axis_aligned(Vec3(-1, -1, -1), Vec3(1, 1, 1)), Degree{2, 2, 2}, 2, v)));
  const Vec3 lo(-0.6, -0.6, -0.6), hi(0.7, 0.7, 0.7);
  const TriangleMesh solid = ffd::solids::box_mesh(lo, hi, 2);
  REQUIRE(verdict(solid, stack) == ffd::kernel::Verdict::Valid);
  constexpr double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  constexpr double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                  0.2369268850561891};
  double integral = 0.0;
  const Vec3 mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) {
        const Vec3 x = mid + half.cwiseProduct(Vec3(kNodes[i], kNodes[j], kNodes[k]));
        integral += kWeights[i] * kWeights[j] * kWeights[k] * stack.stage(0).jacobian(x).determinant();
      }
  integral *= half.prod();
  CHECK(std::abs(integral - (hi - lo).prod()) > 1e-5);  // the skin changes the volume: the check can fail
  CHECK(rel(volume(solid, stack, false), integral) <= kClosedForm);
}
