// The generic damped Newton inverse (newton.hpp, docs/design.md §3).
#include "ffd/kernel/newton.hpp"

#include <Eigen/LU>

namespace ffd::kernel {

namespace {

// Halvings of a step before the iteration gives up on decreasing the residual.
constexpr int kLineSearchHalvings = 30;

// The box [0,1]^3 expanded by slack (0.0 - slack: +0, not -0, for slack 0, as the callers' clamps always were).
Vec3 clamp_to_box(const Vec3& stu, double slack) {
  return stu.cwiseMax(Vec3::Constant(0.0 - slack)).cwiseMin(Vec3::Constant(1.0 + slack));
}

// The iteration proper: backtracking on |F - y|, iterates clamped to the box expanded by `slack`.
NewtonOutcome iterate(LocalMapRef F, const Vec3& y, Vec3 stu, double tol, int max_it, double slack) {
  Vec3 f;
  Mat3 D;
  F(stu, f, D);
  double res = (f - y).norm();
  int it = 0;
  for (; it < max_it && res > tol; ++it) {
    const Eigen::PartialPivLU<Mat3> lu(D);
    const Vec3 step = lu.solve(f - y);
    if (!step.allFinite()) break;
    double lambda = 1.0;
    bool improved = false;
    for (int ls = 0; ls < kLineSearchHalvings; ++ls) {
      const Vec3 cand = clamp_to_box(stu - lambda * step, slack);
      Vec3 fc;
      Mat3 Dc;
      F(cand, fc, Dc);
      const double rc = (fc - y).norm();
      if (rc < res) {
        stu = cand;
        f = fc;
        D = Dc;
        res = rc;
        improved = true;
        break;
      }
      lambda *= 0.5;
    }
    if (!improved) break;
  }
  return {stu, res, it, res <= tol};
}

}  // namespace

NewtonOutcome damped_newton(LocalMapRef F, const Vec3& y, const Vec3& stu0, double tolerance, int max_iterations,
                            double clamp_slack) {
  NewtonOutcome o = iterate(F, y, stu0, tolerance, max_iterations, clamp_slack);
  if (!o.converged) return o;
  const Vec3 on_box = clamp_to_box(o.stu, 0.0);
  if (on_box == o.stu) return o;
  // The iterate converged up to clamp_slack outside the box: the point returned is on the box, and the residual
  // contract is about that point, which can be ~slack * |D| away from y — far more than the tolerance.
  Vec3 f;
  Mat3 D;
  F(on_box, f, D);
  const double res = (f - y).norm();
  if (res <= tolerance) return {on_box, res, o.iterations, true};
  NewtonOutcome p = iterate(F, y, on_box, tolerance, max_iterations, 0.0);
  p.iterations += o.iterations;
  return p;
}

InverseResult newton_result(const NewtonOutcome& o, const Frame& region, bool global) {
  InverseResult r;
  r.iterations = o.iterations;
  if (o.converged) {
    r.point = region.to_world(o.stu);
    r.residual = o.residual;
    r.status = InverseStatus::Converged;
  } else {
    r.status = global ? InverseStatus::NoPreimage : InverseStatus::Failed;
  }
  return r;
}

InverseResult newton_inverse(const Stage& stage, const Vec3& y, const Vec3& start, const InverseOptions& options) {
  InverseResult r;
  if (!y.allFinite()) return r;
  const Frame region = stage.region();
  const bool global = stage.is_global();
  if (!global && !in_unit_cube(region.to_local(y))) {
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  }
  const StageLocalMap F{stage, region};
  const double tol = options.tolerance_rel * stage.diameter();
  const Vec3 stu0 = clamp_to_box(region.to_local(start), 0.0);
  return newton_result(damped_newton(F, y, stu0, tol, options.max_newton_iterations), region, global);
}

}  // namespace ffd::kernel
