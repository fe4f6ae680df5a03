// MeshSolid: the Solid concept for closed triangle meshes (see ffd/solids/mesh/solid.hpp). Classification runs the CGAL
// index of query.hpp in parallel batches; mass properties are mesh_mass_properties().
#include "ffd/solids/mesh/solid.hpp"

#include "ffd/solids/mesh/repair.hpp"
#include "query.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "union_find.hpp"

#include "ffd/solids/core/pullback.hpp"

#include <numeric>

namespace ffd::solids {
namespace {

std::size_t count_shells(const TriangleMesh& m) {
  detail::UnionFind sets(m.vertices.size());
  for (const auto& t : m.triangles) {
    sets.join(t[0], t[1]);
    sets.join(t[0], t[2]);
  }
  std::vector<unsigned char> used(m.vertices.size(), 0);
  for (const auto& t : m.triangles)
    for (auto v : t) used[v] = 1;
  std::size_t shells = 0;
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v) shells += used[v] && sets.find(v) == v;
  return shells;
}

}  // namespace

MeshSolid::MeshSolid(TriangleMesh mesh, std::size_t shells) : mesh_(std::move(mesh)) {
  if (mesh_.triangles.empty()) throw kernel::InvalidArgument("mesh solid: the mesh has no triangles");
  for (std::size_t i = 0; i < mesh_.vertices.size(); ++i) {
    if (!mesh_.vertices[i].allFinite())
      throw kernel::InvalidArgument("mesh solid: vertex " + std::to_string(i) + " is not finite");
    bounds_.extend(mesh_.vertices[i]);
  }
  std::size_t boundary = 0, nm_edges = 0, nm_vertices = 0, inconsistent = 0;
  std::string problem;
  check_mesh_combinatorics(mesh_, boundary, nm_edges, nm_vertices, inconsistent, problem);
  if (!problem.empty()) throw kernel::InvalidArgument("mesh solid: not a closed oriented 2-manifold: " + problem);
  volume_ = signed_volume(mesh_);
  if (!(volume_ > 0.0))
    throw kernel::InvalidArgument("mesh solid: the surface does not enclose a positive volume (is it inside out?)");
  shells_ = shells ? shells : count_shells(mesh_);
}

MeshSolid::~MeshSolid() = default;

const detail::MeshQuery& MeshSolid::query() const {
  std::call_once(query_once_, [this] { query_ = std::make_unique<detail::MeshQuery>(mesh_); });
  return *query_;
}

void MeshSolid::closest_points(const double* xyz, std::size_t n, double* distance, double* closest_xyz,
                               signed char* side) const {
  const detail::MeshQuery& q = query();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      double d;
      Vec3 c;
      signed char s;
      q.closest(Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), d, c, s);
      if (distance) distance[i] = d;
      if (closest_xyz)
        for (int k = 0; k < 3; ++k) closest_xyz[3 * i + k] = c[k];
      if (side) side[i] = s;
    }
  });
}

namespace {
/// Batches at least this large build the O(1) classification grid first (its build costs about as much as
/// this many exact queries).
constexpr std::size_t kGridMinQueries = 20000;
/// Points per parallel block of classify_deformed (buffers reused per thread: no page faults per call).
constexpr std::size_t kBlock = 512;
}  // namespace

void MeshSolid::classify(const double* xyz, std::size_t n, double tolerance_world, PointClass* out) const {
  if (!(tolerance_world >= 0.0)) throw kernel::InvalidArgument("classify: tolerance must be >= 0");
  const detail::MeshQuery& q = query();
  if (n >= kGridMinQueries) q.ensure_grid();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3 x(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (!x.allFinite()) {
        out[i] = PointClass::Outside;
        continue;
      }
      signed char s;
      double bound;
      if (q.fast_side(x, tolerance_world, s, bound)) {
        out[i] = s < 0 ? PointClass::Inside : PointClass::Outside;
        continue;
      }
      double d;
      Vec3 c;
      q.closest(x, d, c, s);
      out[i] = (d <= tolerance_world || s == 0) ? PointClass::Boundary : (s < 0 ? PointClass::Inside : PointClass::Outside);
    }
  });
}

void MeshSolid::classify_deformed(const kernel::DeformationStack& stack, const double* xyz, std::size_t n,
                                  double tolerance_world, PointClass* out) const {
  if (stack.empty()) {
    classify(xyz, n, tolerance_world, out);
    return;
  }
  if (!(tolerance_world >= 0.0)) throw kernel::InvalidArgument("classify: tolerance must be >= 0");
  const detail::MeshQuery& q = query();
  if (n >= kGridMinQueries) q.ensure_grid();
  classify_pulled_back(stack, xyz, n, kBlock, out, [&] {
    return [&](const Vec3& x, kernel::InverseStatus st) {
      const Mat3 J = st == kernel::InverseStatus::Identity ? Mat3::Identity() : stack.jacobian(x);
      // d_deformed >= d_source * sigma_min(J) and sigma_min >= 2 |det J| / |J|_F^2 (3x3): a source band wide
      // enough that a point outside it is outside the deformed band for sure.
      const double fro2 = J.squaredNorm(), det = std::abs(J.determinant());
      signed char s;
      double bound;
      if (det > 0.0 && q.fast_side(x, tolerance_world * fro2 / (2.0 * det), s, bound))
        return s < 0 ? PointClass::Inside : PointClass::Outside;
      double d;
      Vec3 c;
      q.closest(x, d, c, s);
      if (s == 0 || d == 0.0) return PointClass::Boundary;
      // First-order distance in the deformed space: phi / |grad psi| with grad psi = J^-T g (g = grad phi).
      const Vec3 g = (x - c) / d;
      const Vec3 w = J.transpose().partialPivLu().solve(g);
      const double wn = w.norm();
      const double d_deformed = (std::isfinite(wn) && wn > 0.0) ? d / wn : 0.0;
      return d_deformed <= tolerance_world ? PointClass::Boundary : (s < 0 ? PointClass::Inside : PointClass::Outside);
    };
  });
}

MassProperties MeshSolid::mass_properties(const kernel::DeformationStack& stack, const MassOptions& options) const {
  return mesh_mass_properties(mesh_, stack, options).properties;
}

}  // namespace ffd::solids
