// Sample meshes (see mesh_shapes.hpp).
#include "support/mesh_shapes.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <map>

namespace ffd::solids {

using kernel::Vec3;

TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, int n) { return box_mesh(lo, hi, std::array<int, 3>{n, n, n}); }

TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, const std::array<int, 3>& n) {
  if (n[0] < 1 || n[1] < 1 || n[2] < 1) throw kernel::InvalidArgument("box_mesh: n must be >= 1");
  if (!((hi.array() > lo.array()).all())) throw kernel::InvalidArgument("box_mesh: empty box");
  TriangleMesh m;
  // Shared vertices on the box surface: index by integer grid coordinates (i, j, k) in [0, n_x] x [0, n_y] x [0, n_z].
  std::map<std::array<int, 3>, std::uint32_t> ids;
  auto vid = [&](int i, int j, int k) {
    const std::array<int, 3> key{i, j, k};
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    Vec3 q(lo.x() + (hi.x() - lo.x()) * i / n[0], lo.y() + (hi.y() - lo.y()) * j / n[1],
           lo.z() + (hi.z() - lo.z()) * k / n[2]);
    // Exact ends: the last grid line is hi, not lo + (hi - lo) * n / n rounded.
    if (i == n[0]) q.x() = hi.x();
    if (j == n[1]) q.y() = hi.y();
    if (k == n[2]) q.z() = hi.z();
    const auto id = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(q);
    ids.emplace(key, id);
    return id;
  };
  // For each face: axis a fixed at 0 or n_a; (u, v) the other two axes with (u, v, a) right-handed for the
  // outward normal +a at the high face.
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n[u]; ++i) {
        for (int j = 0; j < n[v]; ++j) {
          std::array<int, 3> c[4];
          const int ij[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int q = 0; q < 4; ++q) {
            c[q][a] = side * n[a];
            c[q][u] = ij[q][0];
            c[q][v] = ij[q][1];
          }
          std::uint32_t w[4];
          for (int q = 0; q < 4; ++q) w[q] = vid(c[q][0], c[q][1], c[q][2]);
          if (side == 1) {
            m.triangles.push_back({w[0], w[1], w[2]});
            m.triangles.push_back({w[0], w[2], w[3]});
          } else {
            m.triangles.push_back({w[0], w[2], w[1]});
            m.triangles.push_back({w[0], w[3], w[2]});
          }
        }
      }
    }
  }
  return m;
}

TriangleMesh sphere_mesh(const Vec3& center, double radius, int levels) {
  if (levels < 0 || !(radius > 0)) throw kernel::InvalidArgument("sphere_mesh: need levels >= 0 and radius > 0");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const auto id = static_cast<std::uint32_t>(v.size());
      v.push_back((v[a] + v[b]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    g.reserve(4 * f.size());
    for (const auto& tri : f) {
      const std::uint32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]), ca = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], ab, ca});
      g.push_back({tri[1], bc, ab});
      g.push_back({tri[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  TriangleMesh m;
  m.vertices.reserve(v.size());
  for (const Vec3& p : v) m.vertices.push_back(center + radius * p);
  m.triangles = std::move(f);
  return m;
}

TriangleMesh torus_mesh(const Vec3& center, double R, double r, int nu, int nv) {
  if (nu < 3 || nv < 3 || !(r > 0) || !(R > r)) throw kernel::InvalidArgument("torus_mesh: need nu, nv >= 3 and R > r > 0");
  TriangleMesh m;
  for (int i = 0; i < nu; ++i) {
    const double a = 2 * M_PI * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double b = 2 * M_PI * j / nv;
      m.vertices.push_back(center + Vec3((R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b)));
    }
  }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

TriangleMesh merge_meshes(const TriangleMesh& a, const TriangleMesh& b, bool flip_second) {
  TriangleMesh m = a;
  const auto off = static_cast<std::uint32_t>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) {
    if (flip_second) std::swap(t[1], t[2]);
    m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  }
  return m;
}

bool inside_by_ray_parity(const TriangleMesh& m, const kernel::Vec3& p) {
  using kernel::Vec3;
  const Vec3 d = Vec3(0.5773, 0.6171, 0.5345).normalized();
  int hits = 0;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const Vec3 e1 = b - a, e2 = c - a, pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-300) continue;
    const Vec3 tv = p - a;
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 qv = tv.cross(e1);
    const double v = d.dot(qv) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(qv) / det > 0) ++hits;
  }
  return hits % 2 == 1;
}

}  // namespace ffd::solids
