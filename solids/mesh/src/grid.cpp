// Uniform classification grid of a mesh solid (see grid.hpp). Triangle/box overlap by the separating-axis
// test of Akenine-Möller ("Fast 3D triangle-box overlap testing", 2001).
#include "grid.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>

namespace ffd::solids::detail {
namespace {

using kernel::Box3;
using kernel::Vec3;

/// Cells are enlarged by this fraction of a cell (plus a tiny absolute margin) when marked as touching the surface,
/// so rounding can only mark more cells; distance bounds to surface cells use the same enlargement.
constexpr double kEnlarge = 1e-5;

// Whether the triangle (a, b, c) overlaps the axis-aligned box centred at `center` with half-sizes `half`.
bool triangle_box_overlap(const Vec3& center, const Vec3& half, const Vec3& a0, const Vec3& b0, const Vec3& c0) {
  const Vec3 v[3] = {a0 - center, b0 - center, c0 - center};
  // Box face normals: the triangle's AABB against the box.
  for (int d = 0; d < 3; ++d) {
    const double mn = std::min({v[0][d], v[1][d], v[2][d]}), mx = std::max({v[0][d], v[1][d], v[2][d]});
    if (mn > half[d] || mx < -half[d]) return false;
  }
  const Vec3 e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  // The nine edge × axis directions.
  for (int i = 0; i < 3; ++i) {
    for (int d = 0; d < 3; ++d) {
      Vec3 axis = Vec3::Zero();
      axis[d] = 1.0;
      axis = axis.cross(e[i]);
      const double p0 = axis.dot(v[0]), p1 = axis.dot(v[1]), p2 = axis.dot(v[2]);
      const double r = half.x() * std::abs(axis.x()) + half.y() * std::abs(axis.y()) + half.z() * std::abs(axis.z());
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  // Triangle plane.
  const Vec3 n = e[0].cross(e[1]);
  const double r = half.x() * std::abs(n.x()) + half.y() * std::abs(n.y()) + half.z() * std::abs(n.z());
  return std::abs(n.dot(v[0])) <= r;
}

}  // namespace

MeshGrid::MeshGrid(const TriangleMesh& mesh, const std::function<signed char(const Vec3&)>& side_of,
                   std::size_t max_cells) {
  Box3 box;
  for (const Vec3& p : mesh.vertices) box.extend(p);
  const double diag = std::max(box.diagonal(), 1e-300);
  Vec3 ext = (box.hi - box.lo).cwiseMax(Vec3::Constant(1e-6 * diag));
  // About 32 cells per triangle (a thin shell of surface cells, most queries land in free cells), capped.
  const double target = std::clamp(32.0 * double(mesh.triangles.size()), 4096.0, double(std::max<std::size_t>(max_cells, 64)));
  double h = std::cbrt(ext.prod() / target);
  constexpr int kMargin = 2;  // free cells all around the mesh's box
  for (int attempt = 0; attempt < 8; ++attempt) {
    std::size_t total = 1;
    for (int d = 0; d < 3; ++d) {
      n_[d] = static_cast<int>(std::ceil(ext[d] / h)) + 2 * kMargin;
      total *= std::size_t(n_[d]);
    }
    if (total <= std::max<std::size_t>(max_cells, 64)) break;
    h *= 1.1;
  }
  lo_ = box.lo - Vec3::Constant(kMargin * h);
  inv_h_ = Vec3::Constant(1.0 / h);
  h_min_ = h;
  const std::size_t total = std::size_t(n_[0]) * n_[1] * n_[2];
  label_.assign(total, 255);  // 255: free, not yet labelled
  // Enlarge each cell a little so rounding in the overlap test can only mark more cells, never fewer.
  const Vec3 half = Vec3::Constant(0.5 * h * (1.0 + 2.0 * kEnlarge) + 1e-12 * diag);
  auto cell_of = [&](double x, int d) {
    return std::clamp(static_cast<int>(std::floor((x - lo_[d]) * inv_h_[d])), 0, n_[d] - 1);
  };
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
    const Vec3 n = (b - a).cross(c - a);
    int w = 0;  // dominant normal axis: the plane is a graph over the other two
    for (int d = 1; d < 3; ++d)
      if (std::abs(n[d]) > std::abs(n[w])) w = d;
    const int u = (w + 1) % 3, v = (w + 2) % 3;
    int lo_c[3], hi_c[3];
    for (int d = 0; d < 3; ++d) {
      lo_c[d] = cell_of(std::min({a[d], b[d], c[d]}) - half[d], d);
      hi_c[d] = cell_of(std::max({a[d], b[d], c[d]}) + half[d], d);
    }
    for (int iu = lo_c[u]; iu <= hi_c[u]; ++iu) {
      for (int iv = lo_c[v]; iv <= hi_c[v]; ++iv) {
        int w0 = lo_c[w], w1 = hi_c[w];
        if (n[w] != 0.0) {
          // Range of the plane's w over this column's rectangle (its four corners).
          double mn = std::numeric_limits<double>::infinity(), mx = -mn;
          for (int cu = 0; cu < 2; ++cu)
            for (int cv = 0; cv < 2; ++cv) {
              const double xu = lo_[u] + (iu + cu) * h, xv = lo_[v] + (iv + cv) * h;
              const double xw = a[w] - (n[u] * (xu - a[u]) + n[v] * (xv - a[v])) / n[w];
              mn = std::min(mn, xw);
              mx = std::max(mx, xw);
            }
          w0 = std::max(w0, cell_of(mn - half[w], w));
          w1 = std::min(w1, cell_of(mx + half[w], w));
        }
        for (int iw = w0; iw <= w1; ++iw) {
          int ijk[3];
          ijk[u] = iu;
          ijk[v] = iv;
          ijk[w] = iw;
          const std::size_t id = index(ijk[0], ijk[1], ijk[2]);
          if (label_[id] == 0) continue;
          const Vec3 center = lo_ + (Vec3(ijk[0], ijk[1], ijk[2]) + Vec3::Constant(0.5)) * h;
          if (n.squaredNorm() == 0.0 || triangle_box_overlap(center, half, a, b, c)) label_[id] = 0;
        }
      }
    }
  }
  // Face-connected regions of free cells, one side query each.
  std::vector<std::size_t> queue;
  for (std::size_t start = 0; start < total; ++start) {
    if (label_[start] != 255) continue;
    const int si = static_cast<int>(start % n_[0]), sj = static_cast<int>((start / n_[0]) % n_[1]),
              sk = static_cast<int>(start / (std::size_t(n_[0]) * n_[1]));
    const signed char side = side_of(lo_ + (Vec3(si, sj, sk) + Vec3::Constant(0.5)) * h);
    const std::uint8_t lab = side < 0 ? 1 : (side > 0 ? 2 : 0);
    queue.clear();
    queue.push_back(start);
    label_[start] = lab == 0 ? 254 : lab;  // 254: region on the surface (unlikely): treat as surface below
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t id = queue[q];
      const int i = static_cast<int>(id % n_[0]), j = static_cast<int>((id / n_[0]) % n_[1]),
                k = static_cast<int>(id / (std::size_t(n_[0]) * n_[1]));
      const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& c : nb) {
        if (c[0] < 0 || c[1] < 0 || c[2] < 0 || c[0] >= n_[0] || c[1] >= n_[1] || c[2] >= n_[2]) continue;
        const std::size_t nid = index(c[0], c[1], c[2]);
        if (label_[nid] != 255) continue;
        label_[nid] = label_[start];
        queue.push_back(nid);
      }
    }
  }
  for (auto& l : label_)
    if (l == 254) l = 0;
  // Chebyshev distance to the nearest surface cell: breadth-first over the 26-neighbourhood, up to kMaxRing
  // (cells farther keep kMaxRing: their bound, (kMaxRing - 1) h, is all a band ever needs in practice).
  constexpr std::uint8_t kMaxRing = 16;
  ring_.assign(total, 255);
  queue.clear();
  for (std::size_t id = 0; id < total; ++id)
    if (label_[id] == 0) {
      ring_[id] = 0;
      queue.push_back(id);
    }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t id = queue[q];
    if (ring_[id] >= kMaxRing) continue;
    const int i = static_cast<int>(id % n_[0]), j = static_cast<int>((id / n_[0]) % n_[1]),
              k = static_cast<int>(id / (std::size_t(n_[0]) * n_[1]));
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = i + di, b = j + dj, c = k + dk;
          if (a < 0 || b < 0 || c < 0 || a >= n_[0] || b >= n_[1] || c >= n_[2]) continue;
          const std::size_t nid = index(a, b, c);
          if (ring_[nid] != 255) continue;
          ring_[nid] = static_cast<std::uint8_t>(ring_[id] + 1);
          queue.push_back(nid);
        }
  }
  for (auto& r : ring_) r = std::min<std::uint8_t>(r, kMaxRing);
}

bool MeshGrid::lookup(const Vec3& p, double band, signed char& side, double& bound) const {
  const Vec3 g = (p - lo_).cwiseProduct(inv_h_);
  int ijk[3];
  bool outside_grid = false;
  double gap2 = 0.0;  // squared distance to the grid box, in cells
  for (int d = 0; d < 3; ++d) {
    const double x = std::floor(g[d]);
    if (!(x >= 0.0) || x >= n_[d]) {
      outside_grid = true;
      const double over = g[d] < 0 ? -g[d] : g[d] - n_[d];
      gap2 += over * over;
      ijk[d] = 0;
    } else {
      ijk[d] = static_cast<int>(x);
    }
  }
  if (outside_grid) {
    // The surface lies at least kMargin (2) cells inside the grid box; 1.5 leaves room for the enlargement.
    bound = (std::sqrt(gap2) + 1.5) * h_min_;
    side = 1;
    return bound > band;
  }
  const std::size_t id = index(ijk[0], ijk[1], ijk[2]);
  const std::uint8_t lab = label_[id];
  if (lab == 0) {
    bound = 0.0;
    return false;
  }
  side = lab == 1 ? -1 : 1;
  if (band <= 0.0) return true;  // a free cell does not touch the surface: distance > 0
  bound = (ring_[id] - 1) * h_min_;  // ring >= 1 for a free cell
  if (bound > band) return true;
  if (ring_[id] == 1) {
    // Next to the surface: the surface lies inside the adjacent surface cells, so the distance to their boxes is a
    // bound (cells two rings away are at least one cell width away).
    double best2 = h_min_ * h_min_;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = ijk[0] + di, b = ijk[1] + dj, c = ijk[2] + dk;
          if (a < 0 || b < 0 || c < 0 || a >= n_[0] || b >= n_[1] || c >= n_[2]) continue;
          if (label_[index(a, b, c)] != 0) continue;
          // Distance from p to the (enlarged) box of cell (a, b, c), in cells.
          double d2 = 0.0;
          const int cc[3] = {a, b, c};
          for (int d = 0; d < 3; ++d) {
            const double lo = cc[d] - kEnlarge, hi = cc[d] + 1 + kEnlarge;
            const double over = g[d] < lo ? lo - g[d] : (g[d] > hi ? g[d] - hi : 0.0);
            d2 += over * over;
          }
          best2 = std::min(best2, d2 * h_min_ * h_min_);
        }
    bound = std::sqrt(best2);
    if (bound > band) return true;
  }
  return false;
}

double MeshGrid::surface_fraction() const {
  if (label_.empty()) return 0.0;
  return double(std::count(label_.begin(), label_.end(), 0)) / double(label_.size());
}

}  // namespace ffd::solids::detail
