// Tests of the blend stage (ffd/kernel/stages/blend/blend.hpp, docs/stack-format.md "blend"): the map and det J
// against the naive reference lattice of P_base + sum w_k dP_k formed here independently, the Jacobian against
// finite differences, the inverse round trip, the weight-box certificate against closed forms and against dense
// sampling of random poses (it must never say valid where det J <= 0), globality, and the refused arguments.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace {

using namespace ffd::kernel;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Map and det J agree with the reference to rounding of a few hundred operations on world coordinates.
constexpr double kMapTol = 1e-12;
// Central differences with h = 1e-5 of the diameter: truncation O(h^2 |F'''|) well below this.
constexpr double kFdTol = 1e-6;
// The inverse's default tolerance is 1e-12 of the diameter; the round trip allows ten times that.
constexpr double kRoundTripTol = 1e-11;
// A reported fold is a corner value <= its rounding bound: the reference's det J there is at most rounding above 0.
constexpr double kFoldValue = 1e-9;

BlendShape shape_of(const BernsteinLattice& moved, std::string name = {}) {
  BlendShape s{std::move(name), {}};
  const BernsteinLattice rest(moved.frame(), moved.degree());
  for (int p = 0; p < moved.num_control_points(); ++p)
    s.displacements.push_back(moved.control_points()[p] - rest.control_points()[p]);
  return s;
}

// The reference lattice of the pose w, its control points summed here term by term.
ReferenceLattice reference_pose(const BernsteinLattice& base, const std::vector<BlendShape>& shapes,
                                const std::vector<double>& w) {
  std::vector<Vec3> p = base.control_points();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t k = 0; k < shapes.size(); ++k) p[i] = p[i] + w[k] * shapes[k].displacements[i];
  return ReferenceLattice(base.frame().origin(), base.frame().axes(), base.degree(), std::move(p));
}

// A local blend: a local base and `count` shapes, each keeping one rest layer on every face, displaced by up to
// `fraction` of a cell.
struct RandomBlend {
  BernsteinLattice base;
  std::vector<BlendShape> shapes;
};
RandomBlend random_local_blend(Rng& rng, const Degree& d, int count, double fraction) {
  const Frame frame = ffd::test::random_frame(rng);
  const auto layers = ffd::test::uniform_layers(1);
  RandomBlend b{ffd::test::displaced_lattice(rng, frame, d, fraction, layers), {}};
  for (int k = 0; k < count; ++k)
    b.shapes.push_back(shape_of(ffd::test::displaced_lattice(rng, frame, d, fraction, layers), "s" + std::to_string(k)));
  return b;
}

std::vector<double> random_pose(Rng& rng, const std::vector<WeightInterval>& box) {
  std::vector<double> w;
  for (const WeightInterval& iv : box) w.push_back(ffd::test::uniform(rng, iv.lo, iv.hi));
  return w;
}

}  // namespace

TEST_CASE("blend: map and det J equal the naive lattice of P_base + sum w_k dP_k", "[kernel][blend]") {
  Rng rng(1401);
  for (int trial = 0; trial < 6; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 1, 4);
    RandomBlend b = random_local_blend(rng, d, 1 + trial % 3, 0.3);
    b.base = ffd::test::random_global_lattice(rng, b.base.frame(), d, 0.2);  // a global base too
    std::vector<double> w;
    for (std::size_t k = 0; k < b.shapes.size(); ++k) w.push_back(ffd::test::uniform(rng, -1.0, 1.5));
    const BlendStage stage(b.base, b.shapes, w);
    const ReferenceLattice ref = reference_pose(b.base, b.shapes, w);
    const double diam = ref.diameter();
    for (int p = 0; p < 40; ++p) {
      const Vec3 x = p % 4 == 0 ? ffd::test::random_point_outside_box(rng, b.base.frame())
                                : ffd::test::random_point_in_box(rng, b.base.frame());
      CHECK((stage.map(x) - ref.map(x)).norm() <= kMapTol * diam);
      CHECK(std::abs(stage.jacobian(x).determinant() - ref.det_jacobian(x)) <=
            kMapTol * std::max(1.0, std::abs(ref.det_jacobian(x))) * 10);
    }
    // The batch map is the posed lattice's too.
    std::vector<double> xyz;
    for (int p = 0; p < 64; ++p) {
      const Vec3 x = ffd::test::random_point_in_box(rng, b.base.frame());
      xyz.insert(xyz.end(), {x[0], x[1], x[2]});
    }
    std::vector<double> out(xyz.size());
    stage.map(xyz.data(), out.data(), 64);
    for (int p = 0; p < 64; ++p) {
      const Vec3 y = ref.map(Vec3(xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]));
      CHECK((Vec3(out[3 * p], out[3 * p + 1], out[3 * p + 2]) - y).norm() <= kMapTol * diam);
    }
  }
}

TEST_CASE("blend: the Jacobian matches central finite differences", "[kernel][blend]") {
  Rng rng(1402);
  const RandomBlend b = random_local_blend(rng, {3, 2, 3}, 3, 0.3);
  const BlendStage stage(b.base, b.shapes, {0.7, -0.4, 1.2});
  const double h = 1e-5 * stage.diameter();
  for (int p = 0; p < 30; ++p) {
    const Frame& f = b.base.frame();
    const Vec3 x = f.to_world(Vec3::Constant(0.1) + 0.8 * ffd::test::random_stu(rng));
    const Mat3 J = stage.jacobian(x);
    Mat3 fd;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = h;
      fd.col(c) = (stage.map(x + e) - stage.map(x - e)) / (2 * h);
    }
    CHECK((J - fd).norm() <= kFdTol * std::max(1.0, J.norm()));
  }
}

TEST_CASE("blend: the inverse undoes the map", "[kernel][blend]") {
  Rng rng(1403);
  const RandomBlend b = random_local_blend(rng, {3, 3, 3}, 2, 0.2);
  const BlendStage stage(b.base, b.shapes, {0.5, 0.8});
  for (int p = 0; p < 40; ++p) {
    const Vec3 x = ffd::test::random_point_in_box(rng, b.base.frame());
    const InverseResult r = stage.inverse(stage.map(x));
    REQUIRE(r.ok());
    CHECK((r.point - x).norm() <= kRoundTripTol * stage.diameter());
  }
}

TEST_CASE("blend: a mild local blend is valid over its weight box, and sampling agrees", "[kernel][blend][certificate]") {
  Rng rng(1404);
  const RandomBlend b = random_local_blend(rng, {3, 3, 3}, 2, 0.15);
  const std::vector<WeightInterval> box{{0.0, 1.0}, {-0.5, 1.0}};
  const BlendStage stage(b.base, b.shapes, {0.5, 0.5}, box, "bulge");
  CHECK_FALSE(stage.is_global());
  const ValidityReport rep = stage.certify();
  CHECK(rep.verdict == Verdict::Valid);
  CHECK(rep.injective);
  CHECK(rep.rule == "blend_weight_box+rest_boundary");
  CHECK(rep.detail.find("every pose in the box") != std::string::npos);
  REQUIRE(rep.min_det_lower_bound > 0.0);
  for (int p = 0; p < 50; ++p) {
    const ReferenceLattice ref = reference_pose(b.base, b.shapes, random_pose(rng, box));
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j)
        for (int k = 0; k < 5; ++k) CHECK(ref.det_jacobian_local(Vec3(i, j, k) / 4.0) >= rep.min_det_lower_bound);
  }
}

TEST_CASE("blend: a weight box that reaches a fold reports the folding pose", "[kernel][blend][certificate]") {
  // The folded lattice's push as a shape: det J = 1 + w (push/l) g'(s) W_m(t) W_n(u) is negative, for w = 1, in
  // front of the pushed block, and 1 at w = 0.
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(10, 4, 2));
  const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {3, 3, 3}, 1, 1, 8.0);
  const std::vector<BlendShape> shapes{shape_of(folded.lattice, "push")};
  const BernsteinLattice base(frame, {3, 3, 3});
  const WeightBoxCertificate c = certify_weight_box(base, shapes, {{0.0, 1.0}});
  REQUIRE(c.verdict == Verdict::Fold);
  REQUIRE(c.fold_weights);
  REQUIRE(c.fold);
  const double w = (*c.fold_weights)[0];
  CHECK(w > 0.0);
  CHECK(w <= 1.0);
  // A true fold: det J at the reported pose and point, by the reference, is <= 0 up to rounding.
  const ReferenceLattice ref = reference_pose(base, shapes, {w});
  CHECK(ref.det_jacobian_local(ref.local(c.fold->point)) <= kFoldValue);
  CHECK(c.detail.find("fold") != std::string::npos);
  REQUIRE(c.failed_box.size() == 1);
  CHECK(c.failed_box[0].lo <= w);
  CHECK(w <= c.failed_box[0].hi);

  // The stage at a harmless weight is valid by itself, but its box folds: the verdict is the box's.
  const BlendStage stage(base, shapes, {0.05}, std::vector<WeightInterval>{{0.0, 1.0}});
  CHECK(stage.posed().certify().verdict == Verdict::Valid);
  const ValidityReport rep = stage.certify();
  CHECK(rep.verdict == Verdict::Fold);
  CHECK(rep.rule == "blend_weight_box");
  REQUIRE_FALSE(rep.folds.empty());
  CHECK(rep.detail.find("pose") != std::string::npos);
  // Without the box, only the weights are certified.
  CHECK(BlendStage(base, shapes, {0.05}).certify().verdict == Verdict::Valid);
}

TEST_CASE("blend: the affine squeeze folds at w = 2/3 and is certified up to it", "[kernel][blend][certificate]") {
  // P(w) = P0 + w (A - I) P0 with A = diag(-1/2, 1, 1): det J = 1 - 3w/2 everywhere.
  const Frame frame = Frame::axis_aligned(Vec3(-1, 0, 2), Vec3(3, 1, 4));
  Mat3 A = Mat3::Identity();
  A(0, 0) = -0.5;
  const BernsteinLattice base(frame, {2, 2, 2});
  const std::vector<BlendShape> shapes{shape_of(ffd::test::affine_lattice(frame, {2, 2, 2}, A, Vec3::Zero()))};
  const WeightBoxCertificate ok = certify_weight_box(base, shapes, {{0.0, 0.6}});
  CHECK(ok.verdict == Verdict::Valid);
  CHECK(ok.min_det_lower_bound <= 1.0 - 1.5 * 0.6 + 1e-12);
  CHECK(ok.min_det_lower_bound > 0.0);
  const WeightBoxCertificate bad = certify_weight_box(base, shapes, {{0.0, 1.0}});
  REQUIRE(bad.verdict == Verdict::Fold);
  CHECK((*bad.fold_weights)[0] >= 2.0 / 3.0 - 1e-12);
  CHECK(1.0 - 1.5 * (*bad.fold_weights)[0] <= 1e-12);
}

TEST_CASE("blend: the weight-box certificate never says valid where sampled det J <= 0", "[kernel][blend][certificate]") {
  Rng rng(1405);
  int valid = 0, fold = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int K = 1 + trial % 3;
    // Displacements from mild (0.5 cell) to folding (3.4 cells): about half of the family folds.
    const RandomBlend b = random_local_blend(rng, ffd::test::random_degree(rng, 2, 3), K, 0.5 + 0.1 * trial);
    std::vector<WeightInterval> box;
    for (int k = 0; k < K; ++k) box.push_back({ffd::test::uniform(rng, -1.0, 0.0), ffd::test::uniform(rng, 0.5, 1.5)});
    CertifyOptions opt;
    opt.max_boxes = 4000;
    const WeightBoxCertificate c = certify_weight_box(b.base, b.shapes, box, opt);
    INFO("trial " << trial << ": " << c.detail);
    if (c.verdict == Verdict::Fold) {
      ++fold;
      const ReferenceLattice ref = reference_pose(b.base, b.shapes, *c.fold_weights);
      // The polynomial's value: a fold on the box's boundary may round to just outside the closed cube.
      CHECK(ref.det_jacobian_local(ref.local(c.fold->point)) <= kFoldValue);
    }
    if (c.verdict != Verdict::Valid) continue;
    ++valid;
    // Poses at random and at the box's corners, det J on a grid of the closed cube.
    for (int p = 0; p < 40; ++p) {
      std::vector<double> w = random_pose(rng, box);
      if (p < (1 << K))
        for (int k = 0; k < K; ++k) w[k] = (p >> k) & 1 ? box[k].hi : box[k].lo;
      const ReferenceLattice ref = reference_pose(b.base, b.shapes, w);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          for (int k = 0; k < 6; ++k) {
            const double det = ref.det_jacobian_local(Vec3(i, j, k) / 5.0);
            REQUIRE(det > 0.0);
            REQUIRE(det >= c.min_det_lower_bound);
          }
    }
  }
  // The family reaches both answers, so the check above is not vacuous.
  CHECK(valid > 0);
  CHECK(fold > 0);
}

TEST_CASE("blend: a global blend with a weight box is not valid for the box", "[kernel][blend][certificate]") {
  Rng rng(1406);
  const Frame frame = ffd::test::random_frame(rng);
  const BernsteinLattice base = ffd::test::random_global_lattice(rng, frame, {2, 2, 2}, 0.05);
  const std::vector<BlendShape> shapes{
      shape_of(ffd::test::displaced_lattice(rng, frame, {2, 2, 2}, 0.1, ffd::test::uniform_layers(1)))};
  const BlendStage no_box(base, shapes, {0.5});
  CHECK(no_box.is_global());
  const BlendStage stage(base, shapes, {0.5}, std::vector<WeightInterval>{{0.0, 1.0}});
  CHECK(stage.is_global());
  const ValidityReport rep = stage.certify();
  CHECK(rep.verdict == Verdict::Undecided);
  CHECK_FALSE(rep.injective);
  CHECK(rep.detail.find("injectivity is proven at the weights only") != std::string::npos);
  // A local base whose shape moves a face: global only when a box of weights is asked for.
  const BernsteinLattice local_base = ffd::test::displaced_lattice(rng, frame, {2, 2, 2}, 0.1, ffd::test::uniform_layers(1));
  const std::vector<BlendShape> moving{shape_of(ffd::test::random_global_lattice(rng, frame, {2, 2, 2}, 0.05))};
  CHECK_FALSE(BlendStage(local_base, moving, {0.0}).is_global());
  CHECK(BlendStage(local_base, moving, {0.0}, std::vector<WeightInterval>{{0.0, 1.0}}).is_global());
}

TEST_CASE("blend: beyond kMaxWeightBoxShapes varying weights the box is undecided", "[kernel][blend][certificate]") {
  Rng rng(1407);
  const RandomBlend b = random_local_blend(rng, {2, 2, 2}, kMaxWeightBoxShapes + 1, 0.1);
  std::vector<WeightInterval> box(b.shapes.size(), WeightInterval{0.0, 1.0});
  const WeightBoxCertificate c = certify_weight_box(b.base, b.shapes, box);
  CHECK(c.verdict == Verdict::Undecided);
  CHECK(c.detail.find("at most") != std::string::npos);
  // Fixing one weight (lo = hi) brings the count back within the limit.
  box[0] = {0.3, 0.3};
  CHECK(certify_weight_box(b.base, b.shapes, box).verdict == Verdict::Valid);
}

TEST_CASE("blend: set_weights re-poses the lattice", "[kernel][blend]") {
  Rng rng(1408);
  const RandomBlend b = random_local_blend(rng, {2, 3, 2}, 2, 0.3);
  BlendStage stage(b.base, b.shapes, {0.0, 0.0});
  stage.set_weights({1.0, -0.5});
  const ReferenceLattice ref = reference_pose(b.base, b.shapes, {1.0, -0.5});
  const Vec3 x = b.base.frame().to_world(Vec3(0.3, 0.6, 0.45));
  CHECK((stage.map(x) - ref.map(x)).norm() <= kMapTol * ref.diameter());
  CHECK(stage.weights() == std::vector<double>{1.0, -0.5});
  CHECK_THROWS_AS(stage.set_weights({1.0}), InvalidArgument);
}

TEST_CASE("blend: malformed arguments are refused naming the entry", "[kernel][blend]") {
  Rng rng(1409);
  const RandomBlend b = random_local_blend(rng, {2, 2, 2}, 2, 0.1);
  auto message = [&](auto&& make) {
    try {
      make();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  std::vector<BlendShape> short_shape = b.shapes;
  short_shape[1].displacements.pop_back();
  CHECK(message([&] { BlendStage(b.base, short_shape, {0, 0}); }).find("shape 1 has 26 displacements, expected 27") !=
        std::string::npos);
  std::vector<BlendShape> nan_shape = b.shapes;
  nan_shape[0].displacements[4][1] = std::numeric_limits<double>::quiet_NaN();
  CHECK(message([&] { BlendStage(b.base, nan_shape, {0, 0}); }).find("displacement 4 is not finite") != std::string::npos);
  CHECK(message([&] { BlendStage(b.base, b.shapes, {0}); }).find("1 weights for 2 shapes") != std::string::npos);
  CHECK(message([&] { BlendStage(b.base, b.shapes, {0, std::numeric_limits<double>::infinity()}); })
            .find("weight 1 is not finite") != std::string::npos);
  CHECK(message([&] { BlendStage(b.base, b.shapes, {0, 0}, std::vector<WeightInterval>{{0, 1}}); })
            .find("1 intervals for 2 shapes") != std::string::npos);
  CHECK(message([&] { BlendStage(b.base, b.shapes, {0, 0}, std::vector<WeightInterval>{{0, 1}, {1, 0.5}}); })
            .find("interval 1 has lo 1 > hi 0.5") != std::string::npos);
}
