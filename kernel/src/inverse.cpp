// Inverse map of a Bernstein stage (DESIGN.md §3). Batch path: Newton on (s,t,u) from the inverse of the
// lattice's least-squares affine part, SIMD lanes (one point per lane), blocks over cores. Points whose
// lanes do not converge inside the box take the robust scalar path: damped Newton with backtracking and
// box clamping, then Bézier subdivision (the control-net hull of a sub-box bounds its image; sub-boxes
// whose hull misses y are discarded), which also finds every preimage.
#include "ffd/kernel/lattice.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ffd::kernel {

namespace {

constexpr int kMaxBasis = kMaxDegree + 1;
// Newton iterations in the SIMD path before handing a lane to the scalar path.
constexpr int kLaneIterations = 10;
// Slack (stu units) within which a converged preimage counts as inside the closed box.
constexpr double kBoxSlack = 1e-10;
// Leaf size of the subdivision search (stu units): below it the map is close to affine and Newton from
// the leaf centre converges to the leaf's preimage.
constexpr double kLeafSize = 1.0 / 32.0;
// Two preimages closer than this (stu units) are the same.
constexpr double kSamePreimage = 1e-8;

struct NewtonOutcome {
  Vec3 stu;
  double residual;
  int iterations;
  bool converged;
};

// Damped Newton with backtracking line search on |F - y|, stu clamped to the box expanded by `clamp_slack`.
NewtonOutcome damped_newton(const BernsteinLattice& L, const Vec3& y, Vec3 stu, double tol, int max_it,
                            double clamp_slack) {
  Vec3 f;
  Mat3 D;
  L.map_and_local_derivatives(stu, f, D);
  double res = (f - y).norm();
  int it = 0;
  for (; it < max_it && res > tol; ++it) {
    const Eigen::PartialPivLU<Mat3> lu(D);
    Vec3 step = lu.solve(f - y);
    if (!step.allFinite()) break;
    double lambda = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls) {
      Vec3 cand = (stu - lambda * step).cwiseMax(Vec3::Constant(-clamp_slack)).cwiseMin(Vec3::Constant(1.0 + clamp_slack));
      Vec3 fc;
      Mat3 Dc;
      L.map_and_local_derivatives(cand, fc, Dc);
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
    const NewtonOutcome o = damped_newton(L, y, centre, tol, 60, kBoxSlack);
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

// ---- SIMD Newton -----------------------------------------------------------------------------------------
// GCC/Clang vector extensions: one value per lane, 8 doubles (one 512-bit register with FFD_NATIVE; the
// compiler splits it on narrower targets).

constexpr int kLanes = 8;
typedef double VD __attribute__((vector_size(8 * kLanes)));
typedef long VL __attribute__((vector_size(8 * kLanes)));

inline VD splat(double v) { return VD{} + v; }
// A NaN in `a` yields `b`: a singular Newton step lands on the clamp bound instead of poisoning the lane.
inline VD vmin(VD a, VD b) { return a < b ? a : b; }
inline VD vmax(VD a, VD b) { return a > b ? a : b; }

// Bernstein basis of degree n and its derivative, per lane.
inline void basis_deriv_lanes(int n, VD t, VD* b, VD* db) {
  const VD s = 1.0 - t;
  b[0] = splat(1.0);
  for (int d = 1; d <= n - 1; ++d) {
    VD saved = splat(0.0);
    for (int i = 0; i < d; ++i) {
      const VD tmp = b[i];
      b[i] = saved + s * tmp;
      saved = t * tmp;
    }
    b[d] = saved;
  }
  const double nn = n;
  db[0] = -nn * b[0];
  for (int i = 1; i < n; ++i) db[i] = nn * (b[i - 1] - b[i]);
  db[n] = nn * b[n - 1];
  VD saved = splat(0.0);
  for (int i = 0; i < n; ++i) {
    const VD tmp = b[i];
    b[i] = saved + s * tmp;
    saved = t * tmp;
  }
  b[n] = saved;
}

struct NetSoA {
  int l, m, n;
  std::vector<double> px, py, pz;
  // Displacement form (few control points moved): F = X0 + M stu + sum_moved B D.
  struct Moved {
    int i, j, k;
    double d[3];
  };
  std::vector<Moved> moved;
  bool sparse = false;
  double X0[3], M[9];  // M row-major
};

// F and [Fs Ft Fu] per lane: f[c] = F_c, d[3*c + a] = dF_c / d(stu)_a. Hierarchical contraction k → j → i.
inline void eval_lanes(const NetSoA& N, VD s, VD t, VD u, VD* f, VD* d) {
  VD bs[kMaxBasis], ds[kMaxBasis], bt[kMaxBasis], dt[kMaxBasis], bu[kMaxBasis], du[kMaxBasis];
  basis_deriv_lanes(N.l, s, bs, ds);
  basis_deriv_lanes(N.m, t, bt, dt);
  basis_deriv_lanes(N.n, u, bu, du);
  if (N.sparse) {
    for (int c = 0; c < 3; ++c) f[c] = N.X0[c] + N.M[3 * c] * s + N.M[3 * c + 1] * t + N.M[3 * c + 2] * u;
    for (int c = 0; c < 9; ++c) d[c] = splat(N.M[c]);
    for (const NetSoA::Moved& mv : N.moved) {
      const VD tu = bt[mv.j] * bu[mv.k];
      const VD b = bs[mv.i] * tu, bds = ds[mv.i] * tu;
      const VD sb = bs[mv.i] * bu[mv.k], bdt = sb * dt[mv.j];
      const VD bdu = bs[mv.i] * bt[mv.j] * du[mv.k];
      for (int c = 0; c < 3; ++c) {
        f[c] += b * mv.d[c];
        d[3 * c] += bds * mv.d[c];
        d[3 * c + 1] += bdt * mv.d[c];
        d[3 * c + 2] += bdu * mv.d[c];
      }
    }
    return;
  }
  for (int c = 0; c < 3; ++c) f[c] = splat(0.0);
  for (int c = 0; c < 9; ++c) d[c] = splat(0.0);
  const double* PX = N.px.data();
  const double* PY = N.py.data();
  const double* PZ = N.pz.data();
  int p = 0;
  for (int i = 0; i <= N.l; ++i) {
    VD ax{}, ay{}, az{}, atx{}, aty{}, atz{}, aux{}, auy{}, auz{};
    for (int j = 0; j <= N.m; ++j) {
      VD qx{}, qy{}, qz{}, qux{}, quy{}, quz{};
      for (int k = 0; k <= N.n; ++k, ++p) {
        qx += bu[k] * PX[p];
        qy += bu[k] * PY[p];
        qz += bu[k] * PZ[p];
        qux += du[k] * PX[p];
        quy += du[k] * PY[p];
        quz += du[k] * PZ[p];
      }
      ax += bt[j] * qx, ay += bt[j] * qy, az += bt[j] * qz;
      atx += dt[j] * qx, aty += dt[j] * qy, atz += dt[j] * qz;
      aux += bt[j] * qux, auy += bt[j] * quy, auz += bt[j] * quz;
    }
    f[0] += bs[i] * ax, f[1] += bs[i] * ay, f[2] += bs[i] * az;
    d[0] += ds[i] * ax, d[3] += ds[i] * ay, d[6] += ds[i] * az;
    d[1] += bs[i] * atx, d[4] += bs[i] * aty, d[7] += bs[i] * atz;
    d[2] += bs[i] * aux, d[5] += bs[i] * auy, d[8] += bs[i] * auz;
  }
}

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
                                  options.max_newton_iterations, kBoxSlack);
  r.iterations = o.iterations;
  if (!o.converged && options.subdivision_fallback) {
    std::vector<Vec3> found;
    subdivide_search(lattice_, y, tol, lattice_.as_volume(), Vec3::Zero(), Vec3::Ones(), 0, true, found);
    if (!found.empty()) {
      o.stu = found.front();
      o.residual = (lattice_.map_local(o.stu) - y).norm();
      o.converged = o.residual <= tol;
    }
  }
  if (o.converged && in_unit_cube(o.stu, kBoxSlack)) {
    r.point = fr.to_world(o.stu.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones()));
    r.residual = o.residual;
    r.status = InverseStatus::Converged;
    return r;
  }
  if (!local_) {
    r.status = InverseStatus::NoPreimage;
    return r;
  }
  r.status = options.subdivision_fallback ? InverseStatus::Failed : InverseStatus::Failed;
  return r;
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
  constexpr int W = kLanes;
  NetSoA N;
  N.l = lattice_.degree()[0];
  N.m = lattice_.degree()[1];
  N.n = lattice_.degree()[2];
  const int np = lattice_.num_control_points();
  N.px.resize(np);
  N.py.resize(np);
  N.pz.resize(np);
  for (int q = 0; q < np; ++q) {
    N.px[q] = lattice_.control_points()[q][0];
    N.py[q] = lattice_.control_points()[q][1];
    N.pz[q] = lattice_.control_points()[q][2];
  }
  for (int i = 0; i <= N.l; ++i)
    for (int j = 0; j <= N.m; ++j)
      for (int k = 0; k <= N.n; ++k) {
        const Vec3 disp = lattice_.displacement(i, j, k);
        if (disp != Vec3::Zero()) N.moved.push_back({i, j, k, {disp[0], disp[1], disp[2]}});
      }
  // About 20 operations per moved control point against 9 per control point for the full contraction.
  N.sparse = 20 * N.moved.size() < 9 * static_cast<std::size_t>(np);
  for (int c = 0; c < 3; ++c) {
    N.X0[c] = lattice_.frame().origin()[c];
    for (int a = 0; a < 3; ++a) N.M[3 * c + a] = lattice_.frame().axes()(c, a);
  }
  const double tol = options.tolerance_rel * lattice_.diameter();
  const double tol2 = tol * tol;
  const Mat3 Minv = lattice_.frame().inverse_axes();
  const Vec3 X0 = lattice_.frame().origin();
  const Mat3 SA = start_A_;
  const Vec3 SB = start_b_;

  auto block = [&](std::size_t first, int count) {
    VD yx, yy, yz, s, t, u;
    bool active[W];
    for (int w = 0; w < W; ++w) {
      const std::size_t p = first + std::min(w, count - 1);
      const Vec3 y(in[3 * p], in[3 * p + 1], in[3 * p + 2]);
      yx[w] = y[0], yy[w] = y[1], yz[w] = y[2];
      const bool outside = !in_unit_cube(Minv * (y - X0));
      active[w] = !(local_ && outside) && y.allFinite();
      const Vec3 s0 = (SA * (y - SB)).cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones());
      s[w] = s0[0], t[w] = s0[1], u[w] = s0[2];
    }
    VL done{};
    VD f[3], d[9];
    const VD lo = splat(-0.25), hi = splat(1.25);
    for (int it = 0; it < kLaneIterations; ++it) {
      eval_lanes(N, s, t, u, f, d);
      const VD rx = f[0] - yx, ry = f[1] - yy, rz = f[2] - yz;
      done = (rx * rx + ry * ry + rz * rz) <= tol2;
      bool all = true;
      for (int w = 0; w < W; ++w) all &= done[w] != 0 || !active[w];
      if (all) break;
      // Newton step: solve D δ = r by the adjugate (Cramer); converged lanes keep their point.
      const VD a = d[0], b = d[1], c = d[2], e = d[3], g = d[4], h = d[5], k = d[6], m = d[7], q = d[8];
      const VD c00 = g * q - h * m, c01 = h * k - e * q, c02 = e * m - g * k;
      const VD c10 = c * m - b * q, c11 = a * q - c * k, c12 = b * k - a * m;
      const VD c20 = b * h - c * g, c21 = c * e - a * h, c22 = a * g - b * e;
      const VD det = a * c00 + b * c01 + c * c02;
      const VD inv = done ? splat(0.0) : 1.0 / det;
      // Clamp to a slightly enlarged box: the polynomial is defined everywhere, and clamping keeps
      // far-off iterates from diverging (a NaN from a singular step clamps to the bounds).
      s = vmin(vmax(s - (c00 * rx + c10 * ry + c20 * rz) * inv, lo), hi);
      t = vmin(vmax(t - (c01 * rx + c11 * ry + c21 * rz) * inv, lo), hi);
      u = vmin(vmax(u - (c02 * rx + c12 * ry + c22 * rz) * inv, lo), hi);
    }
    for (int w = 0; w < count; ++w) {
      const std::size_t p = first + w;
      const Vec3 y(yx[w], yy[w], yz[w]);
      const Vec3 stu(s[w], t[w], u[w]);
      if (!active[w]) {
        const bool ok = y.allFinite();
        for (int c = 0; c < 3; ++c) out[3 * p + c] = ok ? y[c] : std::numeric_limits<double>::quiet_NaN();
        if (status) status[p] = ok ? InverseStatus::Identity : InverseStatus::Failed;
        continue;
      }
      if (done[w] && in_unit_cube(stu, kBoxSlack)) {
        const Vec3 x = lattice_.frame().to_world(stu.cwiseMax(Vec3::Zero()).cwiseMin(Vec3::Ones()));
        for (int c = 0; c < 3; ++c) out[3 * p + c] = x[c];
        if (status) status[p] = InverseStatus::Converged;
        continue;
      }
      const InverseResult r = inverse(y, options);
      for (int c = 0; c < 3; ++c) out[3 * p + c] = r.point[c];
      if (status) status[p] = r.status;
    }
  };

  const std::size_t blocks = (n + W - 1) / W;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      const std::size_t first = b * W;
      block(first, static_cast<int>(std::min<std::size_t>(W, n - first)));
    }
  });
}

}  // namespace ffd::kernel
