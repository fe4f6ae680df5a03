// The local polynomial net of a lattice stage and its rule thresholds (see local_polynomial.hpp).
#include "local_polynomial.hpp"

#include "majorant.hpp"
#include "sums.hpp"

#include "ffd/kernel/bernstein/basis.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace ffd::solids::detail::mass {
namespace {

/// The recovered net must reproduce the stage's map to this fraction of the sub-box image's size, or the
/// stage is not the polynomial it claims to be and the adaptive path is used instead.
constexpr double kNetCheckTolerance = 1e-9;

// The displacement F - identity as a Bernstein net on the sub-box [lo, lo + ext] of the box (sub-box coordinates
// sigma, component c at disp[c][(i*(M+1)+j)*(N+1)+k]) recovered from the stage's map: interpolation at
// Chebyshev nodes (the interface promises a polynomial of the piece's degree).
std::array<std::vector<double>, 3> sampled_displacement(const kernel::Stage& stage, const Frame& box,
                                                        const kernel::Degree& degree, const Vec3& lo, const Vec3& ext) {
  const int L = degree[0], M = degree[1], N = degree[2];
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
  auto sigma_to_world = [&](const Vec3& sg) { return box.to_world(lo + sg.cwiseProduct(ext)); };
  std::vector<double> x(3 * count), y(3 * count);
  for (int i = 0; i <= L; ++i)
    for (int j = 0; j <= M; ++j)
      for (int k = 0; k <= N; ++k) {
        const std::size_t id = (std::size_t(i) * (M + 1) + j) * (N + 1) + k;
        const Vec3 p = sigma_to_world(Vec3(nodes[0][i], nodes[1][j], nodes[2][k]));
        for (int c = 0; c < 3; ++c) x[3 * id + c] = p[c];
      }
  stage.map(x.data(), y.data(), count);
  // Interpolate the displacement F(x) - x (small, and exactly 0 at rest).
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
  return disp;
}

// Coefficients on [a, b] of the degree-n Bernstein polynomial whose coefficients on [0, 1] are f[base + q stride]:
// the blossom values d_j = b(a^(n-j), b^j), each by n de Casteljau steps (convex combinations for 0 <= a < b <= 1).
void restrict_bernstein(std::vector<double>& f, std::size_t base, std::size_t stride, int n, double a, double b) {
  std::vector<double> c(n + 1), w(n + 1), out(n + 1);
  for (int q = 0; q <= n; ++q) c[q] = f[base + std::size_t(q) * stride];
  for (int j = 0; j <= n; ++j) {
    w = c;
    for (int step = 0; step < n; ++step) {
      const double t = step < n - j ? a : b;
      for (int q = 0; q < n - step; ++q) w[q] = (1.0 - t) * w[q] + t * w[q + 1];
    }
    out[j] = w[0];
  }
  for (int q = 0; q <= n; ++q) f[base + std::size_t(q) * stride] = out[q];
}

// The same displacement net from the stage's own control net (PolynomialPiece::net): its difference from the rest
// net (the identity's, the grid i/l, j/m, k/n of the box; exactly 0 where the lattice is at rest) restricted to the
// sub-box axis by axis. No sampling: exact up to the rounding of the subdivision.
std::array<std::vector<double>, 3> restricted_displacement(const kernel::PolynomialPiece& piece, const Vec3& lo,
                                                           const Vec3& ext) {
  const int L = piece.degree[0], M = piece.degree[1], N = piece.degree[2];
  const int deg[3] = {L, M, N};
  const std::size_t count = std::size_t(L + 1) * (M + 1) * (N + 1);
  std::array<std::vector<double>, 3> disp;
  for (int c = 0; c < 3; ++c) disp[c].resize(count);
  for (int i = 0; i <= L; ++i)
    for (int j = 0; j <= M; ++j)
      for (int k = 0; k <= N; ++k) {
        const std::size_t id = (std::size_t(i) * (M + 1) + j) * (N + 1) + k;
        const Vec3 rest = piece.box.to_world(Vec3(double(i) / L, double(j) / M, double(k) / N));
        for (int c = 0; c < 3; ++c) disp[c][id] = piece.net[id][c] - rest[c];
      }
  for (int axis = 0; axis < 3; ++axis) {
    const int n = deg[axis];
    const std::size_t stride = axis == 0 ? std::size_t(M + 1) * (N + 1) : (axis == 1 ? std::size_t(N + 1) : 1);
    for (std::size_t base = 0; base < count; ++base) {
      if ((base / stride) % std::size_t(n + 1) != 0) continue;
      for (int c = 0; c < 3; ++c) restrict_bernstein(disp[c], base, stride, n, lo[axis], lo[axis] + ext[axis]);
    }
  }
  return disp;
}

}  // namespace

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
  const std::size_t count = std::size_t(L + 1) * (M + 1) * (N + 1);
  auto sigma_to_world = [&](const Vec3& sg) { return lp.box_.to_world(lo + sg.cwiseProduct(ext)); };
  // The displacement net on the sub-box: from the stage's own net when it hands it over, else from samples. Then
  // add the identity's own net on the sub-box (exact: the identity is affine in sigma, so its net is the image of
  // the grid i/l, j/m, k/n) minus r.
  const std::array<std::vector<double>, 3> disp = piece.net.size() == count
                                                      ? restricted_displacement(piece, lo, ext)
                                                      : sampled_displacement(stage, lp.box_, lp.deg_, lo, ext);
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

}  // namespace ffd::solids::detail::mass

