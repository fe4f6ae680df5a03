// The spatial index of mesh solids (query.hpp): a CGAL AABB tree over the triangles with its internal
// KD-tree for distance queries; the side of a point comes from the angle-weighted pseudo-normal of the closest
// feature (face, edge or vertex; Bærentzen & Aanæs, "Signed distance computation using the angle weighted
// pseudonormal", IEEE TVCG 2005), and from CGAL::Side_of_triangle_mesh (ray parity with exact predicates) when
// the direction to the closest point is nearly tangent. One of the two CGAL translation units of ffd_solids_mesh.
#include "query.hpp"

#include "grid.hpp"

#include "ffd/solids/mesh/repair.hpp"

#include <Eigen/Geometry>
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

namespace ffd::solids::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;
using Side = CGAL::Side_of_triangle_mesh<Mesh, K, CGAL::Default, Tree>;
using kernel::Vec3;

/// Barycentric coordinates below this are "on the edge / at the vertex" (the closest point CGAL returns lies on
/// the feature to rounding, far below this).
constexpr double kFeatureTolerance = 1e-10;
/// |(x - c)·n| below this fraction of |x - c| is too close to tangent for the pseudo-normal to decide the side.
constexpr double kTangentTolerance = 1e-9;

Vec3 safe_normalized(const Vec3& v) {
  const double n = v.norm();
  return n > 0 ? Vec3(v / n) : Vec3::Zero();
}

}  // namespace

struct MeshQuery::Impl {
  Mesh mesh;
  std::unique_ptr<Tree> tree;
  std::unique_ptr<Side> side;
  std::unique_ptr<MeshGrid> grid;
  std::atomic<const MeshGrid*> grid_ready{nullptr};
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<Vec3> face_normal;                 // unit
  std::vector<std::array<Vec3, 3>> edge_normal;  // edge c joins corners c and c+1
  std::vector<Vec3> vertex_normal;               // angle-weighted
};

MeshQuery::MeshQuery(const TriangleMesh& tm) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.vertices = tm.vertices;
  m.triangles = tm.triangles;
  const std::size_t nv = tm.vertices.size(), nt = tm.triangles.size();
  m.mesh.reserve(static_cast<Mesh::size_type>(nv), static_cast<Mesh::size_type>(3 * nt / 2),
                 static_cast<Mesh::size_type>(nt));
  for (const Vec3& p : tm.vertices) m.mesh.add_vertex(Point(p.x(), p.y(), p.z()));
  for (const auto& t : tm.triangles) {
    // Face i of the CGAL mesh is triangle i (the index maps below rely on it).
    const Mesh::Face_index f = m.mesh.add_face(Mesh::Vertex_index(t[0]), Mesh::Vertex_index(t[1]), Mesh::Vertex_index(t[2]));
    if (f == Mesh::null_face())
      throw kernel::InvalidArgument("mesh solid: triangle " + std::to_string(m.mesh.number_of_faces()) +
                                    " cannot be added to a 2-manifold surface");
  }
  m.face_normal.resize(nt);
  m.edge_normal.resize(nt);
  m.vertex_normal.assign(nv, Vec3::Zero());
  for (std::size_t i = 0; i < nt; ++i) {
    const auto& t = tm.triangles[i];
    const Vec3 &a = tm.vertices[t[0]], &b = tm.vertices[t[1]], &c = tm.vertices[t[2]];
    const Vec3 n = safe_normalized((b - a).cross(c - a));
    m.face_normal[i] = n;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = tm.vertices[t[k]];
      const Vec3 e1 = tm.vertices[t[(k + 1) % 3]] - p, e2 = tm.vertices[t[(k + 2) % 3]] - p;
      const double denom = e1.norm() * e2.norm();
      const double angle = denom > 0 ? std::acos(std::clamp(e1.dot(e2) / denom, -1.0, 1.0)) : 0.0;
      m.vertex_normal[t[k]] += angle * n;
    }
  }
  for (Vec3& n : m.vertex_normal) n = safe_normalized(n);
  // Edge pseudo-normals: the sum of the two face normals, through the CGAL mesh's opposite halfedges.
  for (std::size_t i = 0; i < nt; ++i) {
    const Mesh::Face_index f(static_cast<Mesh::size_type>(i));
    Mesh::Halfedge_index h = m.mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = m.mesh.next(h)) {
      // Halfedge h runs from source to target; find which corner pair of triangle i it is.
      const std::uint32_t s = m.mesh.source(h).idx(), tg = m.mesh.target(h).idx();
      const auto& t = tm.triangles[i];
      int corner = 0;
      for (int c = 0; c < 3; ++c)
        if (t[c] == s && t[(c + 1) % 3] == tg) corner = c;
      const Mesh::Face_index g = m.mesh.face(m.mesh.opposite(h));
      const Vec3 other = g == Mesh::null_face() ? Vec3::Zero() : m.face_normal[g.idx()];
      m.edge_normal[i][corner] = safe_normalized(m.face_normal[i] + other);
    }
  }
  m.tree = std::make_unique<Tree>(faces(m.mesh).first, faces(m.mesh).second, m.mesh);
  m.tree->build();
  m.tree->accelerate_distance_queries();
  m.side = std::make_unique<Side>(*m.tree);
}

void MeshQuery::ensure_grid() const {
  std::call_once(grid_once_, [this] {
    Impl& m = *impl_;
    // At most 8M cells (16 MB); regions labelled by the exact ray-parity test.
    constexpr std::size_t kMaxGridCells = std::size_t(1) << 23;
    TriangleMesh tm;
    tm.vertices = m.vertices;
    tm.triangles = m.triangles;
    auto grid = std::make_unique<MeshGrid>(
        tm,
        [&m](const Vec3& p) -> signed char {
          const CGAL::Bounded_side bs = (*m.side)(Point(p.x(), p.y(), p.z()));
          return bs == CGAL::ON_BOUNDED_SIDE ? -1 : (bs == CGAL::ON_UNBOUNDED_SIDE ? 1 : 0);
        },
        kMaxGridCells);
    m.grid_ready.store(grid.get(), std::memory_order_release);
    m.grid = std::move(grid);
  });
}

bool MeshQuery::fast_side(const Vec3& x, double band, signed char& side, double& bound) const {
  const MeshGrid* g = impl_->grid_ready.load(std::memory_order_acquire);
  if (!g) {
    bound = 0.0;
    return false;
  }
  return g->lookup(x, band, side, bound);
}

MeshQuery::~MeshQuery() = default;

void MeshQuery::closest(const Vec3& x, double& distance, Vec3& closest, signed char& side) const {
  const Impl& m = *impl_;
  const Point q(x.x(), x.y(), x.z());
  const auto pp = m.tree->closest_point_and_primitive(q);
  closest = Vec3(pp.first.x(), pp.first.y(), pp.first.z());
  const Vec3 dx = x - closest;
  distance = dx.norm();
  if (distance == 0.0) {
    side = 0;
    return;
  }
  const std::size_t f = pp.second.idx();
  const auto& t = m.triangles[f];
  const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
  // Barycentric coordinates of the closest point.
  const Vec3 v0 = b - a, v1 = c - a, v2 = closest - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  Vec3 n = m.face_normal[f];
  if (den > 0) {
    const double l1 = (d11 * d20 - d01 * d21) / den, l2 = (d00 * d21 - d01 * d20) / den;
    const double lam[3] = {1.0 - l1 - l2, l1, l2};
    int zeros = 0, last_zero = -1, last_big = -1;
    for (int k = 0; k < 3; ++k) {
      if (lam[k] <= kFeatureTolerance) {
        ++zeros;
        last_zero = k;
      } else {
        last_big = k;
      }
    }
    if (zeros >= 2) {
      n = m.vertex_normal[t[last_big < 0 ? 0 : last_big]];
    } else if (zeros == 1) {
      // The edge opposite corner k joins corners k+1 and k+2: edge index k+1.
      n = m.edge_normal[f][(last_zero + 1) % 3];
    }
  }
  const double dot = dx.dot(n);
  if (std::abs(dot) > kTangentTolerance * distance) {
    side = dot > 0 ? 1 : -1;
    return;
  }
  const CGAL::Bounded_side bs = (*m.side)(q);
  side = bs == CGAL::ON_BOUNDED_SIDE ? -1 : (bs == CGAL::ON_UNBOUNDED_SIDE ? 1 : 0);
}

}  // namespace ffd::solids::detail
