// Inverse map of a Bernstein stage (docs/design.md §3). Batch path: Newton on (s,t,u) from the inverse of the
// lattice's least-squares affine part, in the evaluation core's SIMD lanes (bernstein::newton_world, one point per
// lane), ranges of points over cores. Points whose
// lanes do not converge inside the box take the robust scalar path: damped Newton with backtracking and
// box clamping, then Bézier subdivision (the control-net hull of a sub-box bounds its image; sub-boxes
// whose hull misses y are discarded), which also finds every preimage.
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include "ffd/kernel/newton.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ffd::kernel {

namespace {

// Newton iterations in the SIMD path before handing a lane to the scalar path.
constexpr int kLaneIterations = 10;
// Slack (stu units) of the box the scalar Newton's iterates are clamped to; its converged points are then put on
// the closed box with their residual taken there (ffd/kernel/newton.hpp).
constexpr double kBoxSlack = kNewtonBoxSlack;
// Leaf size of the subdivision search (stu units): below it the map is close to affine and Newton from
// the leaf centre converges to the leaf's preimage.
constexpr double kLeafSize = 1.0 / 32.0;
// Two preimages closer than this (stu units) are the same.
constexpr double kSamePreimage = 1e-8;

// The lattice's map in its local coordinates, for the generic iteration (ffd/kernel/newton.hpp).
struct LatticeLocalMap {
  const BernsteinLattice& lattice;
  void operator()(const Vec3& stu, Vec3& f, Mat3& D) const { lattice.map_and_local_derivatives(stu, f, D); }
};

// The scalar Newton of this stage: the generic damped, box-clamped iteration on the lattice's local map.
NewtonOutcome damped_newton(const BernsteinLattice& L, const Vec3& y, const Vec3& stu, double tol, int max_it) {
  return ffd::kernel::damped_newton(LatticeLocalMap{L}, y, stu, tol, max_it, kBoxSlack);
}

// Subdivision search for preimages of y over the sub-box [lo, hi] of stu with net V.
void subdivide_search(const BernsteinLattice& L, const Vec3& y, double tol, const BernsteinVolume3& V,
                      const Vec3& lo, const Vec3& hi, int depth, bool first_only, std::vector<Vec3>& found) {
  Box3 hb = V.hull_bounds();
  const Vec3 slack = Vec3::Constant(tol + 1e-12 * L.diameter());
  if ((y.array() < (hb.lo - slack).array()).any() || (y.array() > (hb.hi + slack).array()).any()) return;
  if (first_only && !found.empty()) return;
  const Vec3 size = hi - lo;
  if (size.maxCoeff() <= kLeafSize || depth >= 60) {
    const Vec3 centre = 0.5 * (lo + hi);
    const NewtonOutcome o = damped_newton(L, y, centre, tol, 60);
    if (!o.converged) return;
    // Accept only preimages in this leaf (expanded a little): neighbours report their own.
    const Vec3 pad = 1e-6 * size;
    if ((o.stu.array() < (lo - pad).array()).any() || (o.stu.array() > (hi + pad).array()).any()) {
      // Converged outside the leaf: still a true preimage if inside the box; keep it (deduplicated).
      if (!in_unit_cube(o.stu, kBoxSlack)) return;
    }
    for (const Vec3& f : found)
      if ((f - o.stu).norm() < kSamePreimage) return;
    found.push_back(o.stu);
    return;
  }
  int dir = 0;
  size.maxCoeff(&dir);
  const auto halves = V.split(dir, 0.5);
  Vec3 mid_hi = hi, mid_lo = lo;
  mid_hi[dir] = 0.5 * (lo[dir] + hi[dir]);
  mid_lo[dir] = mid_hi[dir];
  subdivide_search(L, y, tol, halves.first, lo, mid_hi, depth + 1, first_only, found);
  subdivide_search(L, y, tol, halves.second, mid_lo, hi, depth + 1, first_only, found);
}

// Points per range of the batch inverse handed to one TBB task: flags and results of a range live on the stack.
constexpr std::size_t kRange = 256;

}  // namespace

BernsteinStage::BernsteinStage(BernsteinLattice lattice, std::string name)
    : lattice_(std::move(lattice)), name_(std::move(name)) {
  rebuild();
}

double BernsteinStage::lipschitz_bound() const {
  const double inside = lattice_.jacobian_norm_bound();
  return local_ ? std::max(1.0, inside) : inside;
}

void BernsteinStage::set_lattice(BernsteinLattice lattice) {
  lattice_ = std::move(lattice);
  rebuild();
}

void BernsteinStage::rebuild() {
  local_ = lattice_.rest_layers().is_local();
  // Start of Newton: stu0 = M^-1 (A^-1 (y - b) - X0) with F ≈ A x + b the least-squares affine part.
  Mat3 A;
  Vec3 b;
  lattice_.affine_part(A, b);
  if (std::abs(A.determinant()) < 1e-300 || !A.allFinite()) A = Mat3::Identity(), b = Vec3::Zero();
  const Mat3 Ainv = A.inverse();
  start_A_ = lattice_.frame().inverse_axes() * Ainv;
  start_b_ = b + A * lattice_.frame().origin();
}

void BernsteinStage::map_and_jacobian(const Vec3& x, Vec3& y, Mat3& J) const {
  const Vec3 stu = lattice_.frame().to_local(x);
  if (!in_unit_cube(stu)) {
    y = x;
    J = Mat3::Identity();
    return;
  }
  Mat3 D;
  lattice_.map_and_local_derivatives(stu, y, D);
  J = D * lattice_.frame().inverse_axes();
}

InverseResult BernsteinStage::inverse(const Vec3& y, const InverseOptions& options) const {
  InverseResult r;
  const double tol = options.tolerance_rel * lattice_.diameter();
  const Frame& fr = lattice_.frame();
  if (!y.allFinite()) return r;
  if (local_ && !in_unit_cube(fr.to_local(y))) {
    // A certified local lattice maps its box onto itself; outside it is the identity.
    r.point = y;
    r.status = InverseStatus::Identity;
    r.residual = 0.0;
    return r;
  }
  const Vec3 stu0 = start_A_ * (y - start_b_);
  NewtonOutcome o = damped_newton(lattice_, y, stu0.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones()), tol,
                                  options.max_newton_iterations);
  if (!o.converged && options.subdivision_fallback) {
    std::vector<Vec3> found;
    subdivide_search(lattice_, y, tol, lattice_.as_volume(), Vec3::Zero(), Vec3::Ones(), 0, true, found);
    if (!found.empty()) {
      o.stu = found.front();
      o.residual = (lattice_.map_local(o.stu) - y).norm();
      o.converged = o.residual <= tol;
    }
  }
  // Not converged: NoPreimage for a global lattice (Newton and the subdivision search covered its box), Failed for
  // a local one, with or without the fallback — y is inside its box, which a valid local lattice maps onto itself,
  // so a preimage exists and the methods missed it (docs/design.md §3).
  return newton_result(o, fr, !local_);
}

std::vector<Vec3> BernsteinStage::all_preimages(const Vec3& y, const InverseOptions& options) const {
  std::vector<Vec3> found;
  const double tol = options.tolerance_rel * lattice_.diameter();
  subdivide_search(lattice_, y, tol, lattice_.as_volume(), Vec3::Zero(), Vec3::Ones(), 0, false, found);
  std::vector<Vec3> world;
  world.reserve(found.size());
  for (const Vec3& stu : found) world.push_back(lattice_.frame().to_world(stu.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones())));
  return world;
}

void BernsteinStage::inverse(const double* in, double* out, InverseStatus* status, std::size_t n,
                             const InverseOptions& options) const {
  bernstein::NewtonSettings st;
  for (int r = 0; r < 3; ++r) {
    st.start_b[r] = start_b_[r];
    for (int c = 0; c < 3; ++c) st.start_a[3 * r + c] = start_A_(r, c);
  }
  st.tolerance = options.tolerance_rel * lattice_.diameter();
  // A lane counts as converged only inside the closed box: the core clamps its point onto the box after taking the
  // residual, which is then the residual of the returned point only when the clamp moves nothing. Lanes that
  // converge just outside (by up to the lanes' own clamp) take the scalar path, which takes it again on the box.
  st.box_slack = 0.0;
  st.iterations = kLaneIterations;
  st.local = local_;
  const bernstein::NetView<double>& net = lattice_.lane_net<double>().view();
  const std::size_t ranges = (n + kRange - 1) / kRange;
  // Progress counts points; the hook runs on this thread only (ProgressReporter), and a cancel skips the ranges
  // not yet started.
  ProgressReporter progress(options.progress, n);
  const bool report = static_cast<bool>(options.progress);
  // Called from TBB workers: the stage is read-only; each range writes its own points (in and out may alias, so a
  // range's results go through a buffer until the fallback has read its inputs).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ranges, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    double x[3 * kRange];
    bernstein::NewtonLane flag[kRange];
    for (std::size_t g = r.begin(); g < r.end(); ++g) {
      if (report && progress.cancelled()) return;
      const std::size_t first = g * kRange;
      const std::size_t count = std::min(kRange, n - first);
      bernstein::newton_world(net, st, in + 3 * first, count, x, flag);
      for (std::size_t q = 0; q < count; ++q) {
        const std::size_t p = first + q;
        InverseStatus s = InverseStatus::Converged;
        switch (flag[q]) {
          case bernstein::NewtonLane::Converged: break;
          case bernstein::NewtonLane::Identity: s = InverseStatus::Identity; break;
          case bernstein::NewtonLane::NonFinite: s = InverseStatus::Failed; break;
          case bernstein::NewtonLane::Fallback: {
            const InverseResult res = inverse(Vec3(in[3 * p], in[3 * p + 1], in[3 * p + 2]), options);
            for (int c = 0; c < 3; ++c) x[3 * q + c] = res.point[c];
            s = res.status;
            break;
          }
        }
        if (status) status[p] = s;
      }
      std::copy(x, x + 3 * count, out + 3 * first);
      if (report) progress.advance(count);
    }
  });
  progress.throw_if_cancelled();
  progress.report(1.0);
  progress.throw_if_cancelled();
}

}  // namespace ffd::kernel
