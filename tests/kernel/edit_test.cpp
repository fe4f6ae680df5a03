// Tests of the lattice edits (ffd/kernel/stages/bernstein/edit.hpp, docs/editing.md): the path certificate against
// closed forms and dense sampling of det J along the path, the free control points, drag (targets hit through earlier
// and later stages, the least-norm property against the null space of the constraint matrix, least squares when
// over-determined, the errors), and volume preservation with a volume functional of the lattice's own box.
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/stages/bend/bend.hpp"
#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

namespace {

using namespace ffd::kernel;
using ffd::test::ReferenceLattice;
using ffd::test::Rng;

BernsteinLattice along_path(const BernsteinLattice& a, const BernsteinLattice& b, double t) {
  std::vector<Vec3> p = a.control_points();
  for (std::size_t i = 0; i < p.size(); ++i) p[i] += t * (b.control_points()[i] - a.control_points()[i]);
  return BernsteinLattice(a.frame(), a.degree(), std::move(p));
}

// Smallest det J of the reference on an n^3 grid of the closed box.
double sampled_min_det(const BernsteinLattice& L, int n) {
  const ReferenceLattice ref(L);
  double m = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        m = std::min(m, ref.det_jacobian_local(Vec3(i, j, k) / double(n - 1)));
  return m;
}

DeformationStack one_stage(const BernsteinLattice& L) {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(L));
  return s;
}

}  // namespace

TEST_CASE("path certificate: an affine squeeze folds exactly where det J = 1 - 1.5 t vanishes", "[edit][path]") {
  const Frame frame = Frame::axis_aligned(Vec3(-1, 0, 2), Vec3(3, 1, 4));
  for (const Degree d : {Degree{1, 1, 1}, Degree{2, 3, 2}}) {
    const BernsteinLattice a(frame, d);
    Mat3 A = Mat3::Identity();
    A(0, 0) = -0.5;  // x scaled by 1 - 1.5 t along the path
    const BernsteinLattice b = ffd::test::affine_lattice(frame, d, A, Vec3::Zero());
    const PathCertificate c = certify_path(a, b);
    CHECK(c.verdict == Verdict::Fold);
    REQUIRE(c.fold_t);
    CHECK(c.t_star <= 2.0 / 3.0);
    CHECK(c.t_star >= 2.0 / 3.0 - 1e-4);
    CHECK(*c.fold_t >= 2.0 / 3.0 - 1e-12);
    CHECK(c.fold->det <= 1e-12);
    CHECK(c.min_det_lower_bound > 0.0);
    CHECK(c.min_det_lower_bound <= 1.0 - 1.5 * c.t_star + 1e-12);
  }
}

TEST_CASE("path certificate: a small move of a local lattice is valid for the whole path", "[edit][path]") {
  Rng rng(7);
  const Frame frame = ffd::test::random_frame(rng);
  const BernsteinLattice a(frame, {3, 3, 3});
  const BernsteinLattice b = ffd::test::displaced_lattice(rng, frame, {3, 3, 3}, 0.2, ffd::test::uniform_layers(1));
  const PathCertificate c = certify_path(a, b);
  CHECK(c.verdict == Verdict::Valid);
  CHECK(c.t_star == 1.0);
  CHECK(c.min_det_lower_bound > 0.0);
  CHECK(c.min_det_lower_bound <= sampled_min_det(b, 9) + 1e-12);
}

TEST_CASE("path certificate: the folded lattice's push, closed form of the fold fraction", "[edit][path]") {
  // det J(t) = 1 + t (push/l) g'(s) W_m(t) W_n(u): the path from rest folds at t_f = -l / (push min g' W W).
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(2, 1, 1));
  const Degree d{4, 3, 3};
  const double push = 8.0;
  const auto folded = ffd::test::folded_lattice(frame, d, 2, 2, push);
  double min_closed = std::numeric_limits<double>::infinity();
  const int n = 20001;
  for (int i = 0; i < n; ++i) {  // g' W W is separable; its minimum is (min over s of g' W) at t = u = 1/2
    const double s = double(i) / (n - 1);
    min_closed = std::min(min_closed, folded.closed_form_det(Vec3(s, 0.5, 0.5)) - 1.0);
  }
  REQUIRE(min_closed < -1.0);  // folds before t = 1
  const double t_fold = -1.0 / min_closed;
  const PathCertificate c = certify_path(BernsteinLattice(frame, d), folded.lattice);
  CHECK(c.verdict == Verdict::Fold);
  CHECK(c.t_star <= t_fold + 1e-9);
  CHECK(c.t_star >= t_fold - 2e-3);
  REQUIRE(c.fold_t);
  // The reported fold is real: det J at that point and fraction (closed form) is <= 0 up to rounding.
  const Vec3 stu = frame.to_local(c.fold->point);
  CHECK(1.0 + *c.fold_t * (folded.closed_form_det(stu) - 1.0) <= 1e-9);
}

TEST_CASE("path certificate: never valid where sampling finds det J <= 0 along the path", "[edit][path]") {
  Rng rng(2026);
  int folds = 0, valid = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const Degree d = ffd::test::random_degree(rng, 2, 4);
    const BernsteinLattice a = ffd::test::displaced_lattice(rng, frame, d, 0.1, ffd::test::uniform_layers(1));
    const double fraction = ffd::test::uniform(rng, 0.2, 3.0);
    const BernsteinLattice b = ffd::test::displaced_lattice(rng, frame, d, fraction, ffd::test::uniform_layers(1));
    PathOptions o;
    o.max_boxes = 20000;
    const PathCertificate c = certify_path(a, b, o);
    // Every sampled det J on [0, t*] is at least the proven lower bound.
    for (int q = 0; q <= 8; ++q) {
      const double t = c.t_star * q / 8.0;
      const double m = sampled_min_det(along_path(a, b, t), 7);
      CHECK(m >= c.min_det_lower_bound - 1e-10);
      CHECK(m > 0.0);
    }
    if (c.verdict == Verdict::Valid) {
      ++valid;
      for (int q = 0; q <= 20; ++q) CHECK(sampled_min_det(along_path(a, b, q / 20.0), 7) > 0.0);
    }
    if (c.verdict == Verdict::Fold) {
      ++folds;
      const ReferenceLattice ref(along_path(a, b, *c.fold_t));
      CHECK(ref.det_jacobian_local(frame.to_local(c.fold->point)) <= 1e-9);
      CHECK(*c.fold_t >= c.t_star);
    }
  }
  CHECK(folds > 0);
  CHECK(valid > 0);
}

TEST_CASE("free control points: rest layers kept by the automatic rule and on request", "[edit]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const BernsteinLattice rest(frame, {3, 3, 1});
  const FreePoints fp = free_control_points(rest);
  // Degree 3 keeps one layer; degree 1 keeps none (it has no interior).
  CHECK(fp.kept == std::array<int, 6>{1, 1, 1, 1, 0, 0});
  CHECK(fp.indices.size() == 2u * 2u * 2u);
  CHECK(free_control_points(rest, 0).indices.size() == 32u);
  CHECK_THROWS_WITH(free_control_points(rest, 2), Catch::Contains("no control point is free"));
  Rng rng(3);
  const BernsteinLattice c1 = ffd::test::displaced_lattice(rng, frame, {5, 5, 5}, 0.1, ffd::test::uniform_layers(2));
  CHECK(free_control_points(c1).kept == std::array<int, 6>{2, 2, 2, 2, 2, 2});
  const BernsteinLattice global = ffd::test::random_global_lattice(rng, frame, {2, 2, 2}, 0.1);
  CHECK(free_control_points(global).indices.size() == 27u);
}

TEST_CASE("drag: one stage, targets hit, the move is least-norm", "[edit][drag]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(10, 4, 2));
  const DeformationStack stack = one_stage(BernsteinLattice(frame, {4, 3, 3}));
  const std::vector<DragPair> pairs = {{Vec3(5, 2, 1), Vec3(5.5, 2.2, 1.1)}, {Vec3(2.5, 1, 1), Vec3(2.5, 1, 0.8)},
                                       {Vec3(7, 3, 0.5), Vec3(7.2, 3, 0.5)}};
  const EditResult r = drag(stack, 0, pairs);
  CHECK(r.solvable);
  CHECK(r.constraints == 9);
  CHECK(r.rank == 9);
  CHECK(r.residual_max <= 1e-12 * frame.diameter());
  CHECK(r.path.verdict == Verdict::Valid);
  // Least norm: ΔP (per coordinate, over the free points) is orthogonal to the null space of B.
  const BernsteinLattice& L = dynamic_cast<const BernsteinStage&>(stack.stage(0)).lattice();
  Eigen::MatrixXd B(3, r.free.indices.size());
  for (int i = 0; i < 3; ++i) {
    const Vec3 stu = frame.to_local(pairs[i].from);
    for (std::size_t c = 0; c < r.free.indices.size(); ++c) {
      std::vector<Vec3> e(L.num_control_points(), Vec3::Zero());
      e[r.free.indices[c]] = Vec3(1, 0, 0);
      B(i, c) = BernsteinLattice(frame, L.degree(), [&] {
                  std::vector<Vec3> p = L.control_points();
                  for (std::size_t q = 0; q < p.size(); ++q) p[q] += e[q];
                  return p;
                }()).map_local(stu).x() - L.map_local(stu).x();
    }
  }
  const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::MatrixXd>(B).kernel();
  for (int a = 0; a < 3; ++a) {
    Eigen::VectorXd x(r.free.indices.size());
    for (std::size_t c = 0; c < r.free.indices.size(); ++c) x[c] = r.delta[r.free.indices[c]][a];
    CHECK((N.transpose() * x).norm() <= 1e-12 * (1.0 + x.norm()));
  }
  // Points kept at rest did not move.
  for (int i = 0; i < L.num_control_points(); ++i)
    if (std::find(r.free.indices.begin(), r.free.indices.end(), i) == r.free.indices.end()) CHECK(r.delta[i].norm() == 0.0);
}

TEST_CASE("drag: through a twist before and a bend after, targets hit after the whole stack", "[edit][drag]") {
  const AxialFrame axial(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  DeformationStack stack;
  stack.push_back(std::make_unique<TwistStage>(axial, TrimProfile(-1.0, 11.0, ProfileKind::Smooth), 30.0));
  stack.push_back(std::make_unique<BernsteinStage>(BernsteinLattice(Frame::axis_aligned(Vec3(-3, -3, -1), Vec3(3, 3, 11)), {3, 3, 4})));
  stack.push_back(std::make_unique<BendStage>(axial, TrimProfile(0.0, 10.0, ProfileKind::Linear), 60.0));
  const std::vector<DragPair> pairs = {{Vec3(1, 0, 5), stack.map(Vec3(1, 0, 5)) + Vec3(0.3, 0.1, 0)},
                                       {Vec3(0, 1, 3), stack.map(Vec3(0, 1, 3)) + Vec3(0, -0.2, 0.1)}};
  const EditResult r = drag(stack, 1, pairs);
  CHECK(r.solvable);
  CHECK(r.residual_max <= 1e-12 * 12.0);
  CHECK(drag_residual(r.stack, pairs) == r.residual_max);
  CHECK(r.path.verdict == Verdict::Valid);
}

TEST_CASE("drag: more constraints than free points is least squares, the residual reported", "[edit][drag]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const DeformationStack stack = one_stage(BernsteinLattice(frame, {2, 2, 2}));  // one free point
  std::vector<DragPair> pairs;
  for (int i = 0; i < 4; ++i) {
    const Vec3 p(0.3 + 0.1 * i, 0.5, 0.45 + 0.03 * i);
    pairs.push_back({p, p + Vec3(0.01 * (i + 1), 0, 0)});
  }
  const EditResult r = drag(stack, 0, pairs);
  CHECK_FALSE(r.solvable);
  CHECK(r.rank == 3);
  CHECK(r.residual_max > 1e-4);
  // Normal equations: the residual is orthogonal to the one basis column.
  double dot = 0.0;
  for (const DragPair& p : pairs) {
    const Vec3 stu = frame.to_local(p.from);
    const double b = 8.0 * stu.x() * (1 - stu.x()) * stu.y() * (1 - stu.y()) * stu.z() * (1 - stu.z());
    dot += b * (r.stack.map(p.from) - p.to).x();
  }
  CHECK(std::abs(dot) <= 1e-14);
}

TEST_CASE("drag: a fold-inducing drag reports t* and the fold", "[edit][drag]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const DeformationStack stack = one_stage(BernsteinLattice(frame, {3, 3, 3}));
  const EditResult r = drag(stack, 0, {{Vec3(0.4, 0.5, 0.5), Vec3(1.6, 0.5, 0.5)}});
  CHECK(r.solvable);
  CHECK(r.path.verdict == Verdict::Fold);
  CHECK(r.path.t_star > 0.05);
  CHECK(r.path.t_star < 1.0);
  const DeformationStack at = apply_move(stack, 0, r.delta, r.path.t_star);
  const auto& L = dynamic_cast<const BernsteinStage&>(at.stage(0)).lattice();
  CHECK(sampled_min_det(L, 13) > 0.0);
  CHECK(at.certify().verdict == Verdict::Valid);
}

TEST_CASE("drag: errors name the pair and the stage", "[edit][drag]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1));
  DeformationStack stack = one_stage(BernsteinLattice(frame, {3, 3, 3}));
  CHECK_THROWS_WITH(drag(stack, 0, {{Vec3(0.5, 0.5, 0.5), Vec3(0.6, 0.5, 0.5)}, {Vec3(2, 0.5, 0.5), Vec3(2, 0.5, 0.5)}}),
                    Catch::Contains("pair 2") && Catch::Contains("outside stage 0's box"));
  CHECK_THROWS_WITH(drag(stack, 3, {{Vec3(0.5, 0.5, 0.5), Vec3(0.6, 0.5, 0.5)}}), Catch::Contains("does not exist"));
  stack.push_back(std::make_unique<TwistStage>(AxialFrame(Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0)),
                                               TrimProfile(0.0, 1.0, ProfileKind::Linear), 10.0));
  CHECK_THROWS_WITH(drag(stack, 1, {{Vec3(0.5, 0.5, 0.5), Vec3(0.6, 0.5, 0.5)}}), Catch::Contains("is a twist stage"));
}

namespace {

// The volume of the lattice's own box after a one-stage stack: the mean of det J's Bernstein coefficients times the
// box volume, exact; its gradient by central differences, exact up to rounding (the volume is linear in each
// single control point coordinate).
class BoxVolume final : public VolumeFunctional {
 public:
  explicit BoxVolume(Frame frame) : frame_(frame) {}
  double volume(const DeformationStack& stack) const override {
    if (stack.empty()) return std::abs(frame_.det_axes());
    const auto& L = dynamic_cast<const BernsteinStage&>(stack.stage(0)).lattice();
    const BernsteinPoly3 det = L.det_jacobian_polynomial();
    double s = 0.0;
    for (double c : det.coeffs()) s += c;
    return s / double(det.coeffs().size()) * std::abs(frame_.det_axes());
  }
  std::vector<Vec3> gradient(const DeformationStack& stack, std::size_t stage) const override {
    const auto& L = dynamic_cast<const BernsteinStage&>(stack.stage(stage)).lattice();
    std::vector<Vec3> g(L.num_control_points());
    const double h = 1e-3 * frame_.diameter();
    for (int i = 0; i < L.num_control_points(); ++i)
      for (int a = 0; a < 3; ++a) {
        std::vector<Vec3> d(L.num_control_points(), Vec3::Zero());
        d[i][a] = h;
        g[i][a] = (volume(apply_move(stack, stage, d, 1.0)) - volume(apply_move(stack, stage, d, -1.0))) / (2 * h);
      }
    return g;
  }

 private:
  Frame frame_;
};

}  // namespace

TEST_CASE("preserve_volume: one axis pass restores the box volume to 1e-12", "[edit][volume]") {
  // A global lattice (every point free) stretched by 10% in y: the volume grows; the pass brings it back.
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(2, 1, 1));
  Mat3 A = Mat3::Identity();
  A(1, 1) = 1.1;
  A(0, 1) = 0.05;
  Rng rng(11);
  BernsteinLattice L = ffd::test::affine_lattice(frame, {2, 2, 2}, A, Vec3::Zero());
  std::vector<Vec3> p = L.control_points();
  for (Vec3& q : p) q += 0.02 * Vec3(ffd::test::uniform(rng, -1, 1), ffd::test::uniform(rng, -1, 1), 0);
  const DeformationStack stack = one_stage(BernsteinLattice(frame, L.degree(), p));
  const BoxVolume vol(frame);
  const EditResult r = preserve_volume(stack, 0, vol);
  CHECK(*r.volume_target == Approx(2.0).epsilon(1e-15));
  CHECK(std::abs(*r.volume_before - 2.0) > 0.1);
  CHECK(std::abs(*r.volume_after - 2.0) <= 1e-12 * 2.0);
  CHECK(r.volume_steps >= 1);
  CHECK(r.volume_steps <= 3);
  CHECK(r.path.verdict == Verdict::Valid);
}

TEST_CASE("drag with the volume row: targets hit and the volume kept", "[edit][volume]") {
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1));
  const DeformationStack stack = one_stage(BernsteinLattice(frame, {3, 3, 3}));
  const BoxVolume vol(frame);
  const std::vector<DragPair> pairs = {{Vec3(0.3, 0.6, 0.8), Vec3(0.3, 0.6, 0.95)}};
  EditOptions o;
  o.rest_layers = 0;  // every point free: the box's boundary moves, so its volume can change
  const EditResult plain = drag(stack, 0, pairs, nullptr, o);
  CHECK(std::abs(vol.volume(plain.stack) - 1.0) > 1e-3);  // a drag alone changes the volume
  const EditResult r = drag(stack, 0, pairs, &vol, o);
  CHECK(r.solvable);
  CHECK(r.residual_max <= 1e-12);
  INFO("steps " << r.volume_steps << " error " << (*r.volume_after - 1.0));
  CHECK(std::abs(*r.volume_after - 1.0) <= 1e-12);
  CHECK(r.constraints == 4);
  CHECK(r.path.verdict == Verdict::Valid);
}
