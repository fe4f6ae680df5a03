// Tests of the validity certificate (BernsteinStage::certify, docs/design.md §2) against dense sampling of the
// reference det J: it never says `valid` where a sample has det J <= 0, its proven lower bound is below
// every sample, folds are reported where det J really is <= 0 (checked at the reported point), a lattice
// constructed to fold is a fold at the constructed place, a bar bent to overlap itself is not valid, and
// local lattices with positive det J are valid by the rest-boundary rule.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::CertifyOptions;
using ffd::kernel::Degree;
using ffd::kernel::Frame;
using ffd::kernel::Mat3;
using ffd::kernel::ValidityReport;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// det J is dimensionless (1 at rest). The reference's cofactor det has rounding ~1e-15 ||J||^3; 1e-10 of
// the sampled ||J||^3 absorbs it with a wide margin while being far below any fold depth that matters.
constexpr double kDetRel = 1e-10;
// A fold deeper than this (det J <= -0.01 at a sample) must be *reported* as a fold, not left undecided:
// such a negative region is at least a few percent of the box wide, so midpoint subdivision reaches a
// corner inside it within a few levels.
constexpr double kClearFold = -1e-2;
// Sampled det J above this on a local lattice must certify valid: the coefficient hull converges to the
// range at O(h^2) under subdivision, so a margin of half the rest value is certified within a few levels
// (and dense samples of a degree <= 11 polynomial cannot hide a dip of that size).
constexpr double kClearlyPositive = 0.5;
// Reported fold points lie in the box up to rounding of the corner's stu -> world conversion.
constexpr double kStuSlack = 1e-9;
// A witness of non-injectivity: two points at least 1e-6 of the diameter apart (further than any two
// inverse-map solutions of one preimage) whose images agree to 1e-10 of the diameter (the inverse map's
// 1e-12 tolerance on both, with margin).
constexpr double kWitnessDistinctRel = 1e-6;
constexpr double kWitnessImageRel = 1e-10;

struct Sampled {
  double min_det = std::numeric_limits<double>::infinity();
  Vec3 argmin = Vec3::Zero();
  double scale = 1.0;  // max ||J||^3 over the samples
};

// det J of the reference on a grid (including faces, edges and corners) plus random points.
Sampled dense_sample(const ReferenceLattice& ref, int grid, int random, Rng& rng) {
  Sampled s;
  auto visit = [&](const Vec3& stu) {
    const Mat3 J = ref.local_derivatives(stu) * ref.inverse_axes;
    const double det = ffd::test::reference_det(J);
    s.scale = std::max(s.scale, std::pow(J.norm(), 3));
    if (det < s.min_det) {
      s.min_det = det;
      s.argmin = stu;
    }
  };
  for (int a = 0; a <= grid; ++a) {
    for (int b = 0; b <= grid; ++b) {
      for (int c = 0; c <= grid; ++c) visit(Vec3(a, b, c) / grid);
    }
  }
  for (int q = 0; q < random; ++q) visit(ffd::test::random_stu(rng));
  return s;
}

double det_tolerance(const Sampled& s) { return kDetRel * s.scale; }

// Checks every reported fold against the reference: inside the box, det J <= 0 there, and the reported
// value is the reference's value at the reported point.
void check_folds(const ValidityReport& rep, const ReferenceLattice& ref, double tol) {
  REQUIRE(!rep.folds.empty());
  REQUIRE(rep.min_det_found <= tol);
  for (const ffd::kernel::Fold& f : rep.folds) {
    const Vec3 stu = ref.local(f.point);
    INFO("fold at stu " << stu.transpose() << " reported det " << f.det);
    REQUIRE((stu.array() >= -kStuSlack).all());
    REQUIRE((stu.array() <= 1.0 + kStuSlack).all());
    const Vec3 clamped = stu.cwiseMax(0.0).cwiseMin(1.0);
    const double det_ref = ref.det_jacobian_local(clamped);
    INFO("reference det " << det_ref);
    REQUIRE(det_ref <= tol);
    REQUIRE(std::abs(f.det - det_ref) <= tol);
    REQUIRE(f.det <= tol);
  }
}

// A not_injective verdict must carry a genuine witness: two distinct points of the box whose reference
// images coincide (to the inverse map's tolerance).
void check_witness(const ValidityReport& rep, const ReferenceLattice& ref) {
  REQUIRE(rep.injectivity_witness.has_value());
  const double diam = ref.diameter();
  const Vec3 s1 = ref.local(rep.injectivity_witness->first);
  const Vec3 s2 = ref.local(rep.injectivity_witness->second);
  INFO("witness stu " << s1.transpose() << " and " << s2.transpose());
  REQUIRE((s1.array() >= -kStuSlack).all());
  REQUIRE((s1.array() <= 1.0 + kStuSlack).all());
  REQUIRE((s2.array() >= -kStuSlack).all());
  REQUIRE((s2.array() <= 1.0 + kStuSlack).all());
  REQUIRE((rep.injectivity_witness->first - rep.injectivity_witness->second).norm() > kWitnessDistinctRel * diam);
  REQUIRE((ref.map_local(s1) - ref.map_local(s2)).norm() <= kWitnessImageRel * diam);
}

// Soundness checks that hold for any verdict. When `bound_violation` is given, a lower bound above a
// sample is recorded there (with a description) instead of failing at once, so a population test can
// report how often it happens.
void check_sound(const ValidityReport& rep, const Sampled& s, const ReferenceLattice& ref,
                 std::string* bound_violation = nullptr) {
  const double tol = det_tolerance(s);
  INFO("verdict " << ffd::kernel::to_string(rep.verdict) << " rule '" << rep.rule << "' detail '" << rep.detail
                  << "' lower bound " << rep.min_det_lower_bound << " found " << rep.min_det_found
                  << " sampled min " << s.min_det << " at stu " << s.argmin.transpose());
  // A proven lower bound is below every true value.
  if (bound_violation != nullptr) {
    if (!(rep.min_det_lower_bound <= s.min_det + tol) && bound_violation->empty()) {
      std::ostringstream os;
      os << "verdict " << ffd::kernel::to_string(rep.verdict) << ", lower bound " << rep.min_det_lower_bound
         << " > sampled det " << s.min_det << " at stu " << s.argmin.transpose();
      *bound_violation = os.str();
    }
  } else {
    CHECK(rep.min_det_lower_bound <= s.min_det + tol);
  }
  if (std::isfinite(rep.min_det_found) && std::isfinite(rep.min_det_lower_bound)) {
    REQUIRE(rep.min_det_found >= rep.min_det_lower_bound - tol);
  }
  if (rep.verdict == Verdict::Valid) {
    REQUIRE(s.min_det > -tol);  // never valid where a sample has det J <= 0 ...
    REQUIRE(s.min_det > 0.0);
    REQUIRE(rep.min_det_lower_bound > 0.0);  // ... and valid means positivity was proven
    REQUIRE(rep.jacobian_positive);
    REQUIRE(rep.injective);
    REQUIRE(rep.folds.empty());
  }
  if (rep.jacobian_positive) REQUIRE(rep.min_det_lower_bound > 0.0);
  if (rep.verdict == Verdict::Fold) check_folds(rep, ref, tol);
  if (rep.verdict == Verdict::NotInjective) check_witness(rep, ref);
  if (s.min_det < kClearFold) REQUIRE(rep.verdict == Verdict::Fold);
}

}  // namespace

TEST_CASE("certificate: never valid where dense sampling finds det J <= 0, on 1200 random lattices",
          "[kernel][certificate]") {
  Rng rng(301);
  // FFD_CERT_RANDOM_LATTICES lowers the count for the sanitizer run (the same code, instrumented); the population
  // checks below scale with it.
  int kLattices = 1200;
  if (const char* env = std::getenv("FFD_CERT_RANDOM_LATTICES")) kLattices = std::max(60, std::atoi(env));
  int valid = 0, fold = 0, undecided = 0, other = 0, valid_global = 0, bound_violations = 0;
  std::string first_violation;
  double certify_seconds = 0.0, sample_seconds = 0.0;
  // A coarse witness search (3x3 boundary samples per face instead of 13x13): the default costs ~50 ms
  // per undecided global lattice and only changes undecided into not_injective; the soundness properties
  // checked here do not depend on it.
  CertifyOptions options;
  options.witness_samples = 2;
  const auto start = std::chrono::steady_clock::now();
  for (int trial = 0; trial < kLattices; ++trial) {
    const Degree d = ffd::test::random_degree(rng, 1, 4);
    // Displacements from 2% to 150% of a cell (log-uniform): valid, barely folded and badly folded lattices.
    const double fraction = 0.02 * std::pow(75.0, ffd::test::uniform(rng, 0.0, 1.0));
    const int kind = trial % 3;  // 0 global, 1 and 2 rest layers on every face
    const ffd::test::FaceLayers layers = ffd::test::uniform_layers(kind);
    const Frame frame = ffd::test::random_frame(rng);
    const BernsteinLattice lat = kind > 0 && ffd::test::rest_layers_feasible(d, layers)
                                     ? ffd::test::displaced_lattice(rng, frame, d, fraction, layers)
                                     : ffd::test::random_global_lattice(rng, frame, d, fraction);
    const ReferenceLattice ref(lat);
    const BernsteinStage stage(lat);
    const auto t0 = std::chrono::steady_clock::now();
    const ValidityReport rep = stage.certify(options);
    const auto t1 = std::chrono::steady_clock::now();
    const Sampled s = dense_sample(ref, 8, 200, rng);
    certify_seconds += std::chrono::duration<double>(t1 - t0).count();
    sample_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    INFO("trial " << trial << " degree " << d[0] << "," << d[1] << "," << d[2] << " fraction " << fraction
                  << (stage.is_global() ? " global" : " local"));
    std::string violation;
    check_sound(rep, s, ref, &violation);
    if (!violation.empty()) {
      if (bound_violations == 0) {
        std::ostringstream os;
        os << "trial " << trial << " degree " << d[0] << "," << d[1] << "," << d[2] << " fraction " << fraction
           << ": " << violation;
        first_violation = os.str();
      }
      ++bound_violations;
    }
    if (!stage.is_global() && s.min_det > kClearlyPositive) {
      INFO("rule " << rep.rule << " detail " << rep.detail);
      REQUIRE(rep.verdict == Verdict::Valid);
      REQUIRE(rep.rule.find("rest_boundary") != std::string::npos);
    }
    switch (rep.verdict) {
      case Verdict::Valid:
        ++valid;
        if (stage.is_global()) ++valid_global;
        break;
      case Verdict::Fold: ++fold; break;
      case Verdict::Undecided: ++undecided; break;
      default: ++other; break;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO("valid " << valid << " (global " << valid_global << ") fold " << fold << " undecided " << undecided
                << " other " << other << " in " << seconds << " s");
  {
    INFO("reports whose min_det_lower_bound exceeds a sampled det J: " << bound_violations << "; first: "
                                                                      << first_violation);
    CHECK(bound_violations == 0);
  }
  // The population must exercise both answers, or the soundness checks above test nothing.
  CHECK(valid >= 200 * kLattices / 1200);
  CHECK(fold >= 200 * kLattices / 1200);
  CHECK(valid_global >= 20 * kLattices / 1200);
  WARN("certificate population: valid " << valid << " (global " << valid_global << ") fold " << fold
                                        << " undecided " << undecided << " other " << other << ", " << seconds
                                        << " s (certify " << certify_seconds << " s, sampling " << sample_seconds
                                        << " s)");
}

TEST_CASE("certificate: a lattice constructed to fold is a fold at the constructed place", "[kernel][certificate]") {
  Rng rng(302);
  struct Case {
    Degree degree;
    int i_lo, i_hi;
    double push;
  };
  // Closed-form minima: (4,4,4) [1,2] push 6 -> det ~ -0.90 near s = 0.71; (5,3,3) [1,3] push 8 -> ~ -0.88
  // near s = 0.76; (3,3,3) [1,2] push 4 -> -1.25 on the face s = 1.
  const std::vector<Case> cases = {{{4, 4, 4}, 1, 2, 6.0}, {{5, 3, 3}, 1, 3, 8.0}, {{3, 3, 3}, 1, 2, 4.0}};
  for (const Case& c : cases) {
    for (int rep_frame = 0; rep_frame < 4; ++rep_frame) {
      const Frame frame = rep_frame == 0 ? Frame::axis_aligned(Vec3::Zero(), Vec3::Ones()) : ffd::test::random_frame(rng);
      const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, c.degree, c.i_lo, c.i_hi, c.push);
      const ReferenceLattice ref(folded.lattice);
      // Premise: the reference agrees with the closed form and the closed form folds; collect the stu
      // bounding box of the negative region on a fine grid.
      constexpr int kGrid = 40;
      Vec3 neg_lo = Vec3::Constant(2.0), neg_hi = Vec3::Constant(-1.0);
      double closed_min = std::numeric_limits<double>::infinity();
      for (int a = 0; a <= kGrid; ++a) {
        for (int b = 0; b <= kGrid; ++b) {
          for (int q = 0; q <= kGrid; ++q) {
            const Vec3 stu = Vec3(a, b, q) / kGrid;
            const double cf = folded.closed_form_det(stu);
            closed_min = std::min(closed_min, cf);
            if (cf <= 0.0) {
              neg_lo = neg_lo.cwiseMin(stu);
              neg_hi = neg_hi.cwiseMax(stu);
            }
            if ((a + b + q) % 7 == 0) REQUIRE(std::abs(ref.det_jacobian_local(stu) - cf) <= 1e-12);
          }
        }
      }
      REQUIRE(closed_min < -0.5);
      const BernsteinStage stage(folded.lattice);
      REQUIRE_FALSE(stage.is_global());
      const ValidityReport rep = stage.certify();
      const Sampled s = dense_sample(ref, 12, 0, rng);
      INFO("degree " << c.degree[0] << c.degree[1] << c.degree[2] << " frame " << rep_frame << " verdict "
                     << ffd::kernel::to_string(rep.verdict) << " rule " << rep.rule << " detail " << rep.detail);
      REQUIRE(rep.verdict == Verdict::Fold);
      check_sound(rep, s, ref);
      CHECK(rep.min_det_lower_bound <= closed_min + 1e-9);
      // Every fold lies where the constructed map has det J <= 0 (closed form), inside the negative
      // region's bounding box widened by one grid step: "at the constructed place".
      const double step = 1.0 / kGrid;
      for (const ffd::kernel::Fold& f : rep.folds) {
        const Vec3 stu = ref.local(f.point).cwiseMax(0.0).cwiseMin(1.0);
        INFO("fold stu " << stu.transpose() << " det " << f.det << "; negative region " << neg_lo.transpose()
                         << " .. " << neg_hi.transpose());
        REQUIRE(folded.closed_form_det(stu) <= 1e-12);
        REQUIRE(((stu - neg_lo).array() >= -step).all());
        REQUIRE(((neg_hi - stu).array() >= -step).all());
      }
    }
  }
}

TEST_CASE("certificate: a barely folded lattice is never valid", "[kernel][certificate]") {
  // Closed form det J = 1 - (9/16) push at (1, 1/2, 1/2) for degree 3 with the block [1,2] pushed: zero at
  // push = 16/9. A push 1e-9 beyond makes a tiny fold on the face s = 1 (det min ~ -1e-9).
  const Frame frame = Frame::axis_aligned(Vec3(-1.0, 0.0, 2.0), Vec3(1.0, 2.0, 3.0));
  const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {3, 3, 3}, 1, 2, 16.0 / 9.0 * (1.0 + 1e-9));
  REQUIRE(folded.closed_form_det(Vec3(1.0, 0.5, 0.5)) < 0.0);
  const ReferenceLattice ref(folded.lattice);
  REQUIRE(ref.det_jacobian_local(Vec3(1.0, 0.5, 0.5)) < 0.0);
  const BernsteinStage stage(folded.lattice);
  const ValidityReport rep = stage.certify();
  INFO("verdict " << ffd::kernel::to_string(rep.verdict) << " rule " << rep.rule << " detail " << rep.detail);
  REQUIRE(rep.verdict != Verdict::Valid);
  REQUIRE(rep.min_det_lower_bound <= 0.0);
  if (rep.verdict == Verdict::Fold) check_folds(rep, ref, 1e-12);
}

TEST_CASE("certificate: a global lattice bent so its image overlaps itself is not valid", "[kernel][certificate]") {
  const ffd::test::OverlappingBar bar = ffd::test::overlapping_bar();
  const ReferenceLattice ref(bar.lattice);
  // Premise: two distinct points of the box with the same image, and det J > 0 everywhere (so only an
  // injectivity rule can refuse it).
  const double diam = ref.diameter();
  REQUIRE((bar.preimage_a - bar.preimage_b).norm() > 0.5 * diam);
  REQUIRE((ref.map(bar.preimage_a) - bar.image).norm() <= 1e-12 * diam);
  REQUIRE((ref.map(bar.preimage_b) - bar.image).norm() <= 1e-12 * diam);
  Rng rng(303);
  const Sampled s = dense_sample(ref, 24, 2000, rng);
  REQUIRE(s.min_det > 0.0);

  const BernsteinStage stage(bar.lattice);
  REQUIRE(stage.is_global());
  const ValidityReport rep = stage.certify();
  INFO("verdict " << ffd::kernel::to_string(rep.verdict) << " rule " << rep.rule << " detail " << rep.detail);
  REQUIRE(rep.verdict != Verdict::Valid);
  REQUIRE_FALSE(rep.injective);
  check_sound(rep, s, ref);
  CHECK((rep.verdict == Verdict::NotInjective || rep.verdict == Verdict::Undecided));
  if (rep.verdict == Verdict::NotInjective) check_witness(rep, ref);
}

TEST_CASE("certificate: not_injective answers carry a genuine witness", "[kernel][certificate]") {
  // Global lattices with 15%-40% of a cell: det J mostly positive, the near-affine rule mostly fails. The
  // boundary-embedding rule decides nearly all of them, so it is switched off here to exercise the
  // two-preimage witness search that remains its fallback; random lattices like these are almost always
  // injective, so any not_injective answer must be backed by a real pair of points.
  Rng rng(306);
  int searched = 0;
  CertifyOptions options;
  options.boundary_embedding = false;
  for (int trial = 0; trial < 24; ++trial) {
    const BernsteinLattice lat = ffd::test::random_global_lattice(rng, ffd::test::random_frame(rng),
                                                                  ffd::test::random_degree(rng, 2, 3),
                                                                  ffd::test::uniform(rng, 0.15, 0.4));
    const ReferenceLattice ref(lat);
    const ValidityReport rep = BernsteinStage(lat).certify(options);
    const Sampled s = dense_sample(ref, 6, 50, rng);
    INFO("trial " << trial << " verdict " << ffd::kernel::to_string(rep.verdict) << " rule " << rep.rule);
    check_sound(rep, s, ref);
    if (rep.jacobian_positive && rep.rule.find("near_affine(failed)") != std::string::npos) ++searched;
  }
  CHECK(searched >= 5);  // premise: the witness search really ran
}

TEST_CASE("certificate: local lattices with positive det J are valid by the rest boundary", "[kernel][certificate]") {
  Rng rng(304);
  for (int trial = 0; trial < 60; ++trial) {
    const int layers = 1 + trial % 2;
    const Degree d = ffd::test::random_degree(rng, 2 * layers, 6);
    const Frame frame = ffd::test::random_frame(rng);
    const BernsteinLattice lat =
        ffd::test::displaced_lattice(rng, frame, d, ffd::test::uniform(rng, 0.05, 0.2), ffd::test::uniform_layers(layers));
    const ReferenceLattice ref(lat);
    const Sampled s = dense_sample(ref, 8, 100, rng);
    REQUIRE(s.min_det > kClearlyPositive);  // premise
    const BernsteinStage stage(lat);
    REQUIRE_FALSE(stage.is_global());
    const ValidityReport rep = stage.certify();
    INFO("trial " << trial << " degree " << d[0] << d[1] << d[2] << " rule " << rep.rule << " detail " << rep.detail);
    REQUIRE(rep.verdict == Verdict::Valid);
    REQUIRE(rep.rule.find("rest_boundary") != std::string::npos);
    check_sound(rep, s, ref);
    // All Bernstein coefficients of det J clearly positive: decided at the root, without subdivision.
    if (lat.det_jacobian_polynomial().min_coefficient() > 1e-3) CHECK(rep.boxes_examined == 1);
  }
  // The undeformed lattice: det J = 1 exactly, so the bound is 1 up to rounding.
  const BernsteinStage rest(BernsteinLattice(ffd::test::random_frame(rng), {3, 3, 3}));
  const ValidityReport rep = rest.certify();
  REQUIRE(rep.verdict == Verdict::Valid);
  CHECK(rep.min_det_lower_bound <= 1.0 + 1e-12);
  CHECK(rep.min_det_lower_bound >= 1.0 - 1e-9);
  CHECK(rep.boxes_examined == 1);
}

TEST_CASE("certificate: global lattices near an affine map are certified injective", "[kernel][certificate]") {
  Rng rng(305);
  int valid = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Degree d = ffd::test::random_degree(rng, 1, 4);
    BernsteinLattice lat(frame, d);
    if (trial % 2 == 0) {
      // Exactly affine with det A > 0: J A^-1 - I = 0.
      Mat3 A = Mat3::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) A(r, c) += ffd::test::uniform(rng, -0.3, 0.3);
      }
      lat = ffd::test::affine_lattice(frame, d, A, Vec3(1.0, -2.0, 0.5));
      REQUIRE(A.determinant() > 0.0);
    } else {
      lat = ffd::test::random_global_lattice(rng, frame, d, 0.02);
    }
    const ReferenceLattice ref(lat);
    const BernsteinStage stage(lat);
    REQUIRE(stage.is_global());
    const ValidityReport rep = stage.certify();
    const Sampled s = dense_sample(ref, 6, 50, rng);
    INFO("trial " << trial << " degree " << d[0] << d[1] << d[2] << " verdict " << ffd::kernel::to_string(rep.verdict)
                  << " rule " << rep.rule << " detail " << rep.detail);
    check_sound(rep, s, ref);
    if (trial % 2 == 0) REQUIRE(rep.verdict == Verdict::Valid);
    if (rep.verdict == Verdict::Valid) ++valid;
  }
  // 2% of a cell keeps J within a few percent of its affine part: the near-affine rule should decide
  // every one of these.
  CHECK(valid == 40);
}

TEST_CASE("certificate: an orientation-reversing affine lattice is a fold everywhere", "[kernel][certificate]") {
  const Frame frame = Frame::axis_aligned(Vec3::Zero(), Vec3(2.0, 1.0, 1.0));
  Mat3 mirror = Mat3::Identity();
  mirror(0, 0) = -1.0;
  const BernsteinLattice lat = ffd::test::affine_lattice(frame, {2, 2, 2}, mirror, Vec3(2.0, 0.0, 0.0));
  const ReferenceLattice ref(lat);
  const ValidityReport rep = BernsteinStage(lat).certify();
  REQUIRE(rep.verdict == Verdict::Fold);
  check_folds(rep, ref, 1e-12);
  for (const ffd::kernel::Fold& f : rep.folds) CHECK(std::abs(f.det + 1.0) <= 1e-12);
}

TEST_CASE("certificate: the lower bound is proven even when the box budget runs out", "[kernel][certificate]") {
  // The (4,4,4) constructed fold has det J ~ -0.90 near stu (0.71, 0.5, 0.5). With a tiny budget the answer
  // may be undecided or a fold, but min_det_lower_bound must still be below the true minimum: the boxes
  // left unexamined count with their coefficient minimum.
  const Frame frame = Frame::axis_aligned(Vec3::Zero(), Vec3::Ones());
  const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {4, 4, 4}, 1, 2, 6.0);
  double true_min = std::numeric_limits<double>::infinity();
  for (int a = 0; a <= 200; ++a) true_min = std::min(true_min, folded.closed_form_det(Vec3(a / 200.0, 0.5, 0.5)));
  REQUIRE(true_min < -0.9);
  const BernsteinStage stage(folded.lattice);
  for (long budget : {1L, 2L, 3L, 5L, 8L, 20000L}) {
    CertifyOptions options;
    options.max_boxes = budget;
    const ValidityReport rep = stage.certify(options);
    INFO("max_boxes " << budget << " verdict " << ffd::kernel::to_string(rep.verdict) << " lower bound "
                      << rep.min_det_lower_bound << " boxes " << rep.boxes_examined);
    CHECK(rep.verdict != Verdict::Valid);
    CHECK(rep.min_det_lower_bound <= true_min);
  }
}
