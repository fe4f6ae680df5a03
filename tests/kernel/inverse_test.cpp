// Tests of the inverse map (BernsteinStage::inverse / all_preimages, docs/design.md §3): round trips on 1e5+
// random points of valid lattices (single and batch) with the residual checked by the naive reference,
// the identity outside local lattices, no preimage outside a global lattice's image (against the exact
// inverse of an affine lattice), and every preimage of a folded or self-overlapping lattice (counted by
// degree theory, checked against the reference map).
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::Degree;
using ffd::kernel::Frame;
using ffd::kernel::InverseResult;
using ffd::kernel::InverseStatus;
using ffd::kernel::Mat3;
using ffd::kernel::Vec3;
using ffd::kernel::Verdict;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

// The contract (docs/design.md §3): |F(x) - y| <= 1e-12 * diameter.
constexpr double kResidualRel = 1e-12;
// The reference's own rounding when it re-evaluates F at the returned point: ~1e-15 of the coordinate
// scale, far below the contract's residual.
constexpr double kReferenceRel = 1e-14;
// An injective lattice with det J >= ~0.5 has |x - x'| <= |F(x) - F(x')| / sigma_min(J); sigma_min >= 0.05
// on these lattices, so the residual bound gives |x_hat - x| <= 2e-11 diameter; 1e-9 leaves margin.
constexpr double kPointRel = 1e-9;
// Distinct preimages of the constructed examples are at least this far apart (fraction of the diameter).
constexpr double kDistinctRel = 1e-6;
// Keep sampled points off the faces, where a point of the box may round to the outside.
constexpr double kFaceGap = 1e-6;

double coordinate_scale(const BernsteinLattice& lat) {
  double s = lat.frame().origin().norm();
  for (const Vec3& p : lat.control_points()) s = std::max(s, p.norm());
  return s + lat.diameter();
}

Vec3 stu_inside(Rng& rng) {
  return Vec3(ffd::test::uniform(rng, kFaceGap, 1.0 - kFaceGap), ffd::test::uniform(rng, kFaceGap, 1.0 - kFaceGap),
              ffd::test::uniform(rng, kFaceGap, 1.0 - kFaceGap));
}

// A lattice that certifies valid: local (1 or 2 rest layers) with up to 30% of a cell, or global with 5%.
BernsteinLattice valid_lattice(Rng& rng, int kind) {
  for (;;) {
    const Frame frame = ffd::test::random_frame(rng);
    BernsteinLattice lat = kind == 0
        ? ffd::test::random_global_lattice(rng, frame, ffd::test::random_degree(rng, 1, 4), 0.05)
        : ffd::test::displaced_lattice(rng, frame, ffd::test::random_degree(rng, 2 * kind, 5), 0.3,
                                       ffd::test::uniform_layers(kind));
    if (BernsteinStage(lat).certify().verdict == Verdict::Valid) return lat;
  }
}

// Empty when x_hat is a correct inverse of y = F(x), else a description. (Per-point REQUIREs with
// messages would dominate the run time of 1e5-point loops; failures are collected and reported once.)
std::string round_trip_error(const ReferenceLattice& ref, const Vec3& x, const Vec3& y, const Vec3& x_hat,
                             InverseStatus status, double scale) {
  const double diam = ref.diameter();
  const double residual = (ref.map(x_hat) - y).norm();
  const double error = (x_hat - x).norm();
  if (status == InverseStatus::Converged && residual <= kResidualRel * diam + kReferenceRel * scale &&
      error <= kPointRel * diam) {
    return {};
  }
  std::ostringstream os;
  os << "status " << static_cast<int>(status) << " x " << x.transpose() << " stu " << ref.local(x).transpose()
     << " x_hat " << x_hat.transpose() << " residual/diam " << residual / diam << " |x_hat - x|/diam "
     << error / diam;
  return os.str();
}

// Counts failures and keeps the first description.
struct Failures {
  long count = 0;
  std::string first;
  void add(const std::string& what) {
    if (what.empty()) return;
    if (count++ == 0) first = what;
  }
};

}  // namespace

TEST_CASE("inverse: single-point round trip on 1e5 random points of valid lattices", "[kernel][inverse]") {
  Rng rng(401);
  constexpr int kLattices = 12;
  constexpr int kPointsEach = 8500;  // 102000 points in all
  for (int trial = 0; trial < kLattices; ++trial) {
    const BernsteinLattice lat = valid_lattice(rng, trial % 3);
    const ReferenceLattice ref(lat);
    const BernsteinStage stage(lat);
    const double scale = coordinate_scale(lat);
    int max_iterations = 0;
    Failures failures;
    for (int q = 0; q < kPointsEach; ++q) {
      const Vec3 x = lat.frame().to_world(stu_inside(rng));
      const Vec3 y = ref.map(x);
      const InverseResult r = stage.inverse(y);
      if (!r.ok() || !(r.residual <= kResidualRel * lat.diameter())) {
        std::ostringstream os;
        os << "point " << q << " status " << static_cast<int>(r.status) << " reported residual/diam "
           << r.residual / lat.diameter();
        failures.add(os.str());
      }
      failures.add(round_trip_error(ref, x, y, r.point, r.status, scale));
      max_iterations = std::max(max_iterations, r.iterations);
    }
    INFO("trial " << trial << (stage.is_global() ? " global" : " local") << " degree " << lat.degree()[0]
                  << lat.degree()[1] << lat.degree()[2] << ": " << failures.count << " failures; first: "
                  << failures.first);
    REQUIRE(failures.count == 0);
    CHECK(max_iterations <= 40);
  }
}

TEST_CASE("inverse: batch round trip on 1e5 random points agrees with the single-point inverse",
          "[kernel][inverse]") {
  Rng rng(402);
  for (int trial = 0; trial < 3; ++trial) {
    const BernsteinLattice lat = valid_lattice(rng, trial);
    const ReferenceLattice ref(lat);
    const BernsteinStage stage(lat);
    const double scale = coordinate_scale(lat);
    constexpr std::size_t n = 40000;  // 120000 points in all
    std::vector<Vec3> xs(n);
    std::vector<double> y(3 * n), x_hat(3 * n), alias(3 * n);
    std::vector<InverseStatus> status(n, InverseStatus::Failed), status_alias(n, InverseStatus::Failed);
    for (std::size_t q = 0; q < n; ++q) {
      xs[q] = lat.frame().to_world(stu_inside(rng));
      const Vec3 yq = ref.map(xs[q]);
      for (int c = 0; c < 3; ++c) y[3 * q + c] = alias[3 * q + c] = yq[c];
    }
    stage.inverse(y.data(), x_hat.data(), status.data(), n);
    stage.inverse(alias.data(), alias.data(), status_alias.data(), n);
    Failures failures;
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3 yq(y[3 * q], y[3 * q + 1], y[3 * q + 2]);
      const Vec3 xq(x_hat[3 * q], x_hat[3 * q + 1], x_hat[3 * q + 2]);
      failures.add(round_trip_error(ref, xs[q], yq, xq, status[q], scale));
      if (status_alias[q] != status[q] ||
          !((Vec3(alias[3 * q], alias[3 * q + 1], alias[3 * q + 2]) - xq).norm() <= kPointRel * lat.diameter())) {
        failures.add("in-place batch differs at point " + std::to_string(q));
      }
      if (q % 97 == 0) {
        const InverseResult single = stage.inverse(yq);
        if (single.status != status[q] || !((single.point - xq).norm() <= kPointRel * lat.diameter())) {
          failures.add("single-point inverse differs from the batch at point " + std::to_string(q));
        }
      }
    }
    INFO("trial " << trial << ": " << failures.count << " failures; first: " << failures.first);
    REQUIRE(failures.count == 0);
    // A null status pointer is allowed.
    stage.inverse(y.data(), x_hat.data(), nullptr, 10);
  }
}

TEST_CASE("inverse: points outside a local lattice are the identity", "[kernel][inverse]") {
  Rng rng(403);
  for (int trial = 0; trial < 10; ++trial) {
    const BernsteinLattice lat = valid_lattice(rng, 1 + trial % 2);
    const BernsteinStage stage(lat);
    REQUIRE_FALSE(stage.is_global());
    constexpr std::size_t n = 500;
    std::vector<double> y(3 * n), out(3 * n);
    std::vector<InverseStatus> status(n, InverseStatus::Failed);
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3 p = ffd::test::random_point_outside_box(rng, lat.frame());
      for (int c = 0; c < 3; ++c) y[3 * q + c] = p[c];
      const InverseResult r = stage.inverse(p);
      REQUIRE(r.status == InverseStatus::Identity);
      REQUIRE(r.point == p);
      REQUIRE(r.ok());
      REQUIRE(r.residual == 0.0);
    }
    stage.inverse(y.data(), out.data(), status.data(), n);
    for (std::size_t q = 0; q < n; ++q) {
      REQUIRE(status[q] == InverseStatus::Identity);
      for (int c = 0; c < 3; ++c) REQUIRE(out[3 * q + c] == y[3 * q + c]);
    }
  }
}

TEST_CASE("inverse: a global lattice has no preimage outside its image", "[kernel][inverse]") {
  // Affine global lattices have the exact inverse x = A^-1 (y - b), inside the box or not at all.
  Rng rng(404);
  for (int trial = 0; trial < 8; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const double scale_factor = trial % 2 == 0 ? 1.25 : 0.8;  // image larger / smaller than the box
    const Vec3 centre = frame.to_world(Vec3::Constant(0.5));
    const Mat3 A = scale_factor * ffd::test::random_rotation(rng);
    const Vec3 b = centre - A * centre;
    const BernsteinLattice lat = ffd::test::affine_lattice(frame, ffd::test::random_degree(rng, 1, 3), A, b);
    const BernsteinStage stage(lat);
    REQUIRE(stage.is_global());
    const Mat3 A_inv = A.inverse();
    int inside = 0, outside = 0;
    constexpr std::size_t n = 400;
    std::vector<double> y(3 * n), out(3 * n);
    std::vector<InverseStatus> status(n);
    std::vector<Vec3> expected(n);
    std::vector<bool> has_preimage(n), used(n, false);
    for (std::size_t q = 0; q < n; ++q) {
      // y around the box, up to 30% of it outside on each side.
      const Vec3 yq = frame.to_world(Vec3(ffd::test::uniform(rng, -0.3, 1.3), ffd::test::uniform(rng, -0.3, 1.3),
                                          ffd::test::uniform(rng, -0.3, 1.3)));
      const Vec3 x = A_inv * (yq - b);
      const Vec3 stu = frame.to_local(x);
      // Skip the thin shell where rounding decides between "on the face" and "just outside".
      if (((stu.array() > -1e-6) && (stu.array() < 1e-6)).any() ||
          ((stu.array() > 1.0 - 1e-6) && (stu.array() < 1.0 + 1e-6)).any()) {
        continue;
      }
      used[q] = true;
      expected[q] = x;
      has_preimage[q] = ffd::test::ReferenceLattice::inside(stu);
      for (int c = 0; c < 3; ++c) y[3 * q + c] = yq[c];
      const InverseResult r = stage.inverse(yq);
      INFO("trial " << trial << " y " << yq.transpose() << " exact preimage stu " << stu.transpose());
      if (has_preimage[q]) {
        ++inside;
        REQUIRE(r.status == InverseStatus::Converged);
        REQUIRE((r.point - x).norm() <= kPointRel * lat.diameter());
      } else {
        ++outside;
        REQUIRE(r.status == InverseStatus::NoPreimage);
        REQUIRE_FALSE(r.ok());
        REQUIRE(std::isnan(r.point[0]));
      }
    }
    stage.inverse(y.data(), out.data(), status.data(), n);
    for (std::size_t q = 0; q < n; ++q) {
      if (!used[q]) continue;  // skipped above
      if (has_preimage[q]) {
        REQUIRE(status[q] == InverseStatus::Converged);
        REQUIRE((Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]) - expected[q]).norm() <= kPointRel * lat.diameter());
      } else {
        REQUIRE(status[q] == InverseStatus::NoPreimage);
        REQUIRE(std::isnan(out[3 * q]));
        REQUIRE(std::isnan(out[3 * q + 1]));
        REQUIRE(std::isnan(out[3 * q + 2]));
      }
    }
    CHECK(inside > 20);
    CHECK(outside > 20);
  }
}

TEST_CASE("inverse: all_preimages finds every preimage of a folded lattice", "[kernel][inverse]") {
  Rng rng(405);
  for (int trial = 0; trial < 4; ++trial) {
    const Frame frame = trial == 0 ? Frame::axis_aligned(Vec3::Zero(), Vec3::Ones()) : ffd::test::random_frame(rng);
    const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {4, 4, 4}, 1, 2, 6.0);
    const ReferenceLattice ref(folded.lattice);
    const BernsteinStage stage(folded.lattice);
    const double diam = ref.diameter();
    const double scale = coordinate_scale(folded.lattice);
    // Points of the folded-over sheet (det J < 0), away from the fold's crease.
    int tested = 0;
    for (int q = 0; q < 400 && tested < 12; ++q) {
      const Vec3 stu = stu_inside(rng);
      if (folded.closed_form_det(stu) > -0.3) continue;
      ++tested;
      const Vec3 x = frame.to_world(stu);
      const Vec3 y = ref.map(x);
      const std::vector<Vec3> pre = stage.all_preimages(y);
      // Degree theory: F is the identity on the boundary, so for y inside the box the signed count of
      // preimages is 1; x has det J < 0, hence at least two more with det J > 0. Outside the box the signed
      // count is 0, hence at least one more.
      const Vec3 y_stu = ref.local(y);
      const bool y_inside = (y_stu.array() > 1e-3).all() && (y_stu.array() < 1.0 - 1e-3).all();
      INFO("trial " << trial << " stu " << stu.transpose() << " image stu " << y_stu.transpose() << " preimages "
                    << pre.size());
      REQUIRE(pre.size() >= (y_inside ? 3u : 2u));
      bool found_x = false;
      for (std::size_t a = 0; a < pre.size(); ++a) {
        REQUIRE(ffd::test::ReferenceLattice::inside(ref.local(pre[a]).cwiseMax(0.0).cwiseMin(1.0)));
        REQUIRE((ref.map_local(ref.local(pre[a])) - y).norm() <= kResidualRel * diam + kReferenceRel * scale);
        if ((pre[a] - x).norm() <= kPointRel * diam) found_x = true;
        for (std::size_t b = 0; b < a; ++b) REQUIRE((pre[a] - pre[b]).norm() > kDistinctRel * diam);
      }
      REQUIRE(found_x);
    }
    REQUIRE(tested >= 5);
  }
}

TEST_CASE("inverse: all_preimages finds both arms of a self-overlapping lattice", "[kernel][inverse]") {
  const ffd::test::OverlappingBar bar = ffd::test::overlapping_bar();
  const ReferenceLattice ref(bar.lattice);
  const BernsteinStage stage(bar.lattice);
  const double diam = ref.diameter();
  const std::vector<Vec3> pre = stage.all_preimages(bar.image);
  INFO("preimages " << pre.size());
  REQUIRE(pre.size() >= 2);
  bool found_a = false, found_b = false;
  for (const Vec3& p : pre) {
    REQUIRE((ref.map_local(ref.local(p)) - bar.image).norm() <= kResidualRel * diam + kReferenceRel * 2.0);
    found_a = found_a || (p - bar.preimage_a).norm() <= kPointRel * diam;
    found_b = found_b || (p - bar.preimage_b).norm() <= kPointRel * diam;
  }
  CHECK(found_a);
  CHECK(found_b);
}

TEST_CASE("inverse: all_preimages of a valid lattice is the one preimage", "[kernel][inverse]") {
  Rng rng(406);
  for (int trial = 0; trial < 6; ++trial) {
    const BernsteinLattice lat = valid_lattice(rng, trial % 3);
    const ReferenceLattice ref(lat);
    const BernsteinStage stage(lat);
    for (int q = 0; q < 10; ++q) {
      const Vec3 x = lat.frame().to_world(stu_inside(rng));
      const std::vector<Vec3> pre = stage.all_preimages(ref.map(x));
      INFO("trial " << trial << " preimages " << pre.size());
      REQUIRE(pre.size() == 1);
      REQUIRE((pre[0] - x).norm() <= kPointRel * lat.diameter());
    }
  }
}

TEST_CASE("inverse: the residual contract holds at the returned point next to a face", "[kernel][inverse]") {
  // An affine global lattice (x -> A x + b, 2x): its polynomial is that map beyond the box too, so a y whose exact
  // preimage is 5e-11 (in stu) outside a face is outside the deformed region by far more than the tolerance, and one
  // 5e-11 inside has a preimage. Newton's iterates may leave the box by up to 1e-10; the point returned is on the
  // closed box, and the contract |F(x) - y| <= 1e-12 diameter is about that point (docs/design.md §3).
  Rng rng(405);
  for (int trial = 0; trial < 6; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Vec3 centre = frame.to_world(Vec3::Constant(0.5));
    const Mat3 A = 2.0 * ffd::test::random_rotation(rng);
    const Vec3 b = centre - A * centre;
    const BernsteinLattice lat = ffd::test::affine_lattice(frame, ffd::test::random_degree(rng, 1, 3), A, b);
    const BernsteinStage stage(lat);
    const ReferenceLattice ref(lat);
    const double scale = coordinate_scale(lat);
    const double tol = kResidualRel * lat.diameter() + kReferenceRel * scale;
    std::vector<double> y;
    std::vector<bool> inside;
    for (int face = 0; face < 6; ++face)
      for (const double off : {5e-11, -5e-11}) {  // outside, inside
        Vec3 stu(ffd::test::uniform(rng, 0.2, 0.8), ffd::test::uniform(rng, 0.2, 0.8), ffd::test::uniform(rng, 0.2, 0.8));
        stu[face / 2] = face % 2 == 0 ? -off : 1.0 + off;
        const Vec3 yq = A * frame.to_world(stu) + b;
        const InverseResult r = stage.inverse(yq);
        INFO("trial " << trial << " face " << face << " offset " << off << " status " << static_cast<int>(r.status)
                      << " residual/diam " << (ref.map(r.point) - yq).norm() / lat.diameter());
        if (off > 0) {
          CHECK(r.status == InverseStatus::NoPreimage);
        } else {
          REQUIRE(r.status == InverseStatus::Converged);
          CHECK((ref.map(r.point) - yq).norm() <= tol);
          CHECK(r.residual <= kResidualRel * lat.diameter());
        }
        for (int c = 0; c < 3; ++c) y.push_back(yq[c]);
        inside.push_back(off < 0);
      }
    // The batch path: the same statuses, and the contract at every point it returns.
    const std::size_t n = inside.size();
    std::vector<double> out(3 * n);
    std::vector<InverseStatus> status(n);
    stage.inverse(y.data(), out.data(), status.data(), n);
    for (std::size_t q = 0; q < n; ++q) {
      const Vec3 yq(y[3 * q], y[3 * q + 1], y[3 * q + 2]);
      INFO("trial " << trial << " point " << q << " status " << static_cast<int>(status[q]));
      if (!inside[q]) {
        CHECK(status[q] == InverseStatus::NoPreimage);
      } else {
        REQUIRE(status[q] == InverseStatus::Converged);
        CHECK((ref.map(Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2])) - yq).norm() <= tol);
      }
    }
  }
}

TEST_CASE("inverse: the batch inverse reports progress on the calling thread only, monotone, to 1, false cancels",
          "[kernel][inverse][progress]") {
  Rng rng(777);
  const BernsteinLattice lat = valid_lattice(rng, 0);
  const BernsteinStage stage(lat);
  constexpr std::size_t n = 200000;  // many ranges of the batch, over every worker
  std::vector<double> x(3 * n), y(3 * n), plain(3 * n), out(3 * n);
  for (std::size_t p = 0; p < n; ++p) {
    const Vec3 xp = lat.frame().to_world(stu_inside(rng));
    for (int c = 0; c < 3; ++c) x[3 * p + c] = xp[c];
  }
  stage.map(x.data(), y.data(), n);
  std::vector<InverseStatus> plain_status(n), status(n);
  stage.inverse(y.data(), plain.data(), plain_status.data(), n);

  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> seen;
  bool elsewhere = false;
  ffd::kernel::InverseOptions options;
  options.progress = [&](double f) {
    elsewhere = elsewhere || std::this_thread::get_id() != caller;
    seen.push_back(f);
    return true;
  };
  stage.inverse(y.data(), out.data(), status.data(), n, options);
  CHECK(out == plain);  // the hook changes nothing
  CHECK(status == plain_status);
  CHECK_FALSE(elsewhere);
  REQUIRE(seen.size() >= 2);
  CHECK(seen.front() >= 0.0);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == 1.0);

  // Through a stack of two stages (one hook, shared): the same.
  ffd::kernel::DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(lat));
  stack.push_back(std::make_unique<BernsteinStage>(valid_lattice(rng, 1)));
  seen.clear();
  stack.inverse(y.data(), out.data(), status.data(), n, options);
  CHECK_FALSE(elsewhere);
  REQUIRE(seen.size() >= 3);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  CHECK(seen.back() == 1.0);

  // Cancelled at the first call: Cancelled, and the hook is not called again.
  for (int stages = 1; stages <= 2; ++stages) {
    int calls = 0;
    ffd::kernel::InverseOptions c;
    c.progress = [&](double) {
      ++calls;
      return false;
    };
    if (stages == 1)
      CHECK_THROWS_AS(stage.inverse(y.data(), out.data(), status.data(), n, c), ffd::kernel::Cancelled);
    else
      CHECK_THROWS_AS(stack.inverse(y.data(), out.data(), status.data(), n, c), ffd::kernel::Cancelled);
    CHECK(calls == 1);
  }
}
