// CGAL-free combinatorial checks of triangle meshes (edges shared by one, two or more triangles; vertex fans;
// consistent winding), used by check_mesh() and by the warp's own bookkeeping.
#include "ffd/solids/mesh/repair.hpp"

#include "union_find.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <numeric>

namespace ffd::solids {
namespace {

using detail::UnionFind;

}  // namespace

void check_mesh_combinatorics(const TriangleMesh& mesh, std::size_t& boundary_edges, std::size_t& non_manifold_edges,
                              std::size_t& non_manifold_vertices, std::size_t& inconsistent_edges,
                              std::string& first_problem) {
  boundary_edges = non_manifold_edges = non_manifold_vertices = inconsistent_edges = 0;
  first_problem.clear();
  const std::size_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
  auto note = [&](const std::string& s) {
    if (first_problem.empty()) first_problem = s;
  };
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int c = 0; c < 3; ++c) {
      if (tri[c] >= nv) {
        note("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(tri[c]) + " of " +
             std::to_string(nv));
        ++non_manifold_edges;
        return;
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      note("triangle " + std::to_string(t) + " repeats a vertex");
      ++non_manifold_edges;
    }
  }
  // Edge records: undirected key, corner id (3t + c) and whether it runs low -> high.
  struct EdgeRec {
    std::uint64_t key;
    std::uint32_t corner;
    bool forward;
  };
  std::vector<EdgeRec> edges;
  edges.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = tri[c], b = tri[(c + 1) % 3];
      if (a == b) continue;
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      edges.push_back({key, static_cast<std::uint32_t>(3 * t + c), a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const EdgeRec& x, const EdgeRec& y) { return x.key < y.key; });
  UnionFind fans(3 * nt);
  auto corner_at = [&](std::uint32_t corner, std::uint32_t v) -> std::uint32_t {
    const std::uint32_t t = corner / 3;
    for (std::uint32_t c = 0; c < 3; ++c)
      if (mesh.triangles[t][c] == v) return 3 * t + c;
    return corner;
  };
  auto edge_text = [&](std::uint64_t key) {
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
    return "vertices " + std::to_string(a) + " " + format_point(mesh.vertices[a]) + " and " + std::to_string(b) +
           " " + format_point(mesh.vertices[b]);
  };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    const std::size_t count = j - i;
    if (count == 1) {
      if (boundary_edges++ == 0) note("boundary edge between " + edge_text(edges[i].key));
    } else if (count > 2) {
      if (non_manifold_edges++ == 0)
        note("edge shared by " + std::to_string(count) + " triangles between " + edge_text(edges[i].key));
    } else {
      if (edges[i].forward == edges[i + 1].forward) {
        if (inconsistent_edges++ == 0)
          note("triangles " + std::to_string(edges[i].corner / 3) + " and " + std::to_string(edges[i + 1].corner / 3) +
               " are wound the same way along the edge between " + edge_text(edges[i].key));
      }
      const auto a = static_cast<std::uint32_t>(edges[i].key >> 32);
      const auto b = static_cast<std::uint32_t>(edges[i].key & 0xffffffffu);
      fans.join(corner_at(edges[i].corner, a), corner_at(edges[i + 1].corner, a));
      fans.join(corner_at(edges[i].corner, b), corner_at(edges[i + 1].corner, b));
    }
    i = j;
  }
  // A vertex whose incident corners fall into more than one fan is a pinch point (shells touching there).
  constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> first_root(nv, kNone);
  std::vector<unsigned char> pinched(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (std::uint32_t c = 0; c < 3; ++c) {
      const std::uint32_t v = mesh.triangles[t][c];
      const std::uint32_t r = fans.find(static_cast<std::uint32_t>(3 * t + c));
      if (first_root[v] == kNone) {
        first_root[v] = r;
      } else if (first_root[v] != r && !pinched[v]) {
        pinched[v] = 1;
        if (non_manifold_vertices++ == 0)
          note("non-manifold vertex " + std::to_string(v) + " at " + format_point(mesh.vertices[v]) +
               " (surfaces touch at a point)");
      }
    }
  }
}

}  // namespace ffd::solids
