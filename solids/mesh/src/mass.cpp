// Mass properties of deformed mesh solids by the divergence theorem over the original triangles
// (see ffd/solids/mesh/mass.hpp for the method; docs/design.md §5). Paper notation inside the lattice part: s,t,u, P, l,m,n.
#include "ffd/solids/mesh/mass.hpp"

#include "ffd/kernel/bernstein/basis.hpp"
#include "ffd/kernel/bernstein/eval.hpp"
#include "ffd/kernel/progress.hpp"
#include "ffd/solids/mesh/quadrature.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <thread>

namespace ffd::solids {
namespace {

using kernel::Frame;
using kernel::Mat3;
using kernel::Vec3;

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Rule selection: the Taylor terms a rule of degree p ignores must stay below this fraction of the bound of the
/// integrand itself, i.e. below the rounding error of evaluating it.
constexpr double kRuleTolerance = 1e-16;
/// Rounding-error estimate of a sum: a few ulps per accumulated term (products of about ten roundings each).
constexpr double kRoundingUlps = 16.0;
/// The recovered net must reproduce the stage's map to this fraction of the sub-box image's size, or the
/// stage is not the polynomial it claims to be and the adaptive path is used instead.
constexpr double kNetCheckTolerance = 1e-9;
/// Partial sums per moment in the integrand loop (independent accumulators: shorter rounding chains, and loops the
/// compiler vectorises on any target).
constexpr int kLanes = 8;
/// Quadrature points gathered before a batch evaluation.
constexpr int kBatch = 1024;

// ---------------------------------------------------------------------------------------------------------------
// Accumulated moments about the reference point: [V, M1 x y z, M2 xx yy zz xy xz yz] before the 1/3, 1/4, 1/5.

struct Sums {
  // Moments and their Neumaier compensation: many small positive contributions added to a large running sum
  // would otherwise drift by up to (number of terms) * eps — 1e-11 relative for a million triangles.
  std::array<double, 10> m{};
  std::array<double, 10> comp{};
  double abs_v = 0.0;       // sum |terms| of the volume (rounding estimate)
  double rule_bound = 0.0;  // bound of neglected Taylor terms of the volume (degree-adaptive rules)
  double adapt_error = 0.0; // sum |level differences| of the volume (adaptive path)
  std::size_t points = 0, pieces = 0;
  int max_degree = 0, max_depth = 0;

  static void neumaier(double& sum, double& c, double x) {
    const double t = sum + x;
    c += std::abs(sum) >= std::abs(x) ? (sum - t) + x : (x - t) + sum;
    sum = t;
  }
  double value(int i) const { return m[i] + comp[i]; }
  // Adds another partial sum (compensated). Partial sums are kept small: each covers a few hundred points.
  void add(const Sums& o) {
    for (int i = 0; i < 10; ++i) {
      neumaier(m[i], comp[i], o.m[i]);
      comp[i] += o.comp[i];
    }
    abs_v += o.abs_v;
    rule_bound += o.rule_bound;
    adapt_error += o.adapt_error;
    points += o.points;
    pieces += o.pieces;
    max_degree = std::max(max_degree, o.max_degree);
    max_depth = std::max(max_depth, o.max_depth);
  }
  // One point's contribution (plain sum: callers accumulate a few points, then add() the partial sum):
  // weight w (includes the 1/2 of the unit triangle), y~ and c = y_a × y_b.
  void add_point(double w, const Vec3& y, const Vec3& c) {
    const double wq = w * y.dot(c);
    m[0] += wq;
    m[1] += wq * y.x();
    m[2] += wq * y.y();
    m[3] += wq * y.z();
    m[4] += wq * y.x() * y.x();
    m[5] += wq * y.y() * y.y();
    m[6] += wq * y.z() * y.z();
    m[7] += wq * y.x() * y.y();
    m[8] += wq * y.x() * y.z();
    m[9] += wq * y.y() * y.z();
    abs_v += std::abs(wq);
  }
};

Moments to_moments(const Sums& s) {
  Moments mo;
  mo.m0 = s.value(0) / 3.0;
  mo.m1 = Vec3(s.value(1), s.value(2), s.value(3)) / 4.0;
  mo.m2 << s.value(4), s.value(7), s.value(8), s.value(7), s.value(5), s.value(9), s.value(8), s.value(9), s.value(6);
  mo.m2 /= 5.0;
  return mo;
}

// ---------------------------------------------------------------------------------------------------------------
// Clipping a triangle (stu coordinates of a box) into the part inside [0,1]^3 and convex parts outside.

struct Poly {
  int n = 0;
  std::array<Vec3, 12> v;  // a triangle clipped by 6 planes has at most 9 vertices
  void push(const Vec3& p) { v[n++] = p; }
};

// Splits `in` by the plane stu[axis] = value into the part with sign*(stu[axis]-value) <= 0 ("kept") and the rest.
void split_poly(const Poly& in, int axis, double value, double sign, Poly& kept, Poly& cut) {
  kept.n = cut.n = 0;
  for (int i = 0; i < in.n; ++i) {
    const Vec3& a = in.v[i];
    const Vec3& b = in.v[(i + 1) % in.n];
    const double da = sign * (a[axis] - value), db = sign * (b[axis] - value);
    if (da <= 0) kept.push(a);
    if (da >= 0) cut.push(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double tau = da / (da - db);
      Vec3 p = a + tau * (b - a);
      p[axis] = value;  // exactly on the plane
      kept.push(p);
      cut.push(p);
    }
  }
  if (kept.n < 3) kept.n = 0;
  if (cut.n < 3) cut.n = 0;
}

// Inside part (convex) and up to six outside parts (convex), all in stu, same winding as the triangle.
void clip_to_unit_box(const Vec3 (&tri)[3], Poly& inside, std::vector<Poly>& outside) {
  outside.clear();
  inside.n = 0;
  for (const Vec3& p : tri) inside.push(p);
  Poly kept, cut;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // side 0: keep stu >= 0 (sign -1: -(x-0) <= 0); side 1: keep stu <= 1.
      const double value = side == 0 ? 0.0 : 1.0, sign = side == 0 ? -1.0 : 1.0;
      split_poly(inside, axis, value, sign, kept, cut);
      if (cut.n) outside.push_back(cut);
      inside = kept;
      if (!inside.n) return;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Majorant polynomials in h (coefficients >= 0) for the derivative bounds.

using Poly1 = std::vector<double>;

Poly1 conv(const Poly1& a, const Poly1& b) {
  if (a.empty() || b.empty()) return {};
  Poly1 r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
void add_to(Poly1& a, const Poly1& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
}
void max_to(Poly1& a, const Poly1& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] = std::max(a[i], b[i]);
}
double tail(const Poly1& a, int p, double h) {
  double s = 0.0, hk = 1.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (static_cast<int>(k) > p) s += a[k] * hk;
    hk *= h;
  }
  return s;
}
// Largest h in (0, 1] with tail(a, p, h) <= target (inf when it holds at h = 1).
double threshold(const Poly1& a, int p, double target) {
  if (tail(a, p, 1.0) <= target) return std::numeric_limits<double>::infinity();
  double lo = -70.0, hi = 0.0;  // log2 h
  if (tail(a, p, std::exp2(lo)) > target) return 0.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tail(a, p, std::exp2(mid)) <= target ? lo : hi) = mid;
  }
  return std::exp2(lo);
}

double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}
double falling(int d, int a) {  // d! / (d-a)!
  double f = 1.0;
  for (int i = 0; i < a; ++i) f *= d - i;
  return f;
}

// ---------------------------------------------------------------------------------------------------------------
// The lattice stage as a polynomial on the sub-box of its box the solid occupies: control net of y~ = F - r in
// sub-box coordinates sigma in [0,1]^3 (stu = lo + sigma * extent), vectorised evaluation of y~ and dy/dsigma,
// and the per-mask rule-degree thresholds.

class LocalPolynomial {
 public:
  // Returns nullopt when the stage does not reproduce its claimed polynomial on the sub-box.
  static std::optional<LocalPolynomial> build(const kernel::Stage& stage, const kernel::PolynomialPiece& piece,
                                              const Vec3& lo, const Vec3& hi, const Vec3& r);

  const Frame& box() const { return box_; }
  const Vec3& lo() const { return lo_; }
  const Vec3& inv_extent() const { return inv_ext_; }
  int exact_degree(int mask) const { return exact_[mask]; }
  // Smallest rule degree that is accurate to rounding for a piece of max extent h (sigma units) spanning `mask`.
  int rule_degree(int mask, double h, bool adapt) const {
    const int d = exact_[mask];
    if (!adapt) return d;
    const auto& t = thresholds_[mask];
    for (int p = 1; p < d; ++p)
      if (h <= t[p]) return p;
    return d;
  }
  // Bound of the volume integrand over the sub-box (A_0 of the volume family).
  double volume_integrand_bound() const { return a0_volume_; }

  // y~ at n points (f[c * stride + p]) and dy~/dsigma (d[(3c + a) * stride + p]), by the evaluation core.
  // Called from TBB workers: read-only.
  void eval(const double* s, const double* t, const double* u, std::size_t n, double* f, double* d,
            std::size_t stride) const {
    kernel::bernstein::evaluate_local(lane_net_.view(), s, t, u, n, f, d, stride);
  }

 private:
  void compute_thresholds();

  Frame box_;
  kernel::Degree deg_{1, 1, 1};
  Vec3 lo_, inv_ext_;
  std::array<std::vector<double>, 3> net_;  // y~ control net per component, k fastest
  kernel::bernstein::LaneNet<double> lane_net_;  // the same net for the evaluation core
  std::array<int, 8> exact_{};
  std::array<std::vector<double>, 8> thresholds_;
  double a0_volume_ = 0.0;
};

std::optional<LocalPolynomial> LocalPolynomial::build(const kernel::Stage& stage, const kernel::PolynomialPiece& piece,
                                                      const Vec3& lo, const Vec3& hi, const Vec3& r) {
  LocalPolynomial lp;
  lp.box_ = piece.box;
  lp.deg_ = piece.degree;
  lp.lo_ = lo;
  Vec3 ext = hi - lo;
  // A solid has positive extent along every axis; guard against a sliver of the box anyway.
  constexpr double kMinExtent = 1e-12;
  for (int d = 0; d < 3; ++d) ext[d] = std::max(ext[d], kMinExtent);
  lp.inv_ext_ = ext.cwiseInverse();
  const int L = lp.deg_[0], M = lp.deg_[1], N = lp.deg_[2];
  const int deg[3] = {L, M, N};
  // Interpolation at Chebyshev (Gauss) nodes, strictly inside the sub-box so no node sits on a box face.
  std::array<std::vector<double>, 3> nodes;
  std::array<Eigen::MatrixXd, 3> inv_vandermonde;
  for (int d = 0; d < 3; ++d) {
    const int n = deg[d];
    nodes[d].resize(n + 1);
    Eigen::MatrixXd V(n + 1, n + 1);
    std::vector<double> b(n + 1);
    for (int i = 0; i <= n; ++i) {
      nodes[d][i] = 0.5 * (1.0 - std::cos((2.0 * i + 1.0) * M_PI / (2.0 * n + 2.0)));
      kernel::bernstein_basis(n, nodes[d][i], b.data());
      for (int j = 0; j <= n; ++j) V(i, j) = b[j];
    }
    inv_vandermonde[d] = V.inverse();
  }
  const std::size_t count = std::size_t(L + 1) * (M + 1) * (N + 1);
  auto sigma_to_world = [&](const Vec3& sg) { return lp.box_.to_world(lo + sg.cwiseProduct(ext)); };
  std::vector<double> x(3 * count), y(3 * count);
  for (int i = 0; i <= L; ++i)
    for (int j = 0; j <= M; ++j)
      for (int k = 0; k <= N; ++k) {
        const std::size_t id = (std::size_t(i) * (M + 1) + j) * (N + 1) + k;
        const Vec3 p = sigma_to_world(Vec3(nodes[0][i], nodes[1][j], nodes[2][k]));
        for (int c = 0; c < 3; ++c) x[3 * id + c] = p[c];
      }
  stage.map(x.data(), y.data(), count);
  // Interpolate the displacement F(x) - x (small, and exactly 0 at rest), then add the identity's own net on the
  // sub-box (exact: the identity is affine in sigma, so its net is the image of the grid i/l, j/m, k/n) minus r.
  std::array<std::vector<double>, 3> disp;
  for (int c = 0; c < 3; ++c) {
    disp[c].resize(count);
    for (std::size_t id = 0; id < count; ++id) disp[c][id] = y[3 * id + c] - x[3 * id + c];
  }
  auto apply_axis = [&](std::vector<double>& f, int axis) {
    const int n = deg[axis];
    const int stride = axis == 0 ? (M + 1) * (N + 1) : (axis == 1 ? (N + 1) : 1);
    std::vector<double> tmp(n + 1);
    for (std::size_t base = 0; base < count; ++base) {
      const int idx_axis = static_cast<int>((base / stride) % (n + 1));
      if (idx_axis != 0) continue;
      for (int a = 0; a <= n; ++a) {
        double acc = 0.0;
        for (int b = 0; b <= n; ++b) acc += inv_vandermonde[axis](a, b) * f[base + std::size_t(b) * stride];
        tmp[a] = acc;
      }
      for (int a = 0; a <= n; ++a) f[base + std::size_t(a) * stride] = tmp[a];
    }
  };
  for (int c = 0; c < 3; ++c)
    for (int axis = 0; axis < 3; ++axis) apply_axis(disp[c], axis);
  for (int c = 0; c < 3; ++c) lp.net_[c].resize(count);
  for (int i = 0; i <= L; ++i)
    for (int j = 0; j <= M; ++j)
      for (int k = 0; k <= N; ++k) {
        const std::size_t id = (std::size_t(i) * (M + 1) + j) * (N + 1) + k;
        const Vec3 p0 = sigma_to_world(Vec3(double(i) / L, double(j) / M, double(k) / N));
        for (int c = 0; c < 3; ++c) lp.net_[c][id] = (p0[c] - r[c]) + disp[c][id];
      }
  {
    std::vector<Vec3> points(count);
    for (std::size_t id = 0; id < count; ++id) points[id] = Vec3(lp.net_[0][id], lp.net_[1][id], lp.net_[2][id]);
    lp.lane_net_ = kernel::bernstein::LaneNet<double>(lp.deg_, points);
  }

  // Check the net against the stage at a few points of the sub-box (deterministic).
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double image_size = 0.0;
  {
    Vec3 lo_img = Vec3::Constant(std::numeric_limits<double>::infinity()), hi_img = -lo_img;
    for (std::size_t id = 0; id < count; ++id) {
      const Vec3 q(lp.net_[0][id], lp.net_[1][id], lp.net_[2][id]);
      lo_img = lo_img.cwiseMin(q);
      hi_img = hi_img.cwiseMax(q);
    }
    image_size = (hi_img - lo_img).norm();
  }
  double s[kLanes], t[kLanes], u[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    s[l] = 0.05 + 0.9 * uni(rng);
    t[l] = 0.05 + 0.9 * uni(rng);
    u[l] = 0.05 + 0.9 * uni(rng);
  }
  double ye[3][kLanes];
  lp.eval(s, t, u, kLanes, &ye[0][0], nullptr, kLanes);
  for (int l = 0; l < kLanes; ++l) {
    const Vec3 yt = stage.map(sigma_to_world(Vec3(s[l], t[l], u[l]))) - r;
    const Vec3 yn(ye[0][l], ye[1][l], ye[2][l]);
    if (!((yt - yn).norm() <= kNetCheckTolerance * std::max(image_size, 1e-300))) return std::nullopt;
  }
  lp.compute_thresholds();
  return lp;
}

void LocalPolynomial::compute_thresholds() {
  const int L = deg_[0], M = deg_[1], N = deg_[2];
  const int deg[3] = {L, M, N};
  const std::size_t sz = std::size_t(L + 1) * (M + 1) * (N + 1);
  auto aidx = [&](int a, int b, int c) { return (std::size_t(a) * (M + 1) + b) * (N + 1) + c; };
  // Mbound[comp][alpha]: bound of |d^alpha y~_comp| over the sub-box: falling factorials times max |Delta^alpha net|.
  std::array<std::vector<double>, 3> mb;
  for (int comp = 0; comp < 3; ++comp) {
    mb[comp].assign(sz, 0.0);
    const std::vector<double>& c0 = net_[comp];
    std::vector<double> d1, d2, d3;
    for (int a = 0; a <= L; ++a) {
      // d1 = Delta_s^a net: dims (L+1-a) x (M+1) x (N+1)
      if (a == 0) {
        d1 = c0;
      } else {
        std::vector<double> nd(std::size_t(L + 1 - a) * (M + 1) * (N + 1));
        for (int i = 0; i <= L - a; ++i)
          for (int j = 0; j <= M; ++j)
            for (int k = 0; k <= N; ++k)
              nd[(std::size_t(i) * (M + 1) + j) * (N + 1) + k] =
                  d1[(std::size_t(i + 1) * (M + 1) + j) * (N + 1) + k] - d1[(std::size_t(i) * (M + 1) + j) * (N + 1) + k];
        d1.swap(nd);
      }
      const int ni = L + 1 - a;
      for (int b = 0; b <= M; ++b) {
        if (b == 0) {
          d2 = d1;
        } else {
          const int nj = M + 2 - b;  // previous j extent
          std::vector<double> nd(std::size_t(ni) * (nj - 1) * (N + 1));
          for (int i = 0; i < ni; ++i)
            for (int j = 0; j < nj - 1; ++j)
              for (int k = 0; k <= N; ++k)
                nd[(std::size_t(i) * (nj - 1) + j) * (N + 1) + k] =
                    d2[(std::size_t(i) * nj + j + 1) * (N + 1) + k] - d2[(std::size_t(i) * nj + j) * (N + 1) + k];
          d2.swap(nd);
        }
        const int nj = M + 1 - b;
        for (int c = 0; c <= N; ++c) {
          if (c == 0) {
            d3 = d2;
          } else {
            const int nk = N + 2 - c;
            std::vector<double> nd(std::size_t(ni) * nj * (nk - 1));
            for (int i = 0; i < ni; ++i)
              for (int j = 0; j < nj; ++j)
                for (int k = 0; k < nk - 1; ++k)
                  nd[(std::size_t(i) * nj + j) * (nk - 1) + k] =
                      d3[(std::size_t(i) * nj + j) * nk + k + 1] - d3[(std::size_t(i) * nj + j) * nk + k];
            d3.swap(nd);
          }
          double mx = 0.0;
          for (double v : d3) mx = std::max(mx, std::abs(v));
          // Rounding noise of the recovered net is kept: it can only raise the degree chosen (conservative).
          mb[comp][aidx(a, b, c)] = falling(L, a) * falling(M, b) * falling(N, c) * mx;
        }
      }
    }
  }
  for (int mask = 0; mask < 8; ++mask) {
    int Lm = 0;
    for (int d = 0; d < 3; ++d)
      if (mask & (1 << d)) Lm += deg[d];
    exact_[mask] = std::max(1, 5 * Lm - 2);
    auto active = [&](int a, int b, int c) {
      return (a == 0 || (mask & 1)) && (b == 0 || (mask & 2)) && (c == 0 || (mask & 4));
    };
    // A_k for y~_comp and for D_comp,dir = d y~_comp / d sigma_dir.
    std::array<Poly1, 3> ay;
    std::array<std::array<Poly1, 3>, 3> ad;  // [comp][dir]
    for (int comp = 0; comp < 3; ++comp) {
      ay[comp].assign(Lm + 1, 0.0);
      for (int dir = 0; dir < 3; ++dir) ad[comp][dir].assign(Lm + 1, 0.0);
      for (int a = 0; a <= L; ++a)
        for (int b = 0; b <= M; ++b)
          for (int c = 0; c <= N; ++c) {
            if (!active(a, b, c)) continue;
            const int k = a + b + c;
            const double inv_fact = 1.0 / (factorial(a) * factorial(b) * factorial(c));
            ay[comp][k] += mb[comp][aidx(a, b, c)] * inv_fact;
            const int sh[3][3] = {{a + 1, b, c}, {a, b + 1, c}, {a, b, c + 1}};
            for (int dir = 0; dir < 3; ++dir) {
              if (sh[dir][0] > L || sh[dir][1] > M || sh[dir][2] > N) continue;
              ad[comp][dir][k] += mb[comp][aidx(sh[dir][0], sh[dir][1], sh[dir][2])] * inv_fact;
            }
          }
    }
    // cof(D)_ab = D_{a1 b1} D_{a2 b2} - D_{a1 b2} D_{a2 b1} (cyclic indices); the volume integrand
    // g = sum_a y~_a sum_b cof_ab n_b with |n_b| <= 1.
    Poly1 g;
    for (int a = 0; a < 3; ++a) {
      const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
      for (int b = 0; b < 3; ++b) {
        const int b1 = (b + 1) % 3, b2 = (b + 2) % 3;
        Poly1 cof = conv(ad[a1][b1], ad[a2][b2]);
        add_to(cof, conv(ad[a1][b2], ad[a2][b1]));
        add_to(g, conv(ay[a], cof));
      }
    }
    Poly1 ymax;
    for (int comp = 0; comp < 3; ++comp) max_to(ymax, ay[comp]);
    const Poly1 g1 = conv(ymax, g);
    const Poly1 g2 = conv(ymax, g1);
    if (mask == 7) a0_volume_ = g.empty() ? 0.0 : g[0];
    auto& th = thresholds_[mask];
    th.assign(exact_[mask] + 1, std::numeric_limits<double>::infinity());
    for (int p = 1; p < exact_[mask]; ++p) {
      double t = std::numeric_limits<double>::infinity();
      for (const Poly1* f : std::array<const Poly1*, 3>{&g, &g1, &g2}) {
        if (f->empty() || !((*f)[0] > 0.0)) continue;
        t = std::min(t, threshold(*f, p, kRuleTolerance * (*f)[0]));
      }
      th[p] = t;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Exact path.

struct ExactContext {
  const TriangleMesh* mesh = nullptr;
  const LocalPolynomial* poly = nullptr;  // null: no polynomial stage (the identity everywhere)
  const std::vector<Vec3>* stu = nullptr; // per vertex, when poly
  Vec3 r = Vec3::Zero();
  bool adapt = true;
  std::array<const TriangleRule*, kMaxTriangleRuleDegree + 1> rules{};
};

// Point buffer of the lattice part, evaluated in batches; y~ and its derivatives land in f and d.
struct Batch {
  std::vector<double> s, t, u, w, ns, nt, nu;
  std::vector<double> f, d;  // 3 and 9 rows of `stride` values
  int n = 0;
  int capacity = 0;  // points gathered before an evaluation; the arrays hold kLanes more for padding
  std::size_t stride = 0;
  explicit Batch(int largest_rule) : capacity(std::max(kBatch, largest_rule)) {
    stride = static_cast<std::size_t>(capacity + kLanes);
    for (auto* v : {&s, &t, &u, &w, &ns, &nt, &nu}) v->resize(stride);
    f.resize(3 * stride);
    d.resize(9 * stride);
  }
};

void flush(const LocalPolynomial& lp, Batch& b, Sums& sums) {
  if (b.n == 0) return;
  // Pad to a whole number of kLanes with zero-weight copies of the last point.
  const int padded = (b.n + kLanes - 1) / kLanes * kLanes;
  for (int i = b.n; i < padded; ++i) {
    b.s[i] = b.s[b.n - 1];
    b.t[i] = b.t[b.n - 1];
    b.u[i] = b.u[b.n - 1];
    b.w[i] = 0.0;
    b.ns[i] = b.nt[i] = b.nu[i] = 0.0;
  }
  lp.eval(b.s.data(), b.t.data(), b.u.data(), static_cast<std::size_t>(padded), b.f.data(), b.d.data(), b.stride);
  const std::size_t S = b.stride;
  const double* Y = b.f.data();
  const double* D = b.d.data();  // D[(3c + a) S + p] = dy~_c / dsigma_a
  double acc[11][kLanes] = {};
  for (int base = 0; base < padded; base += kLanes) {
    for (int l = 0; l < kLanes; ++l) {
      const int p = base + l;
      const double sx = D[0 * S + p], sy = D[3 * S + p], sz = D[6 * S + p];
      const double tx = D[1 * S + p], ty = D[4 * S + p], tz = D[7 * S + p];
      const double ux = D[2 * S + p], uy = D[5 * S + p], uz = D[8 * S + p];
      const double ns = b.ns[p], nt = b.nt[p], nu = b.nu[p];
      // c = ns (Dt × Du) + nt (Du × Ds) + nu (Ds × Dt) = cof(D) N_sigma = y_a × y_b.
      const double c0 = ns * (ty * uz - tz * uy) + nt * (uy * sz - uz * sy) + nu * (sy * tz - sz * ty);
      const double c1 = ns * (tz * ux - tx * uz) + nt * (uz * sx - ux * sz) + nu * (sz * tx - sx * tz);
      const double c2 = ns * (tx * uy - ty * ux) + nt * (ux * sy - uy * sx) + nu * (sx * ty - sy * tx);
      const double yx = Y[p], yy = Y[S + p], yz = Y[2 * S + p];
      const double wq = b.w[p] * (yx * c0 + yy * c1 + yz * c2);
      acc[0][l] += wq;
      acc[1][l] += wq * yx;
      acc[2][l] += wq * yy;
      acc[3][l] += wq * yz;
      acc[4][l] += wq * yx * yx;
      acc[5][l] += wq * yy * yy;
      acc[6][l] += wq * yz * yz;
      acc[7][l] += wq * yx * yy;
      acc[8][l] += wq * yx * yz;
      acc[9][l] += wq * yy * yz;
      acc[10][l] += std::abs(wq);
    }
  }
  Sums part;
  for (int q = 0; q < 10; ++q)
    for (int l = 0; l < kLanes; ++l) part.m[q] += acc[q][l];
  for (int l = 0; l < kLanes; ++l) part.abs_v += acc[10][l];
  sums.add(part);
  sums.points += b.n;
  b.n = 0;
}

// Identity part: y = x, c = e1 × e2 constant; degree <= 3 integrands, the 4-point rule is exact.
void integrate_identity(const ExactContext& ctx, const Vec3& x0, const Vec3& x1, const Vec3& x2, Sums& sums) {
  const TriangleRule& rule = *ctx.rules[3];
  const Vec3 e1 = x1 - x0, e2 = x2 - x0;
  const Vec3 c = e1.cross(e2);
  Sums part;
  for (std::size_t q = 0; q < rule.weights.size(); ++q) {
    const Vec3 y = x0 + rule.points[q][0] * e1 + rule.points[q][1] * e2 - ctx.r;
    part.add_point(0.5 * rule.weights[q], y, c);
  }
  sums.add(part);
  sums.points += rule.weights.size();
  sums.pieces += 1;
  sums.max_degree = std::max(sums.max_degree, 3);
}

// Lattice part of a piece given by convex polygon vertices in stu: fan triangles, sigma coordinates, rule choice.
void integrate_lattice_poly(const ExactContext& ctx, const Poly& poly, Batch& batch, Sums& sums) {
  const LocalPolynomial& lp = *ctx.poly;
  for (int f = 1; f + 1 < poly.n; ++f) {
    const Vec3 sg[3] = {(poly.v[0] - lp.lo()).cwiseProduct(lp.inv_extent()),
                        (poly.v[f] - lp.lo()).cwiseProduct(lp.inv_extent()),
                        (poly.v[f + 1] - lp.lo()).cwiseProduct(lp.inv_extent())};
    const Vec3 e1 = sg[1] - sg[0], e2 = sg[2] - sg[0];
    const Vec3 nsig = e1.cross(e2);
    if (nsig.squaredNorm() == 0.0) continue;  // zero area: no contribution
    const Vec3 cen = (sg[0] + sg[1] + sg[2]) / 3.0;
    Vec3 h = Vec3::Zero();
    for (const Vec3& p : sg) h = h.cwiseMax((p - cen).cwiseAbs());
    int mask = 0;
    for (int d = 0; d < 3; ++d)
      if (h[d] > 0.0) mask |= 1 << d;
    const int p = lp.rule_degree(mask, h.maxCoeff(), ctx.adapt);
    const TriangleRule& rule = *ctx.rules[p];
    const int np = static_cast<int>(rule.weights.size());
    if (batch.n + np > batch.capacity) flush(lp, batch, sums);
    for (int q = 0; q < np; ++q) {
      const Vec3 pt = sg[0] + rule.points[q][0] * e1 + rule.points[q][1] * e2;
      const int i = batch.n++;
      batch.s[i] = pt.x();
      batch.t[i] = pt.y();
      batch.u[i] = pt.z();
      batch.w[i] = 0.5 * rule.weights[q];
      batch.ns[i] = nsig.x();
      batch.nt[i] = nsig.y();
      batch.nu[i] = nsig.z();
    }
    if (p < lp.exact_degree(mask)) sums.rule_bound += kRuleTolerance * lp.volume_integrand_bound() * nsig.norm();
    sums.pieces += 1;
    sums.max_degree = std::max(sums.max_degree, std::max(p, 1));
  }
}

void integrate_exact_triangle(const ExactContext& ctx, std::size_t t, Batch& batch, Sums& sums,
                              std::vector<Poly>& outside) {
  const auto& tri = ctx.mesh->triangles[t];
  const Vec3& x0 = ctx.mesh->vertices[tri[0]];
  const Vec3& x1 = ctx.mesh->vertices[tri[1]];
  const Vec3& x2 = ctx.mesh->vertices[tri[2]];
  if (!ctx.poly) {
    integrate_identity(ctx, x0, x1, x2, sums);
    return;
  }
  const Vec3 st[3] = {(*ctx.stu)[tri[0]], (*ctx.stu)[tri[1]], (*ctx.stu)[tri[2]]};
  bool all_in = true;
  for (const Vec3& p : st) all_in = all_in && kernel::in_unit_cube(p);
  if (all_in) {
    Poly poly;
    for (const Vec3& p : st) poly.push(p);
    integrate_lattice_poly(ctx, poly, batch, sums);
    return;
  }
  for (int d = 0; d < 3; ++d) {
    if ((st[0][d] <= 0 && st[1][d] <= 0 && st[2][d] <= 0) || (st[0][d] >= 1 && st[1][d] >= 1 && st[2][d] >= 1)) {
      integrate_identity(ctx, x0, x1, x2, sums);
      return;
    }
  }
  Poly inside;
  clip_to_unit_box(st, inside, outside);
  if (inside.n) integrate_lattice_poly(ctx, inside, batch, sums);
  const Frame& box = ctx.poly->box();
  for (const Poly& o : outside) {
    const Vec3 w0 = box.to_world(o.v[0]);
    for (int f = 1; f + 1 < o.n; ++f) integrate_identity(ctx, w0, box.to_world(o.v[f]), box.to_world(o.v[f + 1]), sums);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Adaptive path: any stack, through DeformationStack::map_and_jacobian.

struct AdaptiveContext {
  const TriangleMesh* mesh = nullptr;
  const kernel::DeformationStack* stack = nullptr;
  std::optional<kernel::PolynomialPiece> piece;  // first stage, when polynomial: split along its box
  Vec3 r = Vec3::Zero();
  // The estimate compares a rule of degree p with one of degree p + 2 on the same triangle; triangles whose
  // image crosses a later local stage's box (a kink of the map: C0/C1 there) are subdivided, with low-degree
  // rules past the first levels (a kink gains nothing from high degree).
  const TriangleRule* low = nullptr;
  const TriangleRule* high = nullptr;
  const TriangleRule* kink_low = nullptr;
  const TriangleRule* kink_high = nullptr;
  std::size_t first_kink_stage = 0;  // stages from here on may have a box boundary inside the solid's image
  int max_depth = 10;
  double tol_rel = 1e-10;
  double scale[3] = {1, 1, 1};  // V, |M1|, |M2| scales for the comparisons
  double total_area = 1.0;
};

// The rule on a triangle through the stages one by one (chain rule), noting in `straddle` whether the
// intermediate images of the points fall on both sides of a later local stage's box boundary.
Sums rule_on(const AdaptiveContext& ctx, const TriangleRule& rule, const Vec3& x0, const Vec3& x1, const Vec3& x2,
             bool& straddle) {
  Sums s;
  const Vec3 e1 = x1 - x0, e2 = x2 - x0;
  const std::size_t ns = ctx.stack->size();
  unsigned in_mask = 0, out_mask = 0;  // per stage (first 32), seen inside / outside its box
  Vec3 y, y2;
  Mat3 J, Jk;
  for (std::size_t q = 0; q < rule.weights.size(); ++q) {
    y = x0 + rule.points[q][0] * e1 + rule.points[q][1] * e2;
    J = Mat3::Identity();
    for (std::size_t k = 0; k < ns; ++k) {
      const kernel::Stage& st = ctx.stack->stage(k);
      if (k >= ctx.first_kink_stage && k < 32 && !st.is_global()) {
        const bool inside = kernel::in_unit_cube(st.region().to_local(y));
        (inside ? in_mask : out_mask) |= 1u << k;
      }
      st.map_and_jacobian(y, y2, Jk);
      J = Jk * J;
      y = y2;
    }
    const Vec3 c = (J * e1).cross(J * e2);
    s.add_point(0.5 * rule.weights[q], y - ctx.r, c);
  }
  // The vertices and edge midpoints too: a box face that cuts the triangle separates its vertices, while it
  // can slip between the quadrature points near a corner.
  if (ns > ctx.first_kink_stage) {
    const Vec3 extra[6] = {x0, x1, x2, x0 + 0.5 * e1, x0 + 0.5 * e2, x0 + 0.5 * (e1 + e2)};
    for (const Vec3& p : extra) {
      y = p;
      for (std::size_t k = 0; k < ns; ++k) {
        const kernel::Stage& st = ctx.stack->stage(k);
        if (k >= ctx.first_kink_stage && k < 32 && !st.is_global()) {
          const bool inside = kernel::in_unit_cube(st.region().to_local(y));
          (inside ? in_mask : out_mask) |= 1u << k;
        }
        if (k + 1 < ns) y = st.map(y);
      }
    }
  }
  straddle = (in_mask & out_mask) != 0;
  s.points = rule.weights.size();
  s.pieces = 1;
  return s;
}

double level_difference(const AdaptiveContext& ctx, const Sums& a, const Sums& b) {
  double d = std::abs(a.value(0) - b.value(0)) / ctx.scale[0];
  for (int i = 1; i <= 3; ++i) d = std::max(d, std::abs(a.value(i) - b.value(i)) / ctx.scale[1]);
  for (int i = 4; i <= 9; ++i) d = std::max(d, std::abs(a.value(i) - b.value(i)) / ctx.scale[2]);
  return d;
}

// Returns the finer rule's sums with the estimate |Q_p - Q_{p+2}| of the volume in adapt_error; subdivides
// (1 -> 4, tolerance shared by area) while the rules disagree or the triangle straddles a kink.
Sums adapt(const AdaptiveContext& ctx, const Vec3& x0, const Vec3& x1, const Vec3& x2, double tol, int depth,
           bool kink_parent) {
  const bool kink_rules = kink_parent && depth > 2;
  bool straddle_a = false, straddle_b = false;
  const Sums a = rule_on(ctx, kink_rules ? *ctx.kink_low : *ctx.low, x0, x1, x2, straddle_a);
  Sums b = rule_on(ctx, kink_rules ? *ctx.kink_high : *ctx.high, x0, x1, x2, straddle_b);
  const bool straddle = straddle_a || straddle_b;
  const double diff = level_difference(ctx, a, b);
  if ((!straddle && diff <= tol) || depth >= ctx.max_depth) {
    // At a kink the two rules see the same jump, so their difference understates the error of a leaf that still
    // straddles it (seen by a factor up to ~1.5 in tests): widen that estimate.
    constexpr double kKinkSafety = 4.0;
    b.adapt_error = std::abs(a.value(0) - b.value(0)) * (straddle ? kKinkSafety : 1.0);
    b.points += a.points;
    b.max_depth = depth;
    return b;
  }
  const Vec3 m01 = 0.5 * (x0 + x1), m12 = 0.5 * (x1 + x2), m20 = 0.5 * (x2 + x0);
  const Vec3 kids[4][3] = {{x0, m01, m20}, {m01, x1, m12}, {m20, m12, x2}, {m12, m20, m01}};
  Sums out;
  out.points = a.points + b.points;
  for (int i = 0; i < 4; ++i) {
    Sums k = adapt(ctx, kids[i][0], kids[i][1], kids[i][2], 0.25 * tol, depth + 1, straddle);
    out.add(k);
  }
  return out;
}

template <class F>
void for_each_adaptive_piece(const AdaptiveContext& ctx, std::size_t t, std::vector<Poly>& outside, F&& f) {
  const auto& tri = ctx.mesh->triangles[t];
  const Vec3& x0 = ctx.mesh->vertices[tri[0]];
  const Vec3& x1 = ctx.mesh->vertices[tri[1]];
  const Vec3& x2 = ctx.mesh->vertices[tri[2]];
  if (!ctx.piece) {
    f(x0, x1, x2);
    return;
  }
  const Frame& box = ctx.piece->box;
  const Vec3 st[3] = {box.to_local(x0), box.to_local(x1), box.to_local(x2)};
  bool all_in = true;
  for (const Vec3& p : st) all_in = all_in && kernel::in_unit_cube(p);
  if (all_in) {
    f(x0, x1, x2);
    return;
  }
  Poly inside;
  clip_to_unit_box(st, inside, outside);
  auto fan = [&](const Poly& p) {
    const Vec3 w0 = box.to_world(p.v[0]);
    for (int k = 1; k + 1 < p.n; ++k) f(w0, box.to_world(p.v[k]), box.to_world(p.v[k + 1]));
  };
  if (inside.n) fan(inside);
  for (const Poly& o : outside) fan(o);
}

// ---------------------------------------------------------------------------------------------------------------

Vec3 reference_point(const TriangleMesh& mesh, const kernel::DeformationStack& stack) {
  std::vector<double> y(3 * mesh.vertices.size());
  stack.map(mesh.vertices.front().data(), y.data(), mesh.vertices.size());
  Box3 b;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) b.extend(Vec3(y[3 * i], y[3 * i + 1], y[3 * i + 2]));
  return 0.5 * (b.lo + b.hi);
}

/// Sums over the triangles [0, n) in TBB chunks of `grain`: body(range, acc) adds a chunk to acc and returns it.
template <class Body>
Sums reduce_triangles(std::size_t n, std::size_t grain, Body&& body) {
  return tbb::parallel_reduce(tbb::blocked_range<std::size_t>(0, n, grain), Sums{}, body, [](Sums a, const Sums& b) {
    a.add(b);
    return a;
  });
}

MassProperties finish(const Sums& s, const Vec3& r, double density, double error_estimate, std::string method) {
  MassProperties p = mass_properties_from_moments(to_moments(s), density);
  p.centroid += r;
  p.error_estimate = error_estimate;
  p.method = std::move(method);
  return p;
}

/// The report's properties and counts from the sums: the relative error estimate is the rounding bound plus
/// `quadrature_error` (the rules' bound, or the adaptive estimate; volume units) over |V|.
void fill_report(MeshMassReport& report, const Sums& total, const Vec3& r, double density, double quadrature_error,
                 const char* method, bool exact) {
  const double volume = total.value(0) / 3.0;
  const double round = kRoundingUlps * kEps * total.abs_v / 3.0;
  const double err = volume != 0.0 ? (round + quadrature_error) / std::abs(volume) : std::numeric_limits<double>::infinity();
  report.properties = finish(total, r, density, err, method);
  report.exact = exact;
  report.pieces = total.pieces;
  report.quadrature_points = total.points;
  report.moments_about_reference = to_moments(total);
}

}  // namespace

MeshMassReport mesh_mass_properties(const TriangleMesh& mesh, const kernel::DeformationStack& stack,
                                    const MassOptions& options, const MeshMassTuning& tuning) {
  if (mesh.triangles.empty() || mesh.vertices.empty())
    throw kernel::InvalidArgument("mesh_mass_properties: the mesh has no triangles");
  if (!(std::isfinite(options.density) && options.density > 0.0))
    throw kernel::InvalidArgument("mesh_mass_properties: density must be finite and positive");
  if (!(options.relative_tolerance > 0.0))
    throw kernel::InvalidArgument("mesh_mass_properties: relative_tolerance must be positive");
  if (tuning.adaptive_rule_degree < 1 || tuning.adaptive_rule_degree > kMaxTriangleRuleDegree)
    throw kernel::InvalidArgument("mesh_mass_properties: adaptive_rule_degree out of range");

  MeshMassReport report;
  report.triangles = mesh.triangles.size();
  const Vec3 r = reference_point(mesh, stack);
  report.reference_point = r;
  kernel::ProgressReporter progress(options.progress, mesh.triangles.size());
  constexpr std::size_t kGrain = 512;

  // Exact path: no stage, or one stage with a polynomial piece whose net the stage reproduces.
  std::optional<LocalPolynomial> local;
  std::vector<Vec3> stu;
  bool exact = stack.empty();
  if (stack.size() == 1) {
    if (auto piece = stack.stage(0).polynomial_piece()) {
      stu.resize(mesh.vertices.size());
      Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        stu[i] = piece->box.to_local(mesh.vertices[i]);
        lo = lo.cwiseMin(stu[i]);
        hi = hi.cwiseMax(stu[i]);
      }
      lo = lo.cwiseMax(Vec3::Zero());
      hi = hi.cwiseMin(Vec3::Ones());
      if ((lo.array() >= hi.array()).any()) {
        exact = true;  // the solid misses the box: the identity everywhere
      } else {
        local = LocalPolynomial::build(stack.stage(0), *piece, lo, hi, r);
        exact = local.has_value();
      }
    }
  }

  if (exact) {
    ExactContext ctx;
    ctx.mesh = &mesh;
    ctx.poly = local ? &*local : nullptr;
    ctx.stu = &stu;
    ctx.r = r;
    ctx.adapt = tuning.adapt_degree;
    int max_needed = 3;
    if (local)
      for (int mask = 0; mask < 8; ++mask) max_needed = std::max(max_needed, local->exact_degree(mask));
    if (max_needed > kMaxTriangleRuleDegree)
      throw kernel::InvalidArgument("mesh_mass_properties: lattice degree too high for the exact rules");
    int largest_rule = 0;
    for (int d = 0; d <= max_needed; ++d) {
      ctx.rules[d] = &triangle_rule(d);
      largest_rule = std::max(largest_rule, static_cast<int>(ctx.rules[d]->weights.size()));
    }
    const Sums total = reduce_triangles(mesh.triangles.size(), kGrain, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
          if (progress.cancelled()) return acc;
          Batch batch(largest_rule);
          std::vector<Poly> outside;
          outside.reserve(8);
          for (std::size_t t = range.begin(); t != range.end(); ++t) integrate_exact_triangle(ctx, t, batch, acc, outside);
          if (ctx.poly) flush(*ctx.poly, batch, acc);
          progress.advance(range.size());
          return acc;
        });
    if (progress.cancelled()) throw Cancelled();
    fill_report(report, total, r, options.density, total.rule_bound / 3.0, "divergence_theorem_exact_gauss", true);
    report.max_rule_degree = total.max_degree;
    return report;
  }

  // Adaptive path.
  AdaptiveContext ctx;
  ctx.mesh = &mesh;
  ctx.stack = &stack;
  ctx.piece = stack.stage(0).polynomial_piece();
  ctx.r = r;
  const int p = tuning.adaptive_rule_degree;
  ctx.low = &triangle_rule(p);
  ctx.high = &triangle_rule(std::min(p + 2, kMaxTriangleRuleDegree));
  ctx.kink_low = &triangle_rule(3);
  ctx.kink_high = &triangle_rule(5);
  // The first stage's box is split along exactly (planes in the source space); later boxes are curved there.
  ctx.first_kink_stage = ctx.piece ? 1 : 0;
  ctx.max_depth = tuning.max_adaptive_depth;
  ctx.tol_rel = options.relative_tolerance;
  double total_area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    total_area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  ctx.total_area = total_area > 0 ? total_area : 1.0;
  // The finer rule on every piece gives the scales the comparisons are measured against.
  const Sums level0 = reduce_triangles(mesh.triangles.size(), kGrain, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
        std::vector<Poly> outside;
        bool straddle = false;
        for (std::size_t t = range.begin(); t != range.end(); ++t)
          for_each_adaptive_piece(ctx, t, outside, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
            acc.add(rule_on(ctx, *ctx.high, a, b, c, straddle));
          });
        return acc;
      });
  Box3 img;
  {
    std::vector<double> y(3 * mesh.vertices.size());
    stack.map(mesh.vertices.front().data(), y.data(), mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) img.extend(Vec3(y[3 * i], y[3 * i + 1], y[3 * i + 2]));
  }
  const double R = std::max(img.diagonal(), 1e-300);
  const double vscale = std::max(std::abs(level0.value(0)), 1e-300);
  ctx.scale[0] = vscale;
  ctx.scale[1] = vscale * R;
  ctx.scale[2] = vscale * R * R;
  const Sums total = reduce_triangles(mesh.triangles.size(), 16, [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
        if (progress.cancelled()) return acc;
        std::vector<Poly> outside;
        for (std::size_t t = range.begin(); t != range.end(); ++t) {
          for_each_adaptive_piece(ctx, t, outside, [&](const Vec3& a, const Vec3& b, const Vec3& c) {
            const double area = 0.5 * (b - a).cross(c - a).norm();
            const double tol = ctx.tol_rel * area / ctx.total_area;
            acc.add(adapt(ctx, a, b, c, tol, 0, false));
          });
        }
        progress.advance(range.size());
        return acc;
      });
  if (progress.cancelled()) throw Cancelled();
  fill_report(report, total, r, options.density, total.adapt_error / 3.0, "divergence_theorem_adaptive", false);
  report.max_rule_degree = ctx.high->degree;
  report.max_depth = total.max_depth;
  return report;
}

}  // namespace ffd::solids
