// The skin stage (kernel/stages/skin): the map against a naive evaluation written here with Eigen's AngleAxis and
// Quaternion (LBS: the weighted sum of the bones' motions; DQS: Kavan et al.'s blend of unit dual quaternions), the
// Jacobian against central differences, the inverse round trip, the DQS blend's normalisation, and the certificate
// against det J on dense samples (it must never say valid where det J <= 0); the same for the lattice weight field,
// its map against the naive reference of tests/support/reference_skin.hpp.
#include "ffd/kernel/stages/skin/skin.hpp"
#include "ffd/kernel/stages/skin/skin_lattice.hpp"
#include "support/reference_skin.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::Bone;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::ProfileKind;
using ffd::kernel::SkinMethod;
using ffd::kernel::SkinStage;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;

constexpr double kPi = 3.14159265358979323846;
// The map against the naive evaluation: a few dozen operations on coordinates of size ~3.
constexpr double kMapTolerance = 1e-13;
// Central differences with step 1e-6: truncation ~1e-12 |F'''|, rounding ~1e-16/1e-6 = 1e-10.
constexpr double kFiniteDifferenceStep = 1e-6;
constexpr double kFiniteDifferenceTolerance = 1e-8;
// The inverse round trip, relative to the band length.
constexpr double kRoundTrip = 1e-12;

Bone bone(double degrees, Vec3 axis, Vec3 pivot = Vec3::Zero(), Vec3 translation = Vec3::Zero()) {
  Bone b;
  b.rotation_degrees = degrees;
  b.axis = axis;
  b.pivot = pivot;
  b.translation = translation;
  return b;
}

// A skin with a general weight axis and bones with pivots and translations (no axis special).
SkinStage general(SkinMethod method, ProfileKind kind) {
  const std::array<Bone, 2> bones{bone(20.0, Vec3(0.3, -1, 0.5), Vec3(0.2, 0.1, -0.3), Vec3(0.05, -0.1, 0.2)),
                                  bone(-75.0, Vec3(1, 0.4, 2), Vec3(-0.1, 0.3, 0.4), Vec3(0.3, 0.2, -0.1))};
  return SkinStage(method, bones, AxialFrame(Vec3(0.1, -0.2, 0.3), Vec3(1, 0.5, -0.2), Vec3(0, 0, 1)),
                   TrimProfile(-0.6, 0.9, kind), "general");
}

// The seed's elbow along x: bone 0 fixed, bone 1 turned by `degrees` about `axis` through the origin, band [-h, h].
SkinStage elbow(SkinMethod method, double degrees, Vec3 axis, double h, ProfileKind kind = ProfileKind::Linear) {
  const std::array<Bone, 2> bones{bone(0.0, Vec3::UnitZ()), bone(degrees, axis)};
  return SkinStage(method, bones, AxialFrame(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()), TrimProfile(-h, h, kind));
}

// The naive evaluation.
Eigen::Isometry3d motion(const Bone& b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(b.translation + b.pivot);
  T.rotate(Eigen::AngleAxisd(b.rotation_degrees * kPi / 180.0, b.axis.normalized()));
  T.translate(-b.pivot);
  return T;
}

double naive_weight(const SkinStage& s, const Vec3& x) {
  const double z = (x - s.frame().origin()).dot(s.frame().given_axis().normalized());
  const double a = s.profile().a(), b = s.profile().b();
  const double t = std::clamp((z - a) / (b - a), 0.0, 1.0);
  return s.profile().kind() == ProfileKind::Linear ? t : t * t * (3.0 - 2.0 * t);
}

Vec3 naive_map(const SkinStage& s, const Vec3& x) {
  const double w = naive_weight(s, x);
  const Eigen::Isometry3d T0 = motion(s.bones()[0]), T1 = motion(s.bones()[1]);
  if (s.method() == SkinMethod::Linear) return (1.0 - w) * (T0 * x) + w * (T1 * x);
  Eigen::Quaterniond r[2] = {Eigen::Quaterniond(T0.rotation()), Eigen::Quaterniond(T1.rotation())};
  Eigen::Quaterniond d[2];
  const Vec3 t[2] = {T0.translation(), T1.translation()};
  for (int j = 0; j < 2; ++j) {
    d[j] = Eigen::Quaterniond(0.0, t[j].x(), t[j].y(), t[j].z()) * r[j];
    d[j].coeffs() *= 0.5;
  }
  const double sign = r[0].coeffs().dot(r[1].coeffs()) < 0.0 ? -1.0 : 1.0;
  Eigen::Quaterniond br, bd;
  br.coeffs() = (1.0 - w) * r[0].coeffs() + w * sign * r[1].coeffs();
  bd.coeffs() = (1.0 - w) * d[0].coeffs() + w * sign * d[1].coeffs();
  const double n = br.norm();
  br.coeffs() /= n;
  bd.coeffs() /= n;
  const Vec3 trans = 2.0 * (bd * br.conjugate()).vec();
  return br.toRotationMatrix() * x + trans;
}

Mat3 central_difference(const SkinStage& s, const Vec3& x) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = kFiniteDifferenceStep;
    J.col(k) = (s.map(x + e) - s.map(x - e)) / (2.0 * kFiniteDifferenceStep);
  }
  return J;
}

std::vector<Vec3> samples(int n, double half, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  return out;
}

}  // namespace

TEST_CASE("skin: the map agrees with a naive evaluation of LBS and DQS", "[kernel][skin]") {
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (ProfileKind k : {ProfileKind::Linear, ProfileKind::Smooth}) {
      const SkinStage s = general(m, k);
      for (const Vec3& x : samples(400, 1.5, 1)) {
        INFO("method " << to_string(m) << " x " << x.transpose());
        CHECK((s.map(x) - naive_map(s, x)).norm() <= kMapTolerance);
      }
    }
}

TEST_CASE("skin: the tails are the bones' rigid motions", "[kernel][skin]") {
  const SkinStage s = general(SkinMethod::DualQuaternion, ProfileKind::Smooth);
  const Vec3 below = Vec3(0.1, -0.2, 0.3) - 2.0 * Vec3(1, 0.5, -0.2).normalized();
  const Vec3 above = Vec3(0.1, -0.2, 0.3) + 2.0 * Vec3(1, 0.5, -0.2).normalized();
  CHECK((s.map(below) - motion(s.bones()[0]) * below).norm() <= kMapTolerance);
  CHECK((s.map(above) - motion(s.bones()[1]) * above).norm() <= kMapTolerance);
  CHECK((s.jacobian(above) - motion(s.bones()[1]).rotation()).norm() <= kMapTolerance);
}

TEST_CASE("skin: the Jacobian agrees with central differences, and det J with its closed form", "[kernel][skin]") {
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (ProfileKind k : {ProfileKind::Linear, ProfileKind::Smooth}) {
      const SkinStage s = general(m, k);
      for (const Vec3& x : samples(300, 1.5, 2)) {
        const double z = s.frame().axial(x);
        // Central differences straddling a band plane see the kink, not the derivative.
        if (std::abs(z - s.profile().a()) < 1e-4 || std::abs(z - s.profile().b()) < 1e-4) continue;
        INFO("method " << to_string(m) << " x " << x.transpose());
        const Mat3 J = s.jacobian(x);
        CHECK((J - central_difference(s, x)).norm() <= kFiniteDifferenceTolerance * (1.0 + J.norm()));
        CHECK(std::abs(s.det_jacobian(x) - J.determinant()) <= 1e-12 * (1.0 + J.norm() * J.norm() * J.norm()));
      }
    }
}

TEST_CASE("skin: the DQS blend is a unit quaternion and a rigid motion at every weight", "[kernel][skin]") {
  const SkinStage s = general(SkinMethod::DualQuaternion, ProfileKind::Linear);
  for (int i = 0; i <= 64; ++i) {
    const ffd::kernel::DualQuaternion c = s.blend(i / 64.0);
    CHECK(std::abs(c.r.norm() - 1.0) <= 1e-15);
    const Mat3 R = (c.r[0] * c.r[0] - c.r.tail<3>().squaredNorm()) * Mat3::Identity() +
                   2.0 * c.r.tail<3>() * c.r.tail<3>().transpose() +
                   2.0 * c.r[0] * (Mat3() << 0, -c.r[3], c.r[2], c.r[3], 0, -c.r[1], -c.r[2], c.r[1], 0).finished();
    CHECK((R.transpose() * R - Mat3::Identity()).norm() <= 1e-14);
  }
  // The 180° twist: the bones' rotations are orthogonal as quaternions; the blend at w = 1/2 is still unit.
  const SkinStage t = elbow(SkinMethod::DualQuaternion, 180.0, Vec3::UnitX(), 0.5);
  CHECK(std::abs(t.blend(0.5).r.norm() - 1.0) <= 1e-15);
  CHECK(t.bone_dual_quaternion(0).r.dot(t.bone_dual_quaternion(1).r) >= 0.0);
  // Bones more than half a turn apart as quaternions are sign-aligned (the shorter way round).
  const SkinStage u = elbow(SkinMethod::DualQuaternion, 270.0, Vec3::UnitX(), 0.5);
  CHECK(u.bone_dual_quaternion(0).r.dot(u.bone_dual_quaternion(1).r) >= 0.0);
  // DQS keeps the per-plane motion rigid: the Jacobian at fixed weight is a rotation (det J = 1 + rank-one term).
  CHECK(std::abs(t.det_jacobian(Vec3(0.1, 0.3, -0.2)) - 1.0) <= 1e-13);
}

TEST_CASE("skin: the inverse round trip is within 1e-12 of the band length", "[kernel][skin]") {
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (ProfileKind k : {ProfileKind::Linear, ProfileKind::Smooth}) {
      const SkinStage s = general(m, k);
      int checked = 0;
      for (const Vec3& x : samples(300, 0.6, 3)) {
        if (!(s.det_jacobian(x) > 0.2)) continue;  // near a fold the preimage may not be unique
        const Vec3 y = s.map(x);
        const ffd::kernel::InverseResult r = s.inverse(y);
        INFO("method " << to_string(m) << " x " << x.transpose());
        REQUIRE(r.ok());
        CHECK((s.map(r.point) - y).norm() <= kRoundTrip * s.diameter());
        ++checked;
      }
      CHECK(checked > 100);
    }
  // The elbow, whose preimages are unique on the part: the inverse finds the point itself.
  const SkinStage e = elbow(SkinMethod::Linear, 90.0, Vec3::UnitZ(), 1.0);
  for (const Vec3& x : samples(200, 0.5, 4)) {
    const Vec3 p = Vec3(4.0 * x.x(), x.y(), x.z());
    const ffd::kernel::InverseResult r = e.inverse(e.map(p));
    REQUIRE(r.ok());
    CHECK((r.point - p).norm() <= 1e-10);
    CHECK_FALSE(e.all_preimages(e.map(p)).empty());
  }
}

TEST_CASE("skin: the certificate never says valid where dense samples find det J <= 0", "[kernel][skin][certificate]") {
  int valid = 0, folds = 0;
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (ProfileKind k : {ProfileKind::Linear, ProfileKind::Smooth})
      for (double degrees : {30.0, 90.0, 150.0, 179.0})
        for (double h : {0.1, 0.3, 1.0})
          for (const Vec3& axis : {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(1, 1, 1)}) {
            const SkinStage s = elbow(m, degrees, axis, h, k);
            const Frame box = Frame::axis_aligned(Vec3(-2, -0.5, -0.5), Vec3(2, 0.5, 0.5));
            const ffd::kernel::ValidityReport r = s.certify_within(box);
            double min_det = std::numeric_limits<double>::infinity();
            // Dense samples of the box's part in the band (x in [-h, h]), corners of the cross-section included.
            for (int i = 0; i <= 40; ++i)
              for (int j = 0; j <= 10; ++j)
                for (int l = 0; l <= 10; ++l) {
                  const Vec3 x(-h + 2.0 * h * i / 40.0, -0.5 + j / 10.0, -0.5 + l / 10.0);
                  min_det = std::min(min_det, s.det_jacobian(x));
                }
            INFO("method " << to_string(m) << " degrees " << degrees << " h " << h << " axis " << axis.transpose()
                           << " rule " << r.rule << ": " << r.detail);
            if (min_det <= 0.0) CHECK(r.verdict != Verdict::Valid);
            if (min_det <= 0.0) CHECK(!r.jacobian_positive);
            if (r.jacobian_positive) CHECK(r.min_det_lower_bound <= min_det);
            if (r.verdict == Verdict::Fold) {
              REQUIRE_FALSE(r.folds.empty());
              CHECK(s.det_jacobian(r.folds.front().point) <= 0.0);
              CHECK(ffd::kernel::in_unit_cube(box.to_local(r.folds.front().point), 1e-9));
              ++folds;
            }
            if (r.verdict == Verdict::Valid) ++valid;
          }
  // Both outcomes occur (a test that cannot fail is a bug): twists are valid, sharp narrow bends fold.
  CHECK(valid > 0);
  CHECK(folds > 0);
}

TEST_CASE("skin: twists and moderate bends are certified valid on the part, a bend alone is undecided",
          "[kernel][skin][certificate]") {
  const Frame box = Frame::axis_aligned(Vec3(-3, -0.5, -0.5), Vec3(3, 0.5, 0.5));
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
    const SkinStage twist = elbow(m, 90.0, Vec3::UnitX(), 1.0);
    CHECK(twist.certify_within(box).verdict == Verdict::Valid);
    CHECK(twist.certify_within(box).rule.find("skin_plane_preserving") != std::string::npos);
    for (double degrees : {30.0, 60.0, 90.0}) {
      const SkinStage bend = elbow(m, degrees, Vec3::UnitZ(), 1.0);
      CHECK(bend.needs_solid());
      CHECK(bend.certify().verdict == Verdict::Undecided);
      const ffd::kernel::ValidityReport r = bend.certify_within(box);
      INFO("method " << to_string(m) << " degrees " << degrees << " rule " << r.rule << ": " << r.detail);
      CHECK(r.verdict == Verdict::Valid);
      CHECK(r.rule.find("skin_slice_roots") != std::string::npos);
    }
  }
  // LBS at 150° over the band |x| <= 1 collapses the joint: det J = 0.067 - 0.5 y at its middle, a fold at y = 0.5.
  CHECK(elbow(SkinMethod::Linear, 150.0, Vec3::UnitZ(), 1.0).certify_within(box).verdict == Verdict::Fold);
  // A bend past a half turn whose forearm comes back through the upper arm is never valid.
  const Frame long_box = Frame::axis_aligned(Vec3(-3, -0.2, -0.2), Vec3(3, 0.2, 0.2));
  CHECK(elbow(SkinMethod::DualQuaternion, 200.0, Vec3::UnitZ(), 0.5).certify_within(long_box).verdict != Verdict::Valid);
  // DQS folds at a sharp bend with a narrow band (det J = 1 - φ'(w) y / (2h) for this elbow).
  const SkinStage sharp = elbow(SkinMethod::DualQuaternion, 150.0, Vec3::UnitZ(), 0.1);
  CHECK(sharp.certify_within(box).verdict == Verdict::Fold);
  // Rigid bones: the stage is one rigid motion.
  const SkinStage rigid = elbow(SkinMethod::Linear, 0.0, Vec3::UnitZ(), 1.0);
  CHECK(rigid.certify().verdict == Verdict::Valid);
  CHECK(rigid.kink_planes().empty());
  CHECK(elbow(SkinMethod::Linear, 30.0, Vec3::UnitZ(), 1.0).kink_planes().size() == 2);
}

TEST_CASE("skin: the Lipschitz bound within a box bounds |J| on samples", "[kernel][skin]") {
  const Frame box = Frame::axis_aligned(Vec3(-1.5, -1, -1), Vec3(1.5, 1, 1));
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
    const SkinStage s = general(m, ProfileKind::Smooth);
    const double L = s.lipschitz_bound_within(box);
    for (const Vec3& x : samples(500, 1.0, 5)) {
      const Vec3 p = Vec3(1.5 * x.x(), x.y(), x.z());
      Eigen::JacobiSVD<Mat3> svd(s.jacobian(p));
      CHECK(svd.singularValues()[0] <= L);
    }
  }
}

TEST_CASE("skin: refuses non-finite values and zero bone axes", "[kernel][skin]") {
  const AxialFrame f(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY());
  const TrimProfile p(-1, 1, ProfileKind::Linear);
  CHECK_THROWS_AS(SkinStage(SkinMethod::Linear, {bone(0, Vec3::UnitZ()), bone(NAN, Vec3::UnitZ())}, f, p),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(SkinStage(SkinMethod::Linear, {bone(0, Vec3::UnitZ()), bone(10, Vec3::Zero())}, f, p),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(SkinStage(SkinMethod::Linear, {bone(0, Vec3::UnitZ()), bone(10, Vec3::UnitZ(), Vec3(INFINITY, 0, 0))}, f, p),
                  ffd::kernel::InvalidArgument);
}

// ---- The lattice weight field (skin_lattice.hpp): the map against the naive reference of tests/support, the
// Jacobian against central differences, the inverse round trip, and the certificate against dense samples.

namespace {

using ffd::kernel::Degree;
using ffd::kernel::SkinLatticeStage;
using ffd::kernel::SkinWeightLattice;

// A sheared weight box around the origin (no axis special).
Frame weight_box() {
  ffd::kernel::Mat3 M;
  M.col(0) = Vec3(2.0, 0.2, -0.1);
  M.col(1) = Vec3(0.1, 1.5, 0.2);
  M.col(2) = Vec3(-0.2, 0.1, 1.2);
  return Frame(Vec3(-1.0, -0.8, -0.6), M);
}

// Random values per control point (rows summing to 1); with `boundary_bone` >= 0 the boundary rows are that bone's.
std::vector<double> random_values(const Degree& d, int bones, int boundary_bone, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> v;
  for (int i = 0; i <= d[0]; ++i)
    for (int j = 0; j <= d[1]; ++j)
      for (int k = 0; k <= d[2]; ++k) {
        const bool boundary = i == 0 || i == d[0] || j == 0 || j == d[1] || k == 0 || k == d[2];
        std::vector<double> row(bones);
        if (boundary && boundary_bone >= 0) {
          row[boundary_bone] = 1.0;
        } else {
          double s = 0.0;
          for (double& x : row) s += (x = u(rng));
          for (double& x : row) x /= s;
        }
        v.insert(v.end(), row.begin(), row.end());
      }
  return v;
}

std::vector<Bone> random_bones(int n, double max_degrees, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Bone> out;
  for (int j = 0; j < n; ++j)
    out.push_back(bone(j == 0 ? 0.0 : max_degrees * u(rng), Vec3(u(rng), u(rng), u(rng) + 1.5),
                       0.5 * Vec3(u(rng), u(rng), u(rng)), 0.2 * Vec3(u(rng), u(rng), u(rng))));
  return out;
}

SkinLatticeStage lattice_skin(SkinMethod m, int bones, const Degree& d, unsigned seed, int boundary_bone = -1,
                              double max_degrees = 60.0) {
  std::mt19937_64 rng(seed);
  std::vector<Bone> b = random_bones(bones, max_degrees, rng);
  return SkinLatticeStage(m, b, SkinWeightLattice(weight_box(), d, bones, random_values(d, bones, boundary_bone, rng)));
}

Mat3 central_difference_lattice(const SkinLatticeStage& s, const Vec3& x) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = kFiniteDifferenceStep;
    J.col(k) = (s.map(x + e) - s.map(x - e)) / (2.0 * kFiniteDifferenceStep);
  }
  return J;
}

// True when x is within `eps` (stu) of a face plane of the weight box, where central differences see the kink.
bool near_face(const SkinLatticeStage& s, const Vec3& x, double eps) {
  const Vec3 stu = s.weights().frame().to_local(x);
  for (int a = 0; a < 3; ++a)
    if (std::abs(stu[a]) < eps || std::abs(stu[a] - 1.0) < eps) return true;
  return false;
}

}  // namespace

TEST_CASE("skin lattice: the map agrees with the naive reference, inside and outside the weight box",
          "[kernel][skin][skin_lattice]") {
  int outside = 0;
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (int bones : {1, 2, 3})
      for (const Degree& d : {Degree{1, 1, 1}, Degree{2, 3, 1}, Degree{3, 2, 2}}) {
        const SkinLatticeStage s = lattice_skin(m, bones, d, 10 + bones);
        for (const Vec3& x : samples(200, 2.0, 11)) {
          INFO("method " << to_string(m) << " bones " << bones << " x " << x.transpose());
          CHECK((s.map(x) - ffd::test::reference_skin_map(s, x)).norm() <= kMapTolerance);
          if (!ffd::kernel::in_unit_cube(s.weights().frame().to_local(x))) ++outside;
        }
      }
  CHECK(outside > 100);  // the clamped field outside the box is exercised
}

TEST_CASE("skin lattice: the field is a partition of unity, non-negative, and the clamped boundary's outside",
          "[kernel][skin][skin_lattice]") {
  const SkinLatticeStage s = lattice_skin(SkinMethod::Linear, 3, Degree{2, 2, 3}, 12);
  for (const Vec3& x : samples(300, 2.5, 13)) {
    double w[3];
    s.weights().evaluate(x, w, nullptr);
    CHECK(std::abs(w[0] + w[1] + w[2] - 1.0) <= 1e-15);
    CHECK(std::min({w[0], w[1], w[2]}) >= 0.0);
    // The nearest box point (s, t, u clamped) has the same weights.
    Vec3 stu = s.weights().frame().to_local(x).cwiseMax(0.0).cwiseMin(1.0);
    double wc[3];
    s.weights().evaluate(s.weights().frame().to_world(stu), wc, nullptr);
    for (int j = 0; j < 3; ++j) CHECK(std::abs(w[j] - wc[j]) <= 1e-14);
  }
  // Rows within 1e-9 of summing to 1 are divided by their sum; beyond, refused naming the control point.
  std::vector<double> v(8 * 2, 0.5);
  v[0] = 0.5 + 4e-10;
  const SkinWeightLattice near(weight_box(), Degree{1, 1, 1}, 2, v);
  CHECK(std::abs(near.value(0, 0) + near.value(0, 1) - 1.0) <= 2e-16);
  CHECK(near.given_values()[0] == 0.5 + 4e-10);
  v[5] = 0.5 + 1e-6;
  try {
    SkinWeightLattice bad(weight_box(), Degree{1, 1, 1}, 2, v);
    FAIL("a row summing to 1 + 1e-6 was accepted");
  } catch (const ffd::kernel::InvalidArgument& e) {
    CHECK(std::string(e.what()).find("control point 2 (i, j, k) = (0, 1, 0)") != std::string::npos);
  }
  v[5] = 0.5;
  v[6] = -0.1;
  v[7] = 1.1;
  CHECK_THROWS_AS(SkinWeightLattice(weight_box(), Degree{1, 1, 1}, 2, v), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(SkinWeightLattice(weight_box(), Degree{1, 1, 12}, 2, std::vector<double>(4 * 13 * 2, 0.5)),
                  ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(SkinWeightLattice(weight_box(), Degree{1, 1, 1}, 2, std::vector<double>(15, 0.5)),
                  ffd::kernel::InvalidArgument);
  // Bones and weights must agree in number.
  std::mt19937_64 rng(3);
  CHECK_THROWS_AS(SkinLatticeStage(SkinMethod::Linear, random_bones(3, 30.0, rng),
                                   SkinWeightLattice(weight_box(), Degree{1, 1, 1}, 2, std::vector<double>(16, 0.5))),
                  ffd::kernel::InvalidArgument);
}

TEST_CASE("skin lattice: the Jacobian agrees with central differences", "[kernel][skin][skin_lattice]") {
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (int bones : {2, 3}) {
      const SkinLatticeStage s = lattice_skin(m, bones, Degree{2, 3, 2}, 20 + bones);
      int checked = 0;
      for (const Vec3& x : samples(300, 2.0, 21)) {
        if (near_face(s, x, 1e-4)) continue;
        INFO("method " << to_string(m) << " x " << x.transpose());
        const Mat3 J = s.jacobian(x);
        CHECK((J - central_difference_lattice(s, x)).norm() <= kFiniteDifferenceTolerance * (1.0 + J.norm()));
        ++checked;
      }
      CHECK(checked > 250);
    }
}

TEST_CASE("skin lattice: the inverse round trip is within 1e-12 of the diameter", "[kernel][skin][skin_lattice]") {
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion})
    for (int boundary : {-1, 0}) {
      const SkinLatticeStage s = lattice_skin(m, 2, Degree{2, 2, 2}, 30, boundary, 40.0);
      int checked = 0, found_itself = 0;
      for (const Vec3& x : samples(300, 1.5, 31)) {
        if (!(s.jacobian(x).determinant() > 0.2)) continue;
        const Vec3 y = s.map(x);
        const ffd::kernel::InverseResult r = s.inverse(y);
        INFO("method " << to_string(m) << " boundary " << boundary << " x " << x.transpose());
        REQUIRE(r.ok());
        CHECK((s.map(r.point) - y).norm() <= kRoundTrip * s.diameter());
        if ((r.point - x).norm() <= 1e-9) ++found_itself;
        const auto all = s.all_preimages(y);
        CHECK_FALSE(all.empty());
        ++checked;
      }
      CHECK(checked > 150);
      CHECK(found_itself > checked / 2);
    }
}

TEST_CASE("skin lattice: the Lipschitz bound within a box bounds |J| on samples", "[kernel][skin][skin_lattice]") {
  const Frame box = Frame::axis_aligned(Vec3(-2, -2, -2), Vec3(2, 2, 2));
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
    const SkinLatticeStage s = lattice_skin(m, 3, Degree{2, 2, 2}, 40);
    const double L = s.lipschitz_bound_within(box);
    for (const Vec3& x : samples(500, 2.0, 41)) {
      Eigen::JacobiSVD<Mat3> svd(s.jacobian(x));
      CHECK(svd.singularValues()[0] <= L);
    }
  }
}

TEST_CASE("skin lattice: a lattice field reproducing the linear axis weights is the axis skin", "[kernel][skin][skin_lattice]") {
  // Degree 1 along the axis over the band [-h, h]: w_1 = s exactly; the clamp is the profile's.
  const double h = 0.7;
  for (SkinMethod m : {SkinMethod::Linear, SkinMethod::DualQuaternion}) {
    const SkinStage axis = elbow(m, 75.0, Vec3(0.2, 0.3, 1), h);
    std::vector<double> v;
    for (int i = 0; i <= 1; ++i)
      for (int p = 0; p < 4; ++p) v.insert(v.end(), {1.0 - i, double(i)});
    const SkinLatticeStage lat(m, {axis.bones()[0], axis.bones()[1]},
                               SkinWeightLattice(Frame::axis_aligned(Vec3(-h, -2, -2), Vec3(h, 2, 2)), Degree{1, 1, 1}, 2, v));
    for (const Vec3& x : samples(300, 3.0, 50)) {
      CHECK((lat.map(x) - axis.map(x)).norm() <= kMapTolerance);
      if (std::abs(std::abs(x.x()) - h) > 1e-9 && std::abs(x.y()) < 2 && std::abs(x.z()) < 2)
        CHECK((lat.jacobian(x) - axis.jacobian(x)).norm() <= 1e-12);
    }
  }
}

TEST_CASE("skin lattice: the certificate never says valid where dense samples find det J <= 0",
          "[kernel][skin][skin_lattice][certificate]") {
  // Random LBS fields (2-3 bones, rotations up to 20°-150°, degrees 1-3), half with the boundary one bone's; the
  // solid's box inside the weight box, the weight box itself, or larger. det J sampled on 9³ points of the solid's
  // box: a sample <= 0 forbids valid; a fold's point must fold; both verdicts occur.
  std::mt19937_64 rng(60);
  std::uniform_int_distribution<int> deg(1, 3), nb(2, 3), pick(0, 2);
  std::uniform_real_distribution<double> angle(20.0, 150.0);
  int valid = 0, folds = 0, undecided = 0, sampled_folds = 0;
  const Frame wb = weight_box();
  for (int trial = 0; trial < 120; ++trial) {
    const int boundary = trial % 2 == 0 ? 0 : -1;
    // A one-bone boundary needs degree 2 or more in every direction for a control point inside.
    const int lo_deg = boundary >= 0 ? 2 : 1;
    const Degree dd{std::max(lo_deg, deg(rng)), std::max(lo_deg, deg(rng)), std::max(lo_deg, deg(rng))};
    const int bones = nb(rng);
    const SkinLatticeStage s = lattice_skin(SkinMethod::Linear, bones, dd, 100 + trial, boundary, angle(rng));
    const int which = pick(rng);
    const Vec3 lo = which == 0 ? Vec3(0.2, 0.25, 0.3) : which == 1 ? Vec3::Zero() : Vec3(-0.3, -0.2, -0.25);
    const Vec3 hi = which == 0 ? Vec3(0.8, 0.7, 0.75) : which == 1 ? Vec3::Ones() : Vec3(1.2, 1.3, 1.25);
    const Frame solid(wb.to_world(lo), wb.axes() * (hi - lo).asDiagonal());
    ffd::kernel::CertifyOptions opt;
    opt.max_patch_pairs = 200000;  // the boundary-embedding rule of the LBS lattice, kept short for the test
    const ffd::kernel::ValidityReport r = s.certify_within(solid, opt);
    double min_det = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j)
        for (int k = 0; k <= 8; ++k) min_det = std::min(min_det, s.jacobian(solid.to_world(Vec3(i, j, k) / 8.0)).determinant());
    INFO("trial " << trial << " degree " << dd[0] << dd[1] << dd[2] << " bones " << bones << " boundary " << boundary
                  << " box " << which << " rule " << r.rule << ": " << r.detail << " min det " << min_det);
    if (min_det <= 0.0) {
      ++sampled_folds;
      CHECK(r.verdict != Verdict::Valid);
      CHECK_FALSE(r.jacobian_positive);
    }
    if (r.jacobian_positive) CHECK(r.min_det_lower_bound <= min_det);
    if (r.verdict == Verdict::Fold) {
      REQUIRE_FALSE(r.folds.empty());
      CHECK(s.jacobian(r.folds.front().point).determinant() <= 1e-9);
      CHECK(ffd::kernel::in_unit_cube(solid.to_local(r.folds.front().point), 1e-9));
      ++folds;
    }
    if (r.verdict == Verdict::Valid) {
      CHECK(r.rule.find("skin_lattice") != std::string::npos);
      ++valid;
    }
    if (r.verdict == Verdict::Undecided) ++undecided;
  }
  if (std::getenv("FFD_SKIN_REPORT"))
    std::printf("lattice certificates: %d valid, %d fold, %d undecided; %d with a sampled det J <= 0\n", valid, folds,
                undecided, sampled_folds);
  CHECK(valid > 0);
  CHECK(folds > 0);
  CHECK(sampled_folds > 0);
}

TEST_CASE("skin lattice: the DQS certificate never says valid where dense samples find det J <= 0",
          "[kernel][skin][skin_lattice][certificate]") {
  // Random DQS fields (2-3 bones, rotations up to 5°-90°, degrees 2-3, half with the boundary one bone's), the solid's
  // box as in the LBS case: valid only by the gradient bound with a one-bone boundary, never where a sample folds.
  std::mt19937_64 rng(61);
  std::uniform_int_distribution<int> deg(2, 3), nb(2, 3), pick(0, 2);
  std::uniform_real_distribution<double> angle(5.0, 90.0);
  int valid = 0, folds = 0, sampled_folds = 0;
  const Frame wb = weight_box();
  for (int trial = 0; trial < 60; ++trial) {
    const int boundary = trial % 2 == 0 ? 0 : -1;
    const Degree dd{deg(rng), deg(rng), deg(rng)};
    const int bones = nb(rng);
    const SkinLatticeStage s = lattice_skin(SkinMethod::DualQuaternion, bones, dd, 300 + trial, boundary, angle(rng));
    const int which = pick(rng);
    const Vec3 lo = which == 0 ? Vec3(0.2, 0.25, 0.3) : which == 1 ? Vec3::Zero() : Vec3(-0.3, -0.2, -0.25);
    const Vec3 hi = which == 0 ? Vec3(0.8, 0.7, 0.75) : which == 1 ? Vec3::Ones() : Vec3(1.2, 1.3, 1.25);
    const Frame solid(wb.to_world(lo), wb.axes() * (hi - lo).asDiagonal());
    const ffd::kernel::ValidityReport r = s.certify_within(solid);
    double min_det = std::numeric_limits<double>::infinity();
    // Denser than the certificate's own probe (9³), so a fold the probe missed still forbids valid.
    for (int i = 0; i <= 12; ++i)
      for (int j = 0; j <= 12; ++j)
        for (int k = 0; k <= 12; ++k)
          min_det = std::min(min_det, s.jacobian(solid.to_world(Vec3(i, j, k) / 12.0)).determinant());
    INFO("trial " << trial << " bones " << bones << " boundary " << boundary << " box " << which << " rule " << r.rule
                  << ": " << r.detail << " min det " << min_det);
    if (min_det <= 0.0) {
      ++sampled_folds;
      CHECK(r.verdict != Verdict::Valid);
      CHECK_FALSE(r.jacobian_positive);
    }
    if (r.jacobian_positive) CHECK(r.min_det_lower_bound <= min_det);
    if (r.verdict == Verdict::Fold) {
      REQUIRE_FALSE(r.folds.empty());
      CHECK(s.jacobian(r.folds.front().point).determinant() <= 1e-12);
      ++folds;
    }
    if (r.verdict == Verdict::Valid) ++valid;
  }
  if (std::getenv("FFD_SKIN_REPORT"))
    std::printf("DQS lattice certificates: %d valid, %d fold; %d with a sampled det J <= 0\n", valid, folds,
                sampled_folds);
  CHECK(valid > 0);
  CHECK(folds > 0);
}

TEST_CASE("skin lattice: the boundary bone's motion outside the box, certify without a solid, DQS bound or undecided",
          "[kernel][skin][skin_lattice][certificate]") {
  const SkinLatticeStage s = lattice_skin(SkinMethod::Linear, 2, Degree{2, 2, 2}, 70, 0, 10.0);
  REQUIRE(s.weights().boundary_bone() == 0);
  const Vec3 far = weight_box().to_world(Vec3(1.7, -0.4, 0.5));
  CHECK((s.map(far) - s.bone_map(0, far)).norm() <= kMapTolerance);
  // Small rotations, one-bone boundary: valid alone (no solid needed), and for a box far away too.
  const ffd::kernel::ValidityReport alone = s.certify();
  INFO(alone.rule << ": " << alone.detail);
  CHECK(alone.verdict == Verdict::Valid);
  CHECK(s.certify_within(Frame::axis_aligned(Vec3(10, 10, 10), Vec3(11, 11, 11))).verdict == Verdict::Valid);
  // A field whose boundary is not one bone's needs the solid; a solid beyond the box is undecided.
  const SkinLatticeStage g = lattice_skin(SkinMethod::Linear, 2, Degree{2, 2, 2}, 71, -1, 10.0);
  CHECK(g.certify().verdict == Verdict::Undecided);
  CHECK(g.certify().rule == "skin_needs_solid");
  CHECK(g.certify_within(Frame::axis_aligned(Vec3(-3, -3, -3), Vec3(3, 3, 3))).verdict != Verdict::Valid);
  // DQS: the gradient bound (a sufficient condition) or undecided; a fold at a sample with det J <= 0.
  const SkinLatticeStage q = lattice_skin(SkinMethod::DualQuaternion, 2, Degree{2, 2, 2}, 72, 0, 30.0);
  const ffd::kernel::ValidityReport rq = q.certify_within(weight_box());
  CHECK(rq.verdict != Verdict::Fold);
  CHECK(rq.rule.find("skin_lattice_dqs") != std::string::npos);
  const SkinLatticeStage gq = lattice_skin(SkinMethod::DualQuaternion, 2, Degree{2, 2, 2}, 73, -1, 5.0);
  CHECK(gq.certify().rule == "skin_needs_solid");
  CHECK(gq.certify_within(weight_box()).verdict == Verdict::Undecided);
  // A sharp DQS joint: bone 1 turned 170° over a thin slab of the box.
  std::vector<double> v;
  for (int i = 0; i <= 1; ++i)
    for (int p = 0; p < 4; ++p) v.insert(v.end(), {1.0 - i, double(i)});
  const SkinLatticeStage sharp(SkinMethod::DualQuaternion, {bone(0.0, Vec3::UnitZ()), bone(170.0, Vec3::UnitZ())},
                               SkinWeightLattice(Frame::axis_aligned(Vec3(-0.05, -1, -1), Vec3(0.05, 1, 1)),
                                                 Degree{1, 1, 1}, 2, v));
  const ffd::kernel::ValidityReport rs = sharp.certify_within(Frame::axis_aligned(Vec3(-1, -1, -0.5), Vec3(1, 1, 0.5)));
  CHECK(rs.verdict == Verdict::Fold);
  REQUIRE_FALSE(rs.folds.empty());
  CHECK(sharp.jacobian(rs.folds.front().point).determinant() <= 0.0);
  // Rigid bones: one motion, valid.
  const SkinLatticeStage rigid(SkinMethod::Linear, {bone(20.0, Vec3::UnitX()), bone(20.0, Vec3::UnitX())},
                               SkinWeightLattice(weight_box(), Degree{1, 1, 1}, 2, v));
  CHECK(rigid.certify().verdict == Verdict::Valid);
  CHECK(rigid.kink_planes().empty());
  CHECK(s.kink_planes().size() == 6);
}
