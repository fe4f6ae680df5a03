// The certificate family (docs/certificates.md): the edits CAD users make with one global lattice. Bends from
// 45 to 330 degrees, twists to 720 degrees and S-bends must come back `valid`; bends past a full turn
// `not_injective` with a genuine witness; random global lattices at several amplitudes must never be `valid`
// where dense sampling finds det J <= 0 or where the inverse map's subdivision search (independent code) finds
// two preimages of one point. The decided fraction of the random family, with and without the
// boundary-embedding rule, is printed for the closing table (FFD_CERT_FAMILY_LATTICES sets the population).
#include "support/bent_lattices.hpp"
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::CertifyOptions;
using ffd::kernel::ValidityReport;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// Each case of the family must be decided within this (the bound on 2 cores; the cases take
// milliseconds, so a loaded machine still passes).
// The instrumented builds (sanitizers at -O1) are about ten times slower: the bound is a Release property.
#ifdef FFD_INSTRUMENTED_BUILD
constexpr double kCaseSeconds = 10.0;
#else
constexpr double kCaseSeconds = 1.0;
#endif
// A witness: two points at least this far apart (relative to the diameter) whose reference images agree to
// kWitnessImageRel of the diameter (the certificate's own 1e-11 target, with margin for the reference's
// different rounding).
constexpr double kWitnessDistinctRel = 1e-6;
constexpr double kWitnessImageRel = 1e-10;
// A witness lies on the box's boundary: one stu coordinate within this of 0 or 1.
constexpr double kOnFace = 1e-12;
// Two preimages found by the subdivision search count as distinct when this far apart (relative to the
// diameter): its solutions of one preimage agree to far less (1e-12 residual, det J bounded away from 0).
constexpr double kPreimageDistinctRel = 1e-6;

double min_sampled_det(const ReferenceLattice& ref, int grid) {
  double m = std::numeric_limits<double>::infinity();
  for (int a = 0; a <= grid; ++a)
    for (int b = 0; b <= grid; ++b)
      for (int c = 0; c <= grid; ++c) m = std::min(m, ref.det_jacobian_local(Vec3(a, b, c) / grid));
  return m;
}

// The number of distinct preimages of y in the box, by the kernel's subdivision search (inverse.cpp, which
// shares no code with the boundary-embedding rule).
int distinct_preimages(const BernsteinStage& stage, const Vec3& y) {
  const std::vector<Vec3> pre = stage.all_preimages(y);
  std::vector<Vec3> distinct;
  for (const Vec3& p : pre) {
    bool seen = false;
    for (const Vec3& q : distinct) seen = seen || (p - q).norm() <= kPreimageDistinctRel * stage.diameter();
    if (!seen) distinct.push_back(p);
  }
  return static_cast<int>(distinct.size());
}

// No image of points spread over the box (a grid with its faces, and random points) has a second preimage.
// (The search may also come back with none for a point on a corner where det J is small: that is the search
// missing the point itself, not a witness of anything, and is not counted.)
bool every_sample_has_one_preimage(const BernsteinStage& stage, int grid, int random, Rng& rng,
                                   std::string* where) {
  const ffd::kernel::Frame& f = stage.lattice().frame();
  auto one = [&](const Vec3& stu) {
    const int n = distinct_preimages(stage, stage.lattice().map_local(stu));
    if (n > 1 && where) {
      std::ostringstream os;
      os << n << " preimages of the image of stu " << stu.transpose();
      *where = os.str();
    }
    return n <= 1;
  };
  for (int a = 0; a <= grid; ++a)
    for (int b = 0; b <= grid; ++b)
      for (int c = 0; c <= grid; ++c)
        if (!one(Vec3(a, b, c) / grid)) return false;
  for (int q = 0; q < random; ++q)
    if (!one(f.to_local(ffd::test::random_point_in_box(rng, f)))) return false;
  return true;
}

void check_witness(const ValidityReport& rep, const ReferenceLattice& ref) {
  REQUIRE(rep.injectivity_witness.has_value());
  const Vec3 a = ref.local(rep.injectivity_witness->first), b = ref.local(rep.injectivity_witness->second);
  INFO("witness stu " << a.transpose() << " and " << b.transpose());
  auto on_boundary = [](const Vec3& s) {
    return ((s.array().abs() <= kOnFace) || ((s.array() - 1.0).abs() <= kOnFace)).any() &&
           (s.array() >= -kOnFace).all() && (s.array() <= 1.0 + kOnFace).all();
  };
  REQUIRE(on_boundary(a));
  REQUIRE(on_boundary(b));
  const double diam = ref.diameter();
  REQUIRE((rep.injectivity_witness->first - rep.injectivity_witness->second).norm() > kWitnessDistinctRel * diam);
  REQUIRE((ref.map_local(a) - ref.map_local(b)).norm() <= kWitnessImageRel * diam);
}

struct Timed {
  ValidityReport rep;
  double seconds = 0.0;
};

Timed certify(const BernsteinStage& stage, const CertifyOptions& options = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{stage.certify(options), 0.0};
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

// A valid case of the family: decided valid by the named rule within the time bound, premises checked.
void expect_valid(const BernsteinLattice& lattice, const std::string& rule, Rng& rng) {
  const BernsteinStage stage(lattice);
  REQUIRE(stage.is_global());
  const ReferenceLattice ref(lattice);
  REQUIRE(min_sampled_det(ref, 16) > 0.0);  // premise: det J > 0, so only injectivity is in question
  const Timed t = certify(stage);
  INFO("rule " << t.rep.rule << "; " << t.rep.detail);
  REQUIRE(t.rep.verdict == Verdict::Valid);
  CHECK(t.rep.rule.find(rule) != std::string::npos);
  CHECK(t.seconds <= kCaseSeconds);
  if (rule == "boundary_embedding") {
    CHECK(t.rep.patch_pairs_examined > 0);
    CHECK(t.rep.patches_examined >= 6);
  }
  std::string where;
  const bool one_preimage = every_sample_has_one_preimage(stage, 4, 40, rng, &where);
  INFO(where);
  CHECK(one_preimage);
}

}  // namespace

TEST_CASE("certificate family: bends from 45 to 330 degrees are valid", "[kernel][certificate][family]") {
  Rng rng(1001);
  for (double degrees : {45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 300.0, 330.0}) {
    INFO("bend " << degrees << " degrees");
    expect_valid(ffd::test::bent_bar(degrees), degrees < 60 ? "jacobian_near_affine" : "boundary_embedding", rng);
  }
  // Other proportions: a short thick bar (centre of curvature close to the inner face) and a high degree.
  ffd::test::BarShape thick;
  thick.length = 6.0;
  thick.width = 2.0;
  INFO("thick bar, 180 degrees");
  expect_valid(ffd::test::bent_bar(180.0, 6, thick), "boundary_embedding", rng);
  INFO("degree 12, 300 degrees");
  expect_valid(ffd::test::bent_bar(300.0, 12), "boundary_embedding", rng);
}

TEST_CASE("certificate family: twists to 720 degrees are valid", "[kernel][certificate][family]") {
  Rng rng(1002);
  for (double degrees : {30.0, 90.0, 180.0, 360.0, 540.0, 720.0}) {
    INFO("twist " << degrees << " degrees");
    expect_valid(ffd::test::twisted_bar(degrees), degrees < 60 ? "jacobian_near_affine" : "boundary_embedding", rng);
  }
  INFO("twist 720 degrees at degree 12");
  expect_valid(ffd::test::twisted_bar(720.0, 12), "boundary_embedding", rng);
}

TEST_CASE("certificate family: S-bends are valid", "[kernel][certificate][family]") {
  Rng rng(1003);
  for (double degrees : {90.0, 120.0}) {
    INFO("S-bend " << degrees << " degrees");
    expect_valid(ffd::test::s_bent_bar(degrees), "boundary_embedding", rng);
  }
}

TEST_CASE("certificate family: bends past a full turn are not injective, with a witness",
          "[kernel][certificate][family]") {
  for (double degrees : {400.0, 450.0, 500.0, 720.0}) {
    INFO("bend " << degrees << " degrees");
    const BernsteinLattice lattice = ffd::test::bent_bar(degrees);
    const BernsteinStage stage(lattice);
    const ReferenceLattice ref(lattice);
    REQUIRE(min_sampled_det(ref, 16) > 0.0);  // premise: it does not fold, it overlaps
    const Timed t = certify(stage);
    INFO("rule " << t.rep.rule << "; " << t.rep.detail);
    REQUIRE(t.rep.verdict == Verdict::NotInjective);
    CHECK(t.rep.rule.find("boundary_embedding") != std::string::npos);
    CHECK(t.seconds <= kCaseSeconds);
    check_witness(t.rep, ref);
  }
}

TEST_CASE("certificate family: around a full turn, valid only where no point has two preimages",
          "[kernel][certificate][family]") {
  // The ends of the bar approach, touch and pass each other between about 350 and 370 degrees. The oracle:
  // images of points on the end face s = 1 (and spread over the box) searched for a second preimage.
  int valid = 0, not_injective = 0;
  for (double degrees = 340.0; degrees <= 380.0; degrees += 2.0) {
    INFO("bend " << degrees << " degrees");
    const BernsteinLattice lattice = ffd::test::bent_bar(degrees);
    const BernsteinStage stage(lattice);
    const ReferenceLattice ref(lattice);
    const Timed t = certify(stage);
    INFO("verdict " << ffd::kernel::to_string(t.rep.verdict) << " rule " << t.rep.rule << "; " << t.rep.detail);
    int overlaps = 0;
    for (int a = 0; a <= 6; ++a)
      for (int b = 0; b <= 6; ++b)
        if (distinct_preimages(stage, lattice.map_local(Vec3(1.0, a / 6.0, b / 6.0))) > 1) ++overlaps;
    if (t.rep.verdict == Verdict::Valid) {
      ++valid;
      REQUIRE(overlaps == 0);
      Rng rng(1004);
      std::string where;
      const bool one_preimage = every_sample_has_one_preimage(stage, 3, 30, rng, &where);
      INFO(where);
      REQUIRE(one_preimage);
    }
    if (t.rep.verdict == Verdict::NotInjective) {
      ++not_injective;
      check_witness(t.rep, ref);
    }
    if (overlaps > 0) REQUIRE(t.rep.verdict == Verdict::NotInjective);
  }
  // Premise: the sweep crosses from one answer to the other.
  CHECK(valid >= 3);
  CHECK(not_injective >= 3);
}

TEST_CASE("certificate family: random global lattices are never valid where sampling disagrees",
          "[kernel][certificate][family]") {
  // Amplitudes in cells of displacement of every control point; degrees 1..4; general frames.
  const std::vector<double> amplitudes{0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0};
  int per_amplitude = 150;
  if (const char* env = std::getenv("FFD_CERT_FAMILY_LATTICES")) per_amplitude = std::max(1, std::atoi(env) / 7);
  Rng rng(1005);
  std::ostringstream table;
  table << "amplitude | lattices | decided before | decided after | valid after | fold | not_injective | "
           "undecided after | max certify s\n";
  long total = 0, decided_after_total = 0;
  for (double amp : amplitudes) {
    int decided_before = 0, decided_after = 0, valid = 0, fold = 0, notinj = 0, undecided = 0;
    double worst = 0.0;
    for (int trial = 0; trial < per_amplitude; ++trial) {
      const BernsteinLattice lattice = ffd::test::random_global_lattice(
          rng, ffd::test::random_frame(rng), ffd::test::random_degree(rng, 1, 4), amp);
      const BernsteinStage stage(lattice);
      const ReferenceLattice ref(lattice);
      CertifyOptions before;
      before.boundary_embedding = false;
      before.witness_samples = 2;
      CertifyOptions after;
      after.witness_samples = 2;
      const Timed tb = certify(stage, before);
      const Timed ta = certify(stage, after);
      worst = std::max(worst, ta.seconds);
      decided_before += tb.rep.verdict != Verdict::Undecided;
      decided_after += ta.rep.verdict != Verdict::Undecided;
      INFO("amplitude " << amp << " trial " << trial << " verdict " << ffd::kernel::to_string(ta.rep.verdict)
                        << " rule " << ta.rep.rule << "; " << ta.rep.detail);
      switch (ta.rep.verdict) {
        case Verdict::Valid: {
          ++valid;
          REQUIRE(min_sampled_det(ref, 8) > 0.0);
          std::string where;
          const bool one_preimage = every_sample_has_one_preimage(stage, 2, 12, rng, &where);
          INFO(where);
          REQUIRE(one_preimage);
          break;
        }
        case Verdict::Fold: ++fold; break;
        case Verdict::NotInjective:
          ++notinj;
          check_witness(ta.rep, ref);
          break;
        default: ++undecided; break;
      }
      // The new rule only turns undecided into an answer; what the old rules decided stays decided alike.
      if (tb.rep.verdict != Verdict::Undecided && tb.rep.verdict != Verdict::NotInjective)
        REQUIRE(ta.rep.verdict == tb.rep.verdict);
    }
    table << amp << " | " << per_amplitude << " | " << 100.0 * decided_before / per_amplitude << "% | "
          << 100.0 * decided_after / per_amplitude << "% | " << valid << " | " << fold << " | " << notinj << " | "
          << undecided << " | " << worst << "\n";
    total += per_amplitude;
    decided_after_total += decided_after;
  }
  WARN("certificate family, random global lattices:\n" << table.str());
  // Premise and target: the population is mostly decided (the remainder are lattices whose det J is too close
  // to 0 to prove positive, or whose boundary nearly touches itself).
  CHECK(decided_after_total >= 0.9 * total);
}

TEST_CASE("certificate: progress is reported on the calling thread only, monotone, to 1, false cancels",
          "[kernel][certificate][progress]") {
  // A twist past the near-affine rule: subdivision of det J, then the boundary embedding (docs/design.md §2).
  const BernsteinStage stage(ffd::test::twisted_bar(180.0));
  const ValidityReport plain = stage.certify();
  REQUIRE(plain.verdict == Verdict::Valid);
  REQUIRE(plain.rule.find("boundary_embedding") != std::string::npos);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> seen;
  bool elsewhere = false;
  CertifyOptions options;
  options.progress = [&](double f) {
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
    seen.push_back(f);
    return true;
  };
  const ValidityReport rep = stage.certify(options);
  CHECK(rep.verdict == plain.verdict);
  CHECK(rep.rule == plain.rule);
  CHECK(rep.boxes_examined == plain.boxes_examined);
  CHECK(rep.patch_pairs_examined == plain.patch_pairs_examined);
  CHECK_FALSE(elsewhere);
  REQUIRE(seen.size() >= 3);
  CHECK(seen.front() >= 0.0);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == 1.0);

  // Cancelled at the first call, and once past the subdivision phase: Cancelled, and no call after the false.
  for (const double stop : {0.0, 0.5}) {
    int calls_after = 0;
    bool stopped = false;
    CertifyOptions c;
    c.progress = [&](double f) {
      if (stopped) ++calls_after;
      stopped = stopped || f >= stop;
      return !stopped;
    };
    CHECK_THROWS_AS(stage.certify(c), ffd::kernel::Cancelled);
    CHECK(stopped);
    CHECK(calls_after == 0);
  }

  // A stack shares one hook among its stages: still monotone, to 1, on the calling thread.
  ffd::kernel::DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(ffd::test::bent_bar(90.0)));
  stack.push_back(std::make_unique<BernsteinStage>(ffd::test::twisted_bar(180.0)));
  seen.clear();
  const ffd::kernel::StackReport sr = stack.certify(options);
  CHECK(sr.verdict == Verdict::Valid);
  CHECK_FALSE(elsewhere);
  REQUIRE(seen.size() >= 6);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == 1.0);
  CHECK(std::find_if(seen.begin(), seen.end(), [](double f) { return f >= 0.5; }) - seen.begin() >= 2);
}
