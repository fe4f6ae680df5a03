// Boundary embedding of a global Bernstein stage: the six face patches' images have no two distinct points
// in common (see boundary_embedding.hpp for the argument and docs/certificates.md for the rule's place in the
// certificate). Paper notation: s,t,u local coordinates, P the control net, l,m,n the degrees.
#include "boundary_embedding.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

namespace ffd::kernel::detail {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// A local-injectivity bound must stay below this (not just below 1) so that the few ulps of the bound's own
// evaluation (sums of products of positive terms, each within a relative 1e-15) cannot turn k >= 1 into k < 1.
constexpr double kLocalBoundMax = 1.0 - 1e-9;
// A witness: two boundary points at least this far apart (relative to the diameter; far beyond the 1e-12
// resolution of the map's evaluation) whose images agree to kWitnessImageRel of the diameter.
constexpr double kWitnessDistinctRel = 1e-6;
constexpr double kWitnessImageRel = 1e-11;
// Witness searches start once both patches of an overlapping pair are this small (relative to the diameter):
// earlier, the hulls overlap merely because the patches are large.
constexpr double kWitnessPatchRel = 0.1;

// One sub-patch of a face: the net is a BernsteinVolume3 of degree 0 along the face's normal direction.
struct Patch {
  BernsteinVolume3 net;
  int face = 0;      // 0..5: s=0, s=1, t=0, t=1, u=0, u=1
  Vec3 lo, hi;       // its rectangle in stu (lo[dir] == hi[dir] == face % 2)
  int depth = 0;
  int child[2] = {-1, -1};
  Box3 box;          // padded AABB of the net
  double pad = 0.0;  // rounding pad of the net's points (world units)
  double size = 0.0; // AABB diagonal
  std::array<Vec3, 3> axes;              // unit tangents and normal of the patch (separating-axis candidates)
  std::array<std::pair<double, double>, 3> proj;  // the net's extent along each of `axes`
  int split_dir = 0;                     // the free stu direction with the longer control polygon
};

int face_dir(int face) { return face / 2; }

class Embedding {
 public:
  Embedding(const BernsteinLattice& L, const EmbeddingOptions& opt) : L_(L), opt_(opt) {
    const Degree& d = L.degree();
    diam_ = L.diameter();
    double rmax = 0.0;
    for (const Vec3& p : L.control_points()) rmax = std::max(rmax, p.cwiseAbs().maxCoeff());
    coord_scale_ = rmax * std::sqrt(3.0);
    build_second_derivative_grid();
    // |D| <= max |first difference| * degree (convex combination); it scales the rounding of D(c) below.
    double dmax = 0.0;
    for (int a = 0; a < 3; ++a) dmax = std::max(dmax, first_difference_max(a));
    d_round_ = 64.0 * (d[0] + d[1] + d[2] + 3) * kEps * dmax * 3.0;
  }

  EmbeddingResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    EmbeddingResult res;
    for (int f = 0; f < 6; ++f) make_root(f);
    // Each pair carries its share of the whole work (progress only): the 21 face pairs share 1, a split pair's
    // share goes to its children in equal parts.
    struct Work {
      int a, b;
      double share;
    };
    std::vector<Work> work;
    for (int f = 0; f < 6; ++f)
      for (int g = f; g < 6; ++g) work.push_back({f, g, 1.0 / 21.0});
    double settled = 0.0;
    long pairs = 0;
    int searches = 0;
    bool budget = false, depth_hit = false;
    while (!work.empty()) {
      const auto [a, b, share] = work.back();
      work.pop_back();
      if (++pairs > opt_.max_pairs) {
        budget = true;
        break;
      }
      if (opt_.progress && pairs % 256 == 0)
        opt_.progress(std::max(settled, double(pairs) / double(std::max(1L, opt_.max_pairs))));
      if (a == b) {
        if (locally_injective(a, a)) {
          settled += share;
          continue;
        }
        if (!ensure_children(a)) {
          depth_hit = true;
          break;
        }
        const int c0 = nodes_[a].child[0], c1 = nodes_[a].child[1];
        work.push_back({c0, c1, share / 3.0});
        work.push_back({c1, c1, share / 3.0});
        work.push_back({c0, c0, share / 3.0});
        continue;
      }
      if (separated(a, b) || locally_injective(a, b)) {
        settled += share;
        continue;
      }
      const Patch& A = nodes_[a];
      const Patch& B = nodes_[b];
      if (searches < opt_.max_witness_searches && A.size <= kWitnessPatchRel * diam_ &&
          B.size <= kWitnessPatchRel * diam_ && stu_gap(A, B) > 0.0) {
        ++searches;
        if (search_witness(a, b, res)) {
          res.verdict = EmbeddingVerdict::Collision;
          finish(res, pairs, t0);
          return res;
        }
      }
      const int split = nodes_[a].size >= nodes_[b].size ? a : b;
      const int other = split == a ? b : a;
      if (!ensure_children(split)) {
        depth_hit = true;
        break;
      }
      work.push_back({nodes_[split].child[0], other, share / 2.0});
      work.push_back({nodes_[split].child[1], other, share / 2.0});
    }
    if (budget || depth_hit) {
      res.verdict = EmbeddingVerdict::Undecided;
      std::ostringstream os;
      if (budget)
        os << "boundary embedding not decided within " << opt_.max_pairs << " patch pairs";
      else
        os << "boundary embedding not decided: a face patch reached " << opt_.max_depth << " halvings";
      res.detail = os.str();
    } else {
      res.verdict = EmbeddingVerdict::Embedded;
    }
    finish(res, std::min(pairs, opt_.max_pairs), t0);
    return res;
  }

 private:
  void finish(EmbeddingResult& res, long pairs, std::chrono::steady_clock::time_point t0) const {
    res.pairs_examined = pairs;
    res.patches = static_cast<long>(nodes_.size());
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // The net of F_ab (a <= b) as a vector Bernstein volume: deg_a deg_b Δ_a Δ_b P, or deg_a (deg_a - 1) Δ_a² P
  // when a = b; degree drops by one along a and along b (by two along a when a = b). Empty when a degree is 1
  // and a = b (F_aa is then 0).
  BernsteinVolume3 second_difference_net(int a, int b) const {
    const Degree& d = L_.degree();
    BernsteinVolume3 net;
    net.degree = d;
    net.degree[a] -= 1;
    net.degree[b] -= 1;
    if (net.degree[a] < 0) return BernsteinVolume3{{0, 0, 0}, {}};
    const double scale = a == b ? double(d[a]) * (d[a] - 1) : double(d[a]) * d[b];
    for (int i = 0; i <= net.degree[0]; ++i)
      for (int j = 0; j <= net.degree[1]; ++j)
        for (int k = 0; k <= net.degree[2]; ++k) {
          auto P = [&](int da, int db) {
            int idx[3] = {i, j, k};
            idx[a] += da;
            idx[b] += db;
            return L_.control_point(idx[0], idx[1], idx[2]);
          };
          net.points.push_back(scale * (P(1, 1) - P(1, 0) - P(0, 1) + P(0, 0)));
        }
    return net;
  }

  // Bounds H[a][b] >= sup |F_ab| (vector norm) on each cell of a g0 x g1 x g2 grid of the box: each net is cut
  // into the cells by de Casteljau, and the largest control-point norm bounds the polynomial there (convex
  // hull). The grid is finer where a deformation's second derivatives vary, which keeps the local-injectivity
  // test sharp on twists whose cross-section shrinks in the middle.
  void build_second_derivative_grid() {
    const Degree& d = L_.degree();
    long net_size = (d[0] + 1) * (d[1] + 1) * (d[2] + 1);
    for (int a = 0; a < 3; ++a) grid_[a] = d[a] >= 2 ? 8 : (d[a] == 1 ? 2 : 1);
    // Keep the one-time cost bounded for high degrees: about 6 * cells * net_size * degree operations.
    while (6L * grid_[0] * grid_[1] * grid_[2] * net_size > 4'000'000L) {
      const int w = int(std::max_element(grid_, grid_ + 3) - grid_);
      if (grid_[w] == 1) break;
      grid_[w] /= 2;
    }
    const int cells = grid_[0] * grid_[1] * grid_[2];
    cell_H_.assign(static_cast<std::size_t>(cells) * 9, 0.0);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b) {
        const BernsteinVolume3 net = second_difference_net(a, b);
        if (net.points.empty()) continue;
        for_each_cell(net, [&](int cell, const BernsteinVolume3& piece) {
          double m = 0.0;
          for (const Vec3& q : piece.points) m = std::max(m, q.norm());
          // The cut rounds a few ulps per level; the norms a few more. 1e-12 relative covers it.
          m *= 1.0 + 1e-12;
          cell_H_[static_cast<std::size_t>(cell) * 9 + 3 * a + b] = m;
          cell_H_[static_cast<std::size_t>(cell) * 9 + 3 * b + a] = m;
        });
      }
  }

  template <class Fn>
  void for_each_cell(const BernsteinVolume3& net, Fn&& fn) const {
    // Cuts [0,1] into g equal pieces along dir: split at 1/g, then the rest at 1/(g-1) of itself, and so on.
    auto cut = [](const BernsteinVolume3& v, int dir, int g) {
      std::vector<BernsteinVolume3> out;
      BernsteinVolume3 rest = v;
      for (int c = 0; c < g - 1; ++c) {
        if (rest.degree[dir] == 0) {
          out.push_back(rest);
          continue;
        }
        auto halves = rest.split(dir, 1.0 / (g - c));
        out.push_back(std::move(halves.first));
        rest = std::move(halves.second);
      }
      out.push_back(std::move(rest));
      return out;
    };
    const auto slabs = cut(net, 0, grid_[0]);
    for (int i = 0; i < grid_[0]; ++i) {
      const auto rows = cut(slabs[i], 1, grid_[1]);
      for (int j = 0; j < grid_[1]; ++j) {
        const auto pieces = cut(rows[j], 2, grid_[2]);
        for (int k = 0; k < grid_[2]; ++k) fn((i * grid_[1] + j) * grid_[2] + k, pieces[k]);
      }
    }
  }

  // Max of the cells' bounds over the cells that meet the stu box [lo, hi].
  void second_derivative_bounds(const Vec3& lo, const Vec3& hi, double H[9]) const {
    int c0[3], c1[3];
    for (int a = 0; a < 3; ++a) {
      c0[a] = std::clamp(static_cast<int>(std::floor(lo[a] * grid_[a])), 0, grid_[a] - 1);
      c1[a] = std::clamp(static_cast<int>(std::ceil(hi[a] * grid_[a])) - 1, c0[a], grid_[a] - 1);
      // A box edge exactly on a cell boundary belongs to both cells' closures: include the lower neighbour.
      if (c0[a] > 0 && lo[a] * grid_[a] == c0[a]) --c0[a];
      if (c1[a] + 1 < grid_[a] && hi[a] * grid_[a] == c1[a] + 1) ++c1[a];
    }
    std::fill(H, H + 9, 0.0);
    for (int i = c0[0]; i <= c1[0]; ++i)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int k = c0[2]; k <= c1[2]; ++k) {
          const double* h = &cell_H_[static_cast<std::size_t>((i * grid_[1] + j) * grid_[2] + k) * 9];
          for (int q = 0; q < 9; ++q) H[q] = std::max(H[q], h[q]);
        }
  }

  double first_difference_max(int a) const {
    const Degree& d = L_.degree();
    double m = 0.0;
    for (int i = 0; i <= d[0]; ++i)
      for (int j = 0; j <= d[1]; ++j)
        for (int k = 0; k <= d[2]; ++k) {
          int n[3] = {i, j, k};
          if (n[a] + 1 > d[a]) continue;
          n[a] += 1;
          m = std::max(m, d[a] * (L_.control_point(n[0], n[1], n[2]) - L_.control_point(i, j, k)).norm());
        }
    return m;
  }

  void make_root(int face) {
    const Degree& d = L_.degree();
    const int dir = face_dir(face);
    Patch p;
    p.face = face;
    p.net.degree = d;
    p.net.degree[dir] = 0;
    const int layer = (face % 2) ? d[dir] : 0;
    for (int i = 0; i <= p.net.degree[0]; ++i)
      for (int j = 0; j <= p.net.degree[1]; ++j)
        for (int k = 0; k <= p.net.degree[2]; ++k) {
          int idx[3] = {i, j, k};
          idx[dir] = layer;
          p.net.points.push_back(L_.control_point(idx[0], idx[1], idx[2]));
        }
    p.lo = Vec3::Zero();
    p.hi = Vec3::Ones();
    p.lo[dir] = p.hi[dir] = face % 2;
    p.depth = 0;
    finalize(p);
    nodes_.push_back(std::move(p));
  }

  // AABB, rounding pad, separating axes and split direction of a freshly made patch.
  void finalize(Patch& p) const {
    const Degree& nd = p.net.degree;
    // de Casteljau at 1/2 is exact in the halving and rounds once per addition: a few ulps of the largest
    // coordinate per level and degree. 16x that per level keeps a wide margin.
    p.pad = 16.0 * kEps * (p.depth + 1) * (nd[0] + nd[1] + nd[2] + 2) * coord_scale_ + 4.0 * kEps * coord_scale_;
    Box3 b;
    for (const Vec3& q : p.net.points) b.extend(q);
    b.lo.array() -= p.pad;
    b.hi.array() += p.pad;
    p.box = b;
    p.size = (b.hi - b.lo).norm();
    const int dir = face_dir(p.face);
    const int fa = (dir + 1) % 3, fb = (dir + 2) % 3;
    // Corners of the net (true values of the patch at its rectangle's corners).
    auto at = [&](int ca, int cb) {
      int idx[3] = {0, 0, 0};
      idx[fa] = ca ? nd[fa] : 0;
      idx[fb] = cb ? nd[fb] : 0;
      return p.net.points[p.net.index(idx[0], idx[1], idx[2])];
    };
    Vec3 ea = (at(1, 0) - at(0, 0)) + (at(1, 1) - at(0, 1));
    Vec3 eb = (at(0, 1) - at(0, 0)) + (at(1, 1) - at(1, 0));
    Vec3 n = ea.cross(eb);
    auto unit = [](const Vec3& v, const Vec3& fallback) {
      const double len = v.norm();
      return len > 0.0 && std::isfinite(len) ? Vec3(v / len) : fallback;
    };
    n = unit(n, Vec3::UnitZ());
    ea = unit(ea - ea.dot(n) * n, Vec3::UnitX());
    eb = unit(n.cross(ea), Vec3::UnitY());
    p.axes = {ea, eb, n};
    for (int q = 0; q < 3; ++q) p.proj[q] = extent(p, p.axes[q]);
    // Control-polygon length along each free direction (largest over the rows): curvature makes it long.
    double len[2] = {0.0, 0.0};
    const int free_dirs[2] = {fa, fb};
    for (int w = 0; w < 2; ++w) {
      const int a = free_dirs[w];
      for (int i = 0; i <= nd[0]; ++i)
        for (int j = 0; j <= nd[1]; ++j)
          for (int k = 0; k <= nd[2]; ++k) {
            int idx[3] = {i, j, k};
            if (idx[a] != 0) continue;
            double l = 0.0;
            for (int r = 0; r < nd[a]; ++r) {
              int i0[3] = {i, j, k}, i1[3] = {i, j, k};
              i0[a] = r;
              i1[a] = r + 1;
              l += (p.net.points[p.net.index(i1[0], i1[1], i1[2])] - p.net.points[p.net.index(i0[0], i0[1], i0[2])]).norm();
            }
            // A degree-0 direction still has a width in stu; weigh by it so that flat directions also split.
            len[w] = std::max(len[w], l);
          }
      if (nd[a] == 0) len[w] = 0.0;
    }
    // The stu width keeps both directions shrinking even where the net is degenerate along one of them.
    const Mat3& M = L_.frame().axes();
    const double wa = (p.hi[fa] - p.lo[fa]) * M.col(fa).norm(), wb = (p.hi[fb] - p.lo[fb]) * M.col(fb).norm();
    p.split_dir = std::max(len[0], 0.25 * wa) >= std::max(len[1], 0.25 * wb) ? fa : fb;
  }

  static std::pair<double, double> extent(const Patch& p, const Vec3& axis) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& q : p.net.points) {
      const double v = axis.dot(q);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    // The dot product itself rounds by about 3 eps |axis||q|.
    const double r = p.pad * 2.0;
    return {lo - r, hi + r};
  }

  bool ensure_children(int idx) {
    if (nodes_[idx].child[0] >= 0) return true;
    if (nodes_[idx].depth >= opt_.max_depth) return false;
    const int dir = nodes_[idx].split_dir;
    auto halves = nodes_[idx].net.split(dir, 0.5);
    Patch c0, c1;
    c0.face = c1.face = nodes_[idx].face;
    c0.depth = c1.depth = nodes_[idx].depth + 1;
    c0.lo = c1.lo = nodes_[idx].lo;
    c0.hi = c1.hi = nodes_[idx].hi;
    const double mid = 0.5 * (nodes_[idx].lo[dir] + nodes_[idx].hi[dir]);
    c0.hi[dir] = mid;
    c1.lo[dir] = mid;
    c0.net = std::move(halves.first);
    c1.net = std::move(halves.second);
    finalize(c0);
    finalize(c1);
    const int i0 = static_cast<int>(nodes_.size());
    nodes_.push_back(std::move(c0));
    nodes_.push_back(std::move(c1));
    nodes_[idx].child[0] = i0;
    nodes_[idx].child[1] = i0 + 1;
    return true;
  }

  // Separating-axis test on the padded control-net hulls: world axes, then each patch's own frame.
  bool separated(int a, int b) const {
    const Patch& A = nodes_[a];
    const Patch& B = nodes_[b];
    for (int c = 0; c < 3; ++c)
      if (A.box.hi[c] < B.box.lo[c] || B.box.hi[c] < A.box.lo[c]) return true;
    for (int q = 0; q < 3; ++q) {
      const auto eb = extent(B, A.axes[q]);
      if (A.proj[q].second < eb.first || eb.second < A.proj[q].first) return true;
      const auto ea = extent(A, B.axes[q]);
      if (B.proj[q].second < ea.first || ea.second < B.proj[q].first) return true;
    }
    return false;
  }

  // F is injective on the stu bounding box C of both rectangles. With A = D(c) at C's centre and x, x' in C,
  // F(x') - F(x) = (A + E) (x' - x) where E is an average of D - A over the segment, so F(x') != F(x) when
  // ||E A^-1|| < 1. Column e of D - A is bounded by sum_d h_d sup|F_de| (h the half widths of C), and
  // ||E A^-1|| <= sum_e |column e of E| |row e of A^-1|: long, stiff directions (a bar's axis) count with
  // their small rows of A^-1.
  bool locally_injective(int a, int b) const {
    const Patch& A = nodes_[a];
    const Patch& B = nodes_[b];
    const Vec3 lo = A.lo.cwiseMin(B.lo), hi = A.hi.cwiseMax(B.hi);
    const Vec3 c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
    double H[9];
    second_derivative_bounds(lo, hi, H);
    Vec3 y;
    Mat3 D;
    L_.map_and_local_derivatives(c, y, D);
    const double det = D.determinant();
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
    const Mat3 Ainv = D.inverse();
    // The computed inverse is within a relative ~ cond * eps of the exact one; the bound below uses it as the
    // matrix A^-1 of a nearby A' = (computed)^-1, and D(c) - A' is then within cond * eps |D| of zero, which
    // d_round_ (times the condition number) covers.
    const double cond = D.norm() * Ainv.norm();
    if (!(cond < 1e10)) return false;
    double k = 0.0;
    for (int e = 0; e < 3; ++e) {
      const double col = h[0] * H[0 * 3 + e] + h[1] * H[1 * 3 + e] + h[2] * H[2 * 3 + e] + d_round_ * (1.0 + cond);
      k += col * Ainv.row(e).norm();
    }
    return k * (1.0 + 1e-12) < kLocalBoundMax;
  }

  // Distance in stu between the two rectangles (0 when they touch or overlap).
  static double stu_gap(const Patch& A, const Patch& B) {
    double g2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double g = std::max({0.0, A.lo[c] - B.hi[c], B.lo[c] - A.hi[c]});
      g2 += g * g;
    }
    return std::sqrt(g2);
  }

  // Gauss-Newton on (alpha_A, beta_A, alpha_B, beta_B), the free coordinates of one point on each face, for
  // F(p) = F(q); the least-norm step of the 3x4 system, clamped to the faces.
  bool search_witness(int a, int b, EmbeddingResult& res) const {
    const Patch& A = nodes_[a];
    const Patch& B = nodes_[b];
    const int da = face_dir(A.face), db = face_dir(B.face);
    const int fa[2] = {(da + 1) % 3, (da + 2) % 3}, fb[2] = {(db + 1) % 3, (db + 2) % 3};
    Vec3 p = 0.5 * (A.lo + A.hi), q = 0.5 * (B.lo + B.hi);
    const double tol = kWitnessImageRel * diam_;
    for (int it = 0; it < 40; ++it) {
      Vec3 yp, yq;
      Mat3 Dp, Dq;
      L_.map_and_local_derivatives(p, yp, Dp);
      L_.map_and_local_derivatives(q, yq, Dq);
      const Vec3 r = yp - yq;
      if (r.norm() <= tol) {
        const Frame& fr = L_.frame();
        if ((fr.to_world(p) - fr.to_world(q)).norm() < kWitnessDistinctRel * diam_) return false;
        res.witness_a = p;
        res.witness_b = q;
        return true;
      }
      Eigen::Matrix<double, 3, 4> J;
      J.col(0) = Dp.col(fa[0]);
      J.col(1) = Dp.col(fa[1]);
      J.col(2) = -Dq.col(fb[0]);
      J.col(3) = -Dq.col(fb[1]);
      const Eigen::Matrix3d JJt = J * J.transpose();
      const Eigen::Vector3d z = JJt.ldlt().solve(-r);
      const Eigen::Vector4d step = J.transpose() * z;
      if (!step.allFinite()) return false;
      p[fa[0]] = std::clamp(p[fa[0]] + step[0], 0.0, 1.0);
      p[fa[1]] = std::clamp(p[fa[1]] + step[1], 0.0, 1.0);
      q[fb[0]] = std::clamp(q[fb[0]] + step[2], 0.0, 1.0);
      q[fb[1]] = std::clamp(q[fb[1]] + step[3], 0.0, 1.0);
    }
    return false;
  }

  const BernsteinLattice& L_;
  const EmbeddingOptions& opt_;
  std::vector<Patch> nodes_;
  double diam_ = 1.0;
  double coord_scale_ = 1.0;
  int grid_[3] = {1, 1, 1};
  std::vector<double> cell_H_;  // per cell, H[a][b] row-major
  double d_round_ = 0.0;
};

}  // namespace

EmbeddingResult certify_boundary_embedding(const BernsteinLattice& lattice, const EmbeddingOptions& options) {
  Embedding e(lattice, options);
  return e.run();
}

}  // namespace ffd::kernel::detail
