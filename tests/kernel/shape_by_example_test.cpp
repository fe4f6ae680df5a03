// Tests of the shape_by_example stage (ffd/kernel/stages/shape_by_example/shape_by_example.hpp,
// docs/stack-format.md "shape_by_example"): the cardinal bases against closed forms and against the naive reference
// (tests/support/reference_cardinal.hpp: normal equations and Gaussian elimination, the literal B-spline),
// interpolation at the examples and pseudo-examples, the partition of unity, the stage at an example equal to that
// example's lattice, the map against the naive lattice, the Jacobian against finite differences, the inverse round
// trip, the parameter-box certificate against closed forms and against dense sampling (never valid where det J <= 0),
// and the refused arguments.
#include "support/random_lattice.hpp"
#include "support/reference_cardinal.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

namespace {

using namespace ffd::kernel;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Interpolation and the partition of unity hold to rounding of an N x N solve with N <= 8.
constexpr double kBasisTol = 1e-12;
constexpr double kMapTol = 1e-12;
constexpr double kFdTol = 1e-6;
constexpr double kRoundTripTol = 1e-11;

std::vector<double> random_point(Rng& rng, int dim, double extent) {
  std::vector<double> p(dim);
  for (double& v : p) v = ffd::test::uniform(rng, -extent, extent);
  return p;
}

// `count` examples of one local frame, each displaced by up to `fraction` of a cell (one rest layer on every face).
std::vector<ShapeExample> random_examples(Rng& rng, const Frame& frame, const Degree& d, int dim, int count,
                                          double fraction) {
  std::vector<ShapeExample> out;
  for (int e = 0; e < count; ++e) {
    const BernsteinLattice l = ffd::test::displaced_lattice(rng, frame, d, fraction, ffd::test::uniform_layers(1));
    out.push_back({"e" + std::to_string(e), random_point(rng, dim, 2.0), l.control_points()});
  }
  return out;
}

double min_det_sampled(const BernsteinLattice& l, int n) {
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k)
        m = std::min(m, l.jacobian(l.frame().to_world(Vec3(i, j, k) / n)).determinant());
  return m;
}

}  // namespace

TEST_CASE("shape_by_example: the radial profile is the cubic B-spline, b(0) = 1, support [0, 1]", "[kernel][sbe]") {
  for (int s = 0; s <= 100; ++s) {
    const double u = s / 80.0;
    CHECK(radial_bspline(u) == Approx(ffd::test::reference_cubic_bspline(2.0 * u) * 1.5).margin(1e-15));
  }
  CHECK(radial_bspline(0.0) == 1.0);
  CHECK(radial_bspline(0.5) == 0.25);
  CHECK(radial_bspline(1.0) == 0.0);
}

TEST_CASE("shape_by_example: two examples on a line give the linear bases 1 - p and p", "[kernel][sbe]") {
  // The linear fit is exact at both examples, so the radial part is zero: w_0 = (1 - p), w_1 = p everywhere.
  const CardinalBases b(std::vector<std::vector<double>>{{0.0}, {1.0}});
  for (double p : {-0.5, 0.0, 0.25, 0.6, 1.0, 2.0}) {
    const std::vector<double> w = b.weights({p});
    CHECK(w[0] == Approx(1.0 - p).margin(1e-15));
    CHECK(w[1] == Approx(p).margin(1e-15));
  }
  // Scaled parameters (degrees): the same bases in p / 90.
  const CardinalBases deg(std::vector<std::vector<double>>{{0.0}, {90.0}});
  CHECK(deg.weights({45.0})[1] == Approx(0.5).margin(1e-15));
}

TEST_CASE("shape_by_example: interpolation is exact at the examples and pseudo-examples, and the bases sum to 1",
          "[kernel][sbe]") {
  Rng rng(1701);
  for (int trial = 0; trial < 24; ++trial) {
    const int dim = 1 + trial % 3;
    const int n = dim + 2 + trial % 4;
    std::vector<std::vector<double>> ex;
    for (int e = 0; e < n; ++e) ex.push_back(random_point(rng, dim, 3.0));
    std::vector<PseudoExample> pseudo;
    for (int k = 0; k < trial % 3; ++k) {
      PseudoExample ps{random_point(rng, dim, 3.0), std::vector<double>(n, 0.0)};
      double sum = 0.0;
      for (int i = 0; i + 1 < n; ++i) sum += ps.weights[i] = ffd::test::uniform(rng, -0.3, 0.8);
      ps.weights[n - 1] = 1.0 - sum;
      pseudo.push_back(ps);
    }
    const CardinalBases b(ex, pseudo);
    for (int j = 0; j < n; ++j) {
      const std::vector<double> w = b.weights(ex[j]);
      for (int i = 0; i < n; ++i) CHECK(w[i] == Approx(i == j ? 1.0 : 0.0).margin(kBasisTol));
    }
    for (const PseudoExample& ps : pseudo) {
      const std::vector<double> w = b.weights(ps.at);
      for (int i = 0; i < n; ++i) CHECK(w[i] == Approx(ps.weights[i]).margin(kBasisTol));
    }
    // Against the naive reference (normal equations + Gaussian elimination), and the partition of unity.
    std::vector<std::vector<double>> pat, pw;
    for (const PseudoExample& ps : pseudo) {
      pat.push_back(ps.at);
      pw.push_back(ps.weights);
    }
    const ffd::test::ReferenceCardinal ref(ex, pat, pw);
    for (int s = 0; s < 30; ++s) {
      const std::vector<double> p = random_point(rng, dim, 4.0);
      const std::vector<double> w = b.weights(p), wr = ref.weights(p);
      double sum = 0.0;
      for (int i = 0; i < n; ++i) {
        CHECK(w[i] == Approx(wr[i]).margin(1e-9));
        sum += w[i];
      }
      CHECK(sum == Approx(1.0).margin(kBasisTol));
    }
  }
}

TEST_CASE("shape_by_example: a pseudo-example changes the bases as prescribed", "[kernel][sbe]") {
  // Three examples on a line; without a pseudo-example the bases at 0.5 are what the fit gives. A pseudo-example
  // there prescribes (0.1, 0.2, 0.7); far from it (outside its B-spline's support) the radial part is unchanged
  // only in the sense of the new fit, so we check the prescription, interpolation and locality of the change.
  const std::vector<std::vector<double>> ex{{0.0}, {1.0}, {3.0}};
  const CardinalBases plain(ex);
  const CardinalBases shaped(ex, {PseudoExample{{0.5}, {0.1, 0.2, 0.7}}});
  const std::vector<double> before = plain.weights({0.5}), after = shaped.weights({0.5});
  CHECK(after[0] == Approx(0.1).margin(kBasisTol));
  CHECK(after[1] == Approx(0.2).margin(kBasisTol));
  CHECK(after[2] == Approx(0.7).margin(kBasisTol));
  CHECK(std::abs(before[2] - 0.7) > 0.1);  // it did change them
  for (int j = 0; j < 3; ++j) {
    const std::vector<double> w = shaped.weights(ex[j]);
    for (int i = 0; i < 3; ++i) CHECK(w[i] == Approx(i == j ? 1.0 : 0.0).margin(kBasisTol));
  }
  CHECK(shaped.radius(3) == Approx(1.0));  // twice the distance 0.5 to the nearest centre
}

TEST_CASE("shape_by_example: weight bounds over a parameter box contain every sampled value", "[kernel][sbe]") {
  Rng rng(1702);
  for (int trial = 0; trial < 20; ++trial) {
    const int dim = 1 + trial % 2;
    std::vector<std::vector<double>> ex;
    for (int e = 0; e < 4; ++e) ex.push_back(random_point(rng, dim, 2.0));
    const CardinalBases b(ex);
    std::vector<WeightInterval> box(dim);
    for (WeightInterval& iv : box) {
      const double c = ffd::test::uniform(rng, -2.0, 2.0), h = ffd::test::uniform(rng, 0.01, 1.5);
      iv = {c - h, c + h};
    }
    const std::vector<WeightInterval> w = b.weight_bounds(box);
    for (int s = 0; s < 200; ++s) {
      std::vector<double> p(dim);
      for (int d = 0; d < dim; ++d) p[d] = ffd::test::uniform(rng, box[d].lo, box[d].hi);
      const std::vector<double> v = b.weights(p);
      for (int i = 0; i < 4; ++i) {
        CHECK(v[i] >= w[i].lo);
        CHECK(v[i] <= w[i].hi);
      }
    }
  }
}

TEST_CASE("shape_by_example: the stage at an example is that example's lattice, map, Jacobian, inverse",
          "[kernel][sbe]") {
  Rng rng(1703);
  const Frame frame = ffd::test::random_frame(rng);
  const Degree d{3, 2, 2};
  const std::vector<ShapeExample> ex = random_examples(rng, frame, d, 2, 4, 0.25);
  for (std::size_t e = 0; e < ex.size(); ++e) {
    const ShapeByExampleStage stage(frame, d, {"a", "b"}, ex, {}, ex[e].at);
    const std::vector<Vec3>& got = stage.posed().lattice().control_points();
    for (std::size_t p = 0; p < got.size(); ++p) CHECK((got[p] - ex[e].control_points[p]).norm() <= 1e-12 * stage.diameter());
  }
  // Between the examples: the naive lattice of sum_i w_i P_i with the reference's weights.
  ShapeByExampleStage stage(frame, d, {"a", "b"}, ex, {}, {0.3, -0.2}, std::nullopt, "between");
  std::vector<std::vector<double>> pts;
  for (const ShapeExample& e : ex) pts.push_back(e.at);
  const std::vector<double> w = ffd::test::ReferenceCardinal(pts).weights({0.3, -0.2});
  std::vector<Vec3> net(ex[0].control_points.size(), Vec3::Zero());
  for (std::size_t p = 0; p < net.size(); ++p)
    for (std::size_t i = 0; i < ex.size(); ++i) net[p] += w[i] * ex[i].control_points[p];
  const ReferenceLattice ref(frame.origin(), frame.axes(), d, net);
  for (int s = 0; s < 40; ++s) {
    const Vec3 x = s % 4 == 0 ? ffd::test::random_point_outside_box(rng, frame) : ffd::test::random_point_in_box(rng, frame);
    CHECK((stage.map(x) - ref.map(x)).norm() <= 1e-9 * ref.diameter());
  }
  const double h = 1e-5 * stage.diameter();
  for (int s = 0; s < 20; ++s) {
    const Vec3 x = frame.to_world(Vec3::Constant(0.1) + 0.8 * ffd::test::random_stu(rng));
    Mat3 fd;
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = h;
      fd.col(c) = (stage.map(x + e) - stage.map(x - e)) / (2 * h);
    }
    CHECK((stage.jacobian(x) - fd).norm() <= kFdTol * std::max(1.0, fd.norm()));
    const InverseResult r = stage.inverse(stage.map(x));
    REQUIRE(r.ok());
    CHECK((r.point - x).norm() <= kRoundTripTol * stage.diameter());
  }
  // set_at re-poses.
  stage.set_at(ex[1].at);
  CHECK((stage.posed().lattice().control_points()[5] - ex[1].control_points[5]).norm() <= 1e-12 * stage.diameter());
}

TEST_CASE("shape_by_example: the parameter box against a closed form", "[kernel][sbe][certificate]") {
  // Unit cube, degree (1,1,1) with the x = 1 face pushed back by c: along the two-example line the x-extent is
  // 1 - c p, so det J = 1 - c p over the whole box. With c = 2 it folds at p = 1/2: valid on [0, 0.45], fold on
  // [0, 1] with the fold at or after 1/2.
  const Frame frame(Vec3::Zero(), Mat3::Identity());
  const Degree d{1, 1, 1};
  const BernsteinLattice rest(frame, d);
  std::vector<Vec3> pushed = rest.control_points();
  for (int j = 0; j <= 1; ++j)
    for (int k = 0; k <= 1; ++k) pushed[rest.index(1, j, k)].x() -= 2.0;
  const std::vector<ShapeExample> ex{{"rest", {0.0}, rest.control_points()}, {"pushed", {1.0}, pushed}};
  const ShapeByExampleStage stage(frame, d, {"p"}, ex, {}, {0.2});
  const ParameterBoxCertificate ok = certify_parameter_box(stage, {{0.0, 0.45}});
  CHECK(ok.verdict == Verdict::Valid);
  CHECK(ok.min_det_lower_bound <= 1.0 - 2.0 * 0.45 + 1e-12);
  CHECK(ok.min_det_lower_bound > 0.0);
  const ParameterBoxCertificate bad = certify_parameter_box(stage, {{0.0, 1.0}});
  REQUIRE(bad.verdict == Verdict::Fold);
  REQUIRE(bad.fold_at);
  CHECK((*bad.fold_at)[0] >= 0.5 - 1e-12);
  CHECK(stage.lattice_at(*bad.fold_at).jacobian(bad.fold->point).determinant() <= 0.0);
  // Through the stage's certify: the box and the lattice at `at`, combined.
  const ShapeByExampleStage boxed(frame, d, {"p"}, ex, {}, {0.2}, std::vector<WeightInterval>{{0.0, 1.0}});
  CHECK(boxed.certify().verdict == Verdict::Fold);
  CHECK(ShapeByExampleStage(frame, d, {"p"}, ex, {}, {0.2}, std::vector<WeightInterval>{{0.0, 0.45}}).certify().verdict ==
        Verdict::Undecided);  // pushes a face: global, injectivity only at `at`
}

TEST_CASE("shape_by_example: the parameter-box certificate never says valid where sampling finds det J <= 0",
          "[kernel][sbe][certificate]") {
  Rng rng(1704);
  int valid = 0, fold = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Degree d = ffd::test::random_degree(rng, 1, 3);
    const std::vector<ShapeExample> ex = random_examples(rng, frame, d, 1, 2 + trial % 3, 0.3 + 0.5 * (trial % 4));
    const ShapeByExampleStage stage(frame, d, {"p"}, ex, {}, {0.0});
    const double c = ffd::test::uniform(rng, -2.0, 2.0), h = ffd::test::uniform(rng, 0.1, 1.5);
    CertifyOptions o;
    o.max_boxes = 4000;
    const ParameterBoxCertificate cert = certify_parameter_box(stage, {{c - h, c + h}}, o);
    double sampled = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= 16; ++s) sampled = std::min(sampled, min_det_sampled(stage.lattice_at({c - h + 2 * h * s / 16}), 6));
    if (cert.verdict == Verdict::Valid) {
      ++valid;
      CHECK(sampled > 0.0);
      CHECK(cert.min_det_lower_bound <= sampled * (1 + 1e-12));
    }
    if (cert.verdict == Verdict::Fold) {
      ++fold;
      CHECK(stage.lattice_at(*cert.fold_at).jacobian(cert.fold->point).determinant() <= 0.0);
    }
  }
  CHECK(valid > 0);
  CHECK(fold > 0);
}

TEST_CASE("shape_by_example: refused arguments name the entry", "[kernel][sbe]") {
  const Frame frame(Vec3::Zero(), Mat3::Identity());
  const Degree d{1, 1, 1};
  const BernsteinLattice rest(frame, d);
  const ShapeExample a{"a", {0.0}, rest.control_points()}, b{"b", {1.0}, rest.control_points()};
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p"}, {a, ShapeExample{"c", {0.0}, rest.control_points()}}, {}, {0.0}),
                    Catch::Contains("example 0 and example 1 are at the same point"));
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p"}, {a, b}, {PseudoExample{{0.5}, {0.5, 0.6}}}, {0.0}),
                    Catch::Contains("pseudo-example 0's weights sum to 1.1"));
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p", "p"}, {a, b}, {}, {0.0, 0.0}), Catch::Contains("named twice"));
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p"}, {a, b}, {}, {0.0, 1.0}), Catch::Contains("2 parameters, expected 1"));
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p"}, {a, b}, {}, {0.0}, std::vector<WeightInterval>{{1.0, 0.0}}),
                    Catch::Contains("lo 1 > hi 0"));
  // A dense radial system of more than 512 centres is refused before it is built.
  std::vector<std::vector<double>> many;
  for (int e = 0; e < 513; ++e) many.push_back({static_cast<double>(e)});
  CHECK_THROWS_WITH(CardinalBases(many), Catch::Contains("at most 512 together"));
  ShapeExample short_net = b;
  short_net.control_points.pop_back();
  CHECK_THROWS_WITH(ShapeByExampleStage(frame, d, {"p"}, {a, short_net}, {}, {0.0}),
                    Catch::Contains("example 1 has 7 control points, expected 8"));
}
