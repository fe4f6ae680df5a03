#include "ffd/solids/core/triangle_mesh.hpp"

#include <Eigen/Geometry>

namespace ffd::solids {

double signed_volume(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return 0.0;
  const kernel::Vec3 o = mesh.vertices.front();
  double six_v = 0.0;
  for (const auto& t : mesh.triangles) {
    const kernel::Vec3 a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6.0;
}

}  // namespace ffd::solids
