// Tests of DeformationStack (kernel/stack.hpp) against stage-by-stage application of the naive reference:
// composition (single, batch double/float), the chain-rule Jacobian vs the product of reference Jacobians
// and vs central differences of the composed reference, the reverse-order inverse round trip, the combined
// certificate (worst stage wins) and value semantics of copies.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::InverseResult;
using ffd::kernel::InverseStatus;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Composition of three stages: each stage's map error (1e-13 of the coordinate scale, see lattice_test)
// is carried through the later stages' Jacobians (|J| <= ~2 here): 1e-12 of the scale.
constexpr double kComposeRel = 1e-12;
// Float path: the float budget of lattice_test (5e-6) times the same propagation factor.
constexpr double kComposeFloatRel = 2e-5;
// Chain rule vs the product of reference Jacobians (each 1e-12 relative, see lattice_test): 1e-11.
constexpr double kChainRel = 1e-11;
// Central differences of the composed reference, step 1e-5 of the diameter, points kept 1e-3 (stu) from
// every stage's faces so each stage is smooth across the stencil: truncation and rounding <= 1e-8.
constexpr double kFdStepRel = 1e-5;
constexpr double kFdRel = 1e-6;
constexpr double kFaceKeepOut = 1e-3;
// Stack inverse: each stage meets 1e-12 of its diameter; the earlier stages' errors are amplified by the
// later Jacobians: 1e-11 of the largest diameter for the residual, 1e-9 for the point (conditioning).
constexpr double kStackResidualRel = 1e-11;
constexpr double kStackPointRel = 1e-9;

struct TestStack {
  DeformationStack stack;
  std::vector<ReferenceLattice> refs;
  Frame outer;  // frame of the global stage: test points are drawn inside it
  double scale = 1.0;
  double diameter = 1.0;
};

double coordinate_scale(const BernsteinLattice& lat) {
  double s = lat.frame().origin().norm();
  for (const Vec3& p : lat.control_points()) s = std::max(s, p.norm());
  return s + lat.diameter();
}

// Three stages: a C1 local lattice, a global lattice whose box holds the first box in its middle half,
// and a second C1 local lattice overlapping part of the first one's box. All certify valid.
TestStack make_stack(Rng& rng) {
  for (;;) {
    TestStack ts;
    const Frame f1 = ffd::test::random_frame(rng);
    const BernsteinLattice l1 = ffd::test::displaced_lattice(rng, f1, ffd::test::random_degree(rng, 4, 5), 0.25,
                                                             ffd::test::uniform_layers(2));
    const Vec3 centre = f1.to_world(Vec3::Constant(0.5));
    const Frame f2(centre - f1.axes() * Vec3::Constant(1.0), 2.0 * f1.axes());
    const BernsteinLattice l2 = ffd::test::random_global_lattice(rng, f2, ffd::test::random_degree(rng, 2, 3), 0.03);
    const Frame f3(f1.origin() + 0.5 * f1.axes().col(0) + 0.3 * f1.axes().col(1), f1.axes() * 0.9);
    const BernsteinLattice l3 = ffd::test::displaced_lattice(rng, f3, ffd::test::random_degree(rng, 4, 5), 0.25,
                                                             ffd::test::uniform_layers(2));
    bool valid = true;
    for (const BernsteinLattice* l : {&l1, &l2, &l3}) {
      valid = valid && BernsteinStage(*l).certify().verdict == Verdict::Valid;
    }
    if (!valid) continue;
    ts.stack.push_back(std::make_unique<BernsteinStage>(l1, "first"));
    ts.stack.push_back(std::make_unique<BernsteinStage>(l2, "global"));
    ts.stack.push_back(std::make_unique<BernsteinStage>(l3, "third"));
    ts.refs = {ReferenceLattice(l1), ReferenceLattice(l2), ReferenceLattice(l3)};
    ts.outer = f2;
    ts.scale = std::max({coordinate_scale(l1), coordinate_scale(l2), coordinate_scale(l3)});
    ts.diameter = std::max({l1.diameter(), l2.diameter(), l3.diameter()});
    return ts;
  }
}

Vec3 compose(const std::vector<ReferenceLattice>& refs, const Vec3& x) {
  Vec3 y = x;
  for (const ReferenceLattice& r : refs) y = r.map(y);
  return y;
}

// Product of the reference Jacobians at the intermediate points, last stage on the left.
Mat3 chain(const std::vector<ReferenceLattice>& refs, const Vec3& x) {
  Mat3 J = Mat3::Identity();
  Vec3 y = x;
  for (const ReferenceLattice& r : refs) {
    J = r.jacobian(y) * J;
    y = r.map(y);
  }
  return J;
}

// True when every intermediate point is at least `gap` (stu) away from its stage's faces.
bool away_from_faces(const std::vector<ReferenceLattice>& refs, const Vec3& x, double gap) {
  Vec3 y = x;
  for (const ReferenceLattice& r : refs) {
    const Vec3 stu = r.local(y);
    for (int a = 0; a < 3; ++a) {
      if (std::abs(stu[a]) < gap || std::abs(stu[a] - 1.0) < gap) return false;
    }
    y = r.map(y);
  }
  return true;
}

Vec3 point_in(Rng& rng, const Frame& frame, double margin) {
  return frame.to_world(Vec3(ffd::test::uniform(rng, margin, 1.0 - margin), ffd::test::uniform(rng, margin, 1.0 - margin),
                             ffd::test::uniform(rng, margin, 1.0 - margin)));
}

struct Failures {
  long count = 0;
  std::string first;
  void add(bool ok, const std::string& what) {
    if (ok) return;
    if (count++ == 0) first = what;
  }
};

}  // namespace

TEST_CASE("stack: composition equals applying the stages one by one", "[kernel][stack]") {
  Rng rng(501);
  for (int trial = 0; trial < 6; ++trial) {
    const TestStack ts = make_stack(rng);
    REQUIRE(ts.stack.size() == 3);
    REQUIRE(ts.stack.stage(1).is_global());
    constexpr std::size_t n = 3001;
    std::vector<Vec3> xs(n);
    std::vector<double> in(3 * n), out(3 * n), alias(3 * n);
    std::vector<float> in_f(3 * n), out_f(3 * n);
    for (std::size_t q = 0; q < n; ++q) {
      xs[q] = point_in(rng, ts.outer, 0.02);
      for (int c = 0; c < 3; ++c) {
        in[3 * q + c] = alias[3 * q + c] = xs[q][c];
        in_f[3 * q + c] = static_cast<float>(xs[q][c]);
      }
    }
    ts.stack.map(in.data(), out.data(), n);
    ts.stack.map(alias.data(), alias.data(), n);
    ts.stack.map(in_f.data(), out_f.data(), n);
    Failures failures;
    int moved_by_first = 0, moved_by_third = 0;
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3 expected = compose(ts.refs, xs[q]);
      std::ostringstream where;
      where << "point " << q << " x " << xs[q].transpose();
      const double tol = kComposeRel * ts.scale;
      failures.add((ts.stack.map(xs[q]) - expected).norm() <= tol, "single: " + where.str());
      failures.add((Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]) - expected).norm() <= tol, "batch: " + where.str());
      failures.add((Vec3(alias[3 * q], alias[3 * q + 1], alias[3 * q + 2]) - expected).norm() <= tol,
                   "in-place batch: " + where.str());
      const Vec3 xf(in_f[3 * q], in_f[3 * q + 1], in_f[3 * q + 2]);
      failures.add((Vec3(out_f[3 * q], out_f[3 * q + 1], out_f[3 * q + 2]) - compose(ts.refs, xf)).norm() <=
                       kComposeFloatRel * ts.scale,
                   "float batch: " + where.str());
      // The stack applies stage 1 first: compare with the stage objects too.
      Vec3 y = xs[q];
      for (std::size_t s = 0; s < ts.stack.size(); ++s) y = ts.stack.stage(s).map(y);
      failures.add((y - expected).norm() <= tol, "stage by stage: " + where.str());
      if (ReferenceLattice::inside(ts.refs[0].local(xs[q]))) ++moved_by_first;
      if (ReferenceLattice::inside(ts.refs[2].local(ts.refs[1].map(ts.refs[0].map(xs[q]))))) ++moved_by_third;
    }
    INFO("trial " << trial << ": " << failures.count << " failures; first: " << failures.first);
    REQUIRE(failures.count == 0);
    // Premise: the points exercise both local stages, not just the global one.
    CHECK(moved_by_first > 100);
    CHECK(moved_by_third > 100);
  }
}

TEST_CASE("stack: chain-rule Jacobian matches the reference product and central differences", "[kernel][stack]") {
  Rng rng(502);
  for (int trial = 0; trial < 6; ++trial) {
    const TestStack ts = make_stack(rng);
    const double h = kFdStepRel * ts.diameter;
    int tested = 0;
    for (int q = 0; q < 400; ++q) {
      const Vec3 x = point_in(rng, ts.outer, 0.05);
      if (!away_from_faces(ts.refs, x, kFaceKeepOut)) continue;
      ++tested;
      const Mat3 expected = chain(ts.refs, x);
      const Mat3 J = ts.stack.jacobian(x);
      Vec3 y;
      Mat3 J2;
      ts.stack.map_and_jacobian(x, y, J2);
      INFO("trial " << trial << " x " << x.transpose());
      REQUIRE((J - expected).norm() <= kChainRel * (expected.norm() + 1.0) * 10.0);
      REQUIRE((J2 - expected).norm() <= kChainRel * (expected.norm() + 1.0) * 10.0);
      REQUIRE((y - compose(ts.refs, x)).norm() <= kComposeRel * ts.scale);
      Mat3 fd;
      for (int c = 0; c < 3; ++c) {
        Vec3 e = Vec3::Zero();
        e[c] = h;
        fd.col(c) = (compose(ts.refs, x + e) - compose(ts.refs, x - e)) / (2.0 * h);
      }
      REQUIRE((J - fd).norm() <= kFdRel * (expected.norm() + 1.0) * 10.0);
    }
    CHECK(tested > 100);
  }
}

TEST_CASE("stack: inverse applies the stage inverses in reverse order", "[kernel][stack]") {
  Rng rng(503);
  for (int trial = 0; trial < 4; ++trial) {
    const TestStack ts = make_stack(rng);
    constexpr std::size_t n = 5000;
    std::vector<Vec3> xs(n);
    std::vector<double> y(3 * n), x_hat(3 * n);
    std::vector<InverseStatus> status(n, InverseStatus::Failed);
    for (std::size_t q = 0; q < n; ++q) {
      xs[q] = point_in(rng, ts.outer, 0.02);
      const Vec3 yq = compose(ts.refs, xs[q]);
      for (int c = 0; c < 3; ++c) y[3 * q + c] = yq[c];
    }
    ts.stack.inverse(y.data(), x_hat.data(), status.data(), n);
    Failures failures;
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3 yq(y[3 * q], y[3 * q + 1], y[3 * q + 2]);
      const InverseResult r = ts.stack.inverse(yq);
      const Vec3 xb(x_hat[3 * q], x_hat[3 * q + 1], x_hat[3 * q + 2]);
      std::ostringstream where;
      where << "point " << q << " x " << xs[q].transpose() << " single " << r.point.transpose() << " status "
            << static_cast<int>(r.status) << " batch " << xb.transpose() << " status " << static_cast<int>(status[q]);
      failures.add(r.ok(), "single not ok: " + where.str());
      failures.add((compose(ts.refs, r.point) - yq).norm() <= kStackResidualRel * ts.diameter,
                   "single residual: " + where.str());
      failures.add((r.point - xs[q]).norm() <= kStackPointRel * ts.diameter, "single point: " + where.str());
      failures.add(status[q] == InverseStatus::Converged || status[q] == InverseStatus::Identity,
                   "batch status: " + where.str());
      failures.add((xb - xs[q]).norm() <= kStackPointRel * ts.diameter, "batch point: " + where.str());
    }
    INFO("trial " << trial << ": " << failures.count << " failures; first: " << failures.first);
    REQUIRE(failures.count == 0);

    // Far outside every box and the global stage's image: no preimage.
    const Vec3 far = ts.outer.to_world(Vec3(5.0, -4.0, 6.0));
    const InverseResult r = ts.stack.inverse(far);
    CHECK(r.status == InverseStatus::NoPreimage);
    CHECK_FALSE(r.ok());
    double out[3];
    InverseStatus s = InverseStatus::Converged;
    ts.stack.inverse(far.data(), out, &s, 1);
    CHECK(s == InverseStatus::NoPreimage);
    CHECK(std::isnan(out[0]));
  }
}

TEST_CASE("stack: certificate reports every stage and the worst verdict", "[kernel][stack]") {
  Rng rng(504);
  TestStack ts = make_stack(rng);
  const ffd::kernel::StackReport valid = ts.stack.certify();
  REQUIRE(valid.stages.size() == 3);
  CHECK(valid.verdict == Verdict::Valid);
  for (std::size_t s = 0; s < 3; ++s) CHECK(valid.stages[s].verdict == ts.stack.stage(s).certify().verdict);

  // Append a stage constructed to fold: the stack is a fold, the other stages stay valid.
  const ffd::test::FoldedLattice folded =
      ffd::test::folded_lattice(ffd::test::random_frame(rng), {4, 4, 4}, 1, 2, 6.0);
  ts.stack.push_back(std::make_unique<BernsteinStage>(folded.lattice, "folded"));
  const ffd::kernel::StackReport bad = ts.stack.certify();
  REQUIRE(bad.stages.size() == 4);
  CHECK(bad.verdict == Verdict::Fold);
  CHECK(bad.stages[3].verdict == Verdict::Fold);
  for (std::size_t s = 0; s < 3; ++s) CHECK(bad.stages[s].verdict == Verdict::Valid);

  // worse() orders by severity.
  CHECK(ffd::kernel::worse(Verdict::Valid, Verdict::Undecided) == Verdict::Undecided);
  CHECK(ffd::kernel::worse(Verdict::Fold, Verdict::NotInjective) == Verdict::Fold);
  CHECK(ffd::kernel::worse(Verdict::Valid, Verdict::Valid) == Verdict::Valid);
  CHECK(ffd::kernel::to_string(Verdict::NotInjective) == "not_injective");
  CHECK(ffd::kernel::to_string(Verdict::SolidOutsideLattice) == "solid_outside_lattice");
}

TEST_CASE("stack: copies are independent and an empty stack is the identity", "[kernel][stack]") {
  Rng rng(505);
  const TestStack ts = make_stack(rng);
  DeformationStack copy = ts.stack;
  REQUIRE(copy.size() == 3);
  const Vec3 x = point_in(rng, ts.outer, 0.3);
  const Vec3 before = ts.stack.map(x);
  CHECK(copy.map(x) == before);
  // Replace the global stage of the copy: the original is unchanged.
  auto* stage = dynamic_cast<BernsteinStage*>(&copy.stage(1));
  REQUIRE(stage != nullptr);
  stage->set_lattice(BernsteinLattice(stage->lattice().frame(), {2, 2, 2}));
  CHECK(ts.stack.map(x) == before);
  const Vec3 expected = ts.refs[2].map(ts.refs[0].map(x));  // middle stage now the identity
  CHECK((copy.map(x) - expected).norm() <= kComposeRel * ts.scale);
  DeformationStack assigned;
  assigned = ts.stack;
  CHECK(assigned.map(x) == before);
  CHECK(assigned.stage(0).name() == "first");

  const DeformationStack empty;
  CHECK(empty.empty());
  CHECK(empty.map(x) == x);
  CHECK(empty.jacobian(x) == Mat3::Identity());
  const InverseResult r = empty.inverse(x);
  CHECK(r.ok());
  CHECK(r.point == x);
  CHECK(empty.certify().verdict == Verdict::Valid);
  CHECK(empty.units() == "mm");
}
