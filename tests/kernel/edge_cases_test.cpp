// Numerical edge cases of the kernel (issue 5): points exactly on a local lattice's faces, edges and corners
// (continuity across the box boundary, batch and single paths agreeing on which side a point is), lattices a
// hair's breadth from folding (the certificate may say `undecided`, never the wrong answer), and the same
// lattice at model scales from 1e-6 to 1e6 (verdicts and det J bounds are scale-invariant; map and inverse keep
// their relative accuracy). Oracles: the identity on a rest boundary, the closed-form det J of the constructed
// fold, and the unit-scale lattice.
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::CertifyOptions;
using ffd::kernel::Frame;
using ffd::kernel::InverseStatus;
using ffd::kernel::Verdict;
using ffd::test::Mat3;
using ffd::test::Rng;
using ffd::test::Vec3;

/// Map and inverse agree with exact values to this many ulps of the lattice's diameter (a few dozen roundings).
constexpr double kRelAccuracy = 1e-12;
/// Float batch map: single precision, relative to the diameter.
constexpr double kRelAccuracyFloat = 2e-6;

/// Points of the unit cube's boundary: the 8 corners, points on the 12 edges, points on the 6 faces.
std::vector<Vec3> boundary_stu(Rng& rng) {
  std::vector<Vec3> pts;
  for (int c = 0; c < 8; ++c) pts.emplace_back(c & 1, (c >> 1) & 1, (c >> 2) & 1);
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 4; ++c)
      for (int q = 0; q < 5; ++q) {
        Vec3 p;
        p[axis] = ffd::test::uniform(rng, 0.0, 1.0);
        p[(axis + 1) % 3] = c & 1;
        p[(axis + 2) % 3] = (c >> 1) & 1;
        pts.push_back(p);
      }
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int q = 0; q < 20; ++q) {
        Vec3 p = ffd::test::random_stu(rng);
        p[axis] = side;
        pts.push_back(p);
      }
  return pts;
}

/// Outward unit normal (in stu) of the boundary point: the sum of the normals of the faces it lies on.
Vec3 outward_stu(const Vec3& stu) {
  Vec3 n = Vec3::Zero();
  for (int a = 0; a < 3; ++a) n[a] = stu[a] == 0.0 ? -1.0 : (stu[a] == 1.0 ? 1.0 : 0.0);
  return n.normalized();
}

/// The constructed fold of random_lattice.hpp with the push that makes min det J equal `target` (closed form:
/// det J = 1 + (push/l) g'(s) W_m(t) W_n(u), minimum at t = u = 1/2 and the s minimising g').
ffd::test::FoldedLattice fold_with_min_det(const Frame& frame, double target, Vec3& argmin) {
  const ffd::kernel::Degree degree{4, 3, 3};
  const ffd::test::FoldedLattice unit = ffd::test::folded_lattice(frame, degree, 2, 2, 1.0);
  // min over s of (det - 1) at push 1, by dense sampling then golden-section refinement.
  auto excess = [&](double s) { return unit.closed_form_det(Vec3(s, 0.5, 0.5)) - 1.0; };
  double best = 0.0, best_s = 0.0;
  for (int i = 0; i <= 4000; ++i) {
    const double s = i / 4000.0, e = excess(s);
    if (e < best) best = e, best_s = s;
  }
  double a = std::max(0.0, best_s - 1e-3), b = std::min(1.0, best_s + 1e-3);
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 200; ++it) {
    const double c = b - phi * (b - a), d = a + phi * (b - a);
    (excess(c) < excess(d) ? b : a) = excess(c) < excess(d) ? d : c;
  }
  argmin = Vec3(0.5 * (a + b), 0.5, 0.5);
  const double slope = excess(argmin[0]);  // (det - 1) per unit push, < 0
  REQUIRE(slope < 0.0);
  return ffd::test::folded_lattice(frame, degree, 2, 2, (target - 1.0) / slope);
}

/// min det J of the closed form over a dense grid (for bounds: the true minimum is at most this).
double sampled_min_det(const ffd::test::FoldedLattice& f) {
  double m = 1e300;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 20; ++j)
      for (int k = 0; k <= 20; ++k) m = std::min(m, f.closed_form_det(Vec3(i / 200.0, j / 20.0, k / 20.0)));
  return m;
}

}  // namespace

TEST_CASE("edge cases: points on a local lattice's faces, edges and corners map to themselves, all paths agree",
          "[kernel][edge_cases]") {
  Rng rng(501);
  for (int layers : {1, 2}) {
    const Frame frame = ffd::test::random_frame(rng);
    const BernsteinLattice L =
        ffd::test::displaced_lattice(rng, frame, {3, 4, 5}, 0.3, ffd::test::uniform_layers(layers));
    const BernsteinStage stage(L, "local");
    const double diam = L.diameter();
    const std::vector<Vec3> stu = boundary_stu(rng);
    std::vector<double> in, out(3 * stu.size()), back(3 * stu.size());
    std::vector<float> inf, outf(3 * stu.size());
    for (const Vec3& p : stu) {
      const Vec3 x = frame.to_world(p);
      for (int a = 0; a < 3; ++a) in.push_back(x[a]), inf.push_back(static_cast<float>(x[a]));
    }
    L.map(in.data(), out.data(), stu.size());
    L.map(inf.data(), outf.data(), stu.size());
    std::vector<InverseStatus> status(stu.size());
    stage.inverse(in.data(), back.data(), status.data(), stu.size());
    for (std::size_t q = 0; q < stu.size(); ++q) {
      INFO("layers " << layers << ", stu " << stu[q].transpose());
      const Vec3 x(in[3 * q], in[3 * q + 1], in[3 * q + 2]);
      // On the box boundary the rest layers make F the identity (C0), whichever side a path assigns it to.
      CHECK((L.map(x) - x).norm() <= kRelAccuracy * diam);
      CHECK((Vec3(out[3 * q], out[3 * q + 1], out[3 * q + 2]) - x).norm() <= kRelAccuracy * diam);
      const Vec3 xf(inf[3 * q], inf[3 * q + 1], inf[3 * q + 2]);
      CHECK((Vec3(outf[3 * q], outf[3 * q + 1], outf[3 * q + 2]) - xf).norm() <= kRelAccuracyFloat * diam);
      // The inverse of a boundary point is the point (Converged from inside or Identity from outside).
      CHECK((status[q] == InverseStatus::Converged || status[q] == InverseStatus::Identity));
      CHECK((Vec3(back[3 * q], back[3 * q + 1], back[3 * q + 2]) - x).norm() <= 1e-10 * diam);
      const auto single = stage.inverse(x);
      CHECK(single.ok());
      CHECK((single.point - x).norm() <= 1e-10 * diam);
      // Continuity across the boundary: F(x - e n) and F(x + e n) differ by O(e) (C0), and for two rest layers
      // the Jacobian just inside is the identity to O(e) (C1).
      const Vec3 n = frame.axes() * outward_stu(stu[q]);
      const Vec3 dn = n.normalized();
      const double e = 1e-7 * diam;
      const Vec3 inside = L.map(x - e * dn), outside = L.map(x + e * dn);
      constexpr double kLipschitz = 10.0;  // |J| of these lattices is a few units at most
      CHECK((inside - outside).norm() <= kLipschitz * 2 * e);
      if (layers == 2) {
        const Mat3 J = L.jacobian(x - e * dn);
        CHECK((J - Mat3::Identity()).norm() <= 1e-5);
      }
    }
  }
}

TEST_CASE("edge cases: lattices a hair from folding are never given the wrong verdict", "[kernel][edge_cases]") {
  Rng rng(502);
  for (int trial = 0; trial < 4; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    for (double target : {1e-2, 1e-4, 1e-6, 1e-9, -1e-9, -1e-6, -1e-4, -1e-2}) {
      Vec3 argmin;
      const ffd::test::FoldedLattice f = fold_with_min_det(frame, target, argmin);
      const double exact_min = f.closed_form_det(argmin), sampled = sampled_min_det(f);
      INFO("trial " << trial << ", target min det " << target << ", at the minimum " << exact_min << ", sampled "
                    << sampled);
      // The construction hits its target, and the located point is the minimum (dense sampling finds no lower).
      REQUIRE(exact_min == Approx(target).margin(1e-12));
      REQUIRE(sampled >= exact_min - 1e-12);
      const BernsteinStage stage(f.lattice, "near fold");
      CertifyOptions co;
      co.max_boxes = 4000;
      const auto rep = stage.certify(co);
      INFO("verdict " << static_cast<int>(rep.verdict) << " rule " << rep.rule << " bound " << rep.min_det_lower_bound);
      // A proven lower bound never exceeds the true minimum.
      CHECK(rep.min_det_lower_bound <= exact_min + 1e-12);
      if (target < 0.0) {
        CHECK(rep.verdict != Verdict::Valid);
      } else {
        CHECK(rep.verdict != Verdict::Fold);
      }
      if (rep.verdict == Verdict::Fold) {
        REQUIRE_FALSE(rep.folds.empty());
        for (const auto& fold : rep.folds) {
          // A reported fold is where det J <= 0 (closed form, to the rounding of its evaluation).
          CHECK(f.closed_form_det(frame.to_local(fold.point)) <= 1e-12);
        }
      }
      // Clearly valid and clearly folded lattices are decided.
      if (target >= 1e-2) CHECK(rep.verdict == Verdict::Valid);
      if (target <= -1e-2) CHECK(rep.verdict == Verdict::Fold);
    }
  }
}

TEST_CASE("edge cases: model scales from 1e-6 to 1e6 give the same verdicts, bounds and relative accuracy",
          "[kernel][edge_cases]") {
  Rng rng(503);
  const Frame unit_frame = ffd::test::random_frame(rng);
  const BernsteinLattice unit = ffd::test::displaced_lattice(rng, unit_frame, {3, 3, 3}, 0.35, ffd::test::uniform_layers(1));
  const BernsteinStage unit_stage(unit, "unit");
  const auto unit_rep = unit_stage.certify();
  REQUIRE(unit_rep.verdict == Verdict::Valid);
  std::vector<Vec3> stu_pts;
  for (int q = 0; q < 2000; ++q) stu_pts.push_back(ffd::test::random_stu(rng));

  for (double scale : {1e-6, 1e-3, 1e3, 1e6}) {
    for (double offset : {0.0, 1.0}) {  // offset 1: the box sits 1000 box sizes away from the origin
      INFO("scale " << scale << ", offset " << offset);
      // x -> scale * x + shift: control points and frame transformed alike.
      const Vec3 shift = offset * 1000.0 * scale * Vec3(1.0, -2.0, 3.0);
      const Frame frame(scale * unit_frame.origin() + shift, scale * unit_frame.axes());
      std::vector<Vec3> cps;
      for (const Vec3& p : unit.control_points()) cps.push_back(scale * p + shift);
      const BernsteinLattice L(frame, unit.degree(), cps);
      const BernsteinStage stage(L, "scaled");
      const auto rep = stage.certify();
      CHECK(rep.verdict == unit_rep.verdict);
      // det J is invariant under a uniform scaling of domain and image.
      CHECK(rep.min_det_lower_bound == Approx(unit_rep.min_det_lower_bound).epsilon(1e-9));
      CHECK(L.rest_layers().is_local() == unit.rest_layers().is_local());
      std::vector<double> in, out(3 * stu_pts.size()), back(3 * stu_pts.size());
      for (const Vec3& s : stu_pts) {
        const Vec3 x = frame.to_world(s);
        for (int a = 0; a < 3; ++a) in.push_back(x[a]);
      }
      L.map(in.data(), out.data(), stu_pts.size());
      std::vector<InverseStatus> status(stu_pts.size());
      stage.inverse(out.data(), back.data(), status.data(), stu_pts.size());
      // Relative to the scaled diameter, plus the rounding of coordinates of magnitude |shift|.
      const double tol = kRelAccuracy * L.diameter() + 64 * std::numeric_limits<double>::epsilon() * shift.norm();
      const double inv_tol = 1e-9 * L.diameter() + 64 * std::numeric_limits<double>::epsilon() * shift.norm();
      for (std::size_t q = 0; q < stu_pts.size(); ++q) {
        const Vec3 y(out[3 * q], out[3 * q + 1], out[3 * q + 2]);
        const Vec3 expected = scale * unit.map(unit_frame.to_world(stu_pts[q])) + shift;
        CHECK((y - expected).norm() <= tol);
        CHECK(status[q] == InverseStatus::Converged);
        CHECK((Vec3(back[3 * q], back[3 * q + 1], back[3 * q + 2]) - Vec3(in[3 * q], in[3 * q + 1], in[3 * q + 2])).norm() <=
              inv_tol);
      }
    }
  }
}
