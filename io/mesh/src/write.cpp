// Mesh writers (binary and ASCII STL, OFF, OBJ, PLY), atomic. No CGAL needed: the formats are simple, and
// writing them here keeps full control of precision (the round-trip decimals of ffd/io/core/text.hpp, float32
// only where STL demands it).
#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/core/text.hpp"
#include "ffd/io/mesh/file.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <string>

namespace ffd::io {
namespace {

using kernel::Vec3;

Vec3 unit_normal(const solids::TriangleMesh& m, const std::array<std::uint32_t, 3>& t) {
  const Vec3 n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

template <class T>
void put_le(std::ostream& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the target machines are little-endian (x86-64)
  out.write(b, sizeof(T));
}

void write_stl_binary(std::ostream& out, const solids::TriangleMesh& m) {
  char header[80] = {};
  std::snprintf(header, sizeof header, "ffd binary STL, %zu triangles", m.triangles.size());
  out.write(header, 80);
  put_le<std::uint32_t>(out, static_cast<std::uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    const Vec3 n = unit_normal(m, t);
    for (int c = 0; c < 3; ++c) put_le<float>(out, static_cast<float>(n[c]));
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) put_le<float>(out, static_cast<float>(m.vertices[t[k]][c]));
    put_le<std::uint16_t>(out, 0);
  }
}

void write_stl_ascii(std::ostream& out, const solids::TriangleMesh& m) {
  std::string s = "solid ffd\n";
  for (const auto& t : m.triangles) {
    const Vec3 n = unit_normal(m, t);
    s += "  facet normal ";
    for (int c = 0; c < 3; ++c) {
      append_round_trip(s, n[c]);
      s += c < 2 ? " " : "\n";
    }
    s += "    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      s += "      vertex ";
      for (int c = 0; c < 3; ++c) {
        append_round_trip(s, m.vertices[t[k]][c]);
        s += c < 2 ? " " : "\n";
      }
    }
    s += "    endloop\n  endfacet\n";
    if (s.size() > (1u << 20)) {
      out << s;
      s.clear();
    }
  }
  s += "endsolid ffd\n";
  out << s;
}

/// OFF and OBJ: a header, one line per vertex ("PREFIX x y z"), one per triangle ("PREFIX i j k" with indices
/// from `base`), through a 1 MiB buffer.
void write_text_mesh(std::ostream& out, const solids::TriangleMesh& m, std::string header, const char* vertex_prefix,
                     const char* face_prefix, std::uint32_t base) {
  std::string s = std::move(header);
  const auto flush_if_full = [&] {
    if (s.size() > (1u << 20)) {
      out << s;
      s.clear();
    }
  };
  for (const Vec3& p : m.vertices) {
    s += vertex_prefix;
    append_round_trip(s, p.x());
    s += ' ';
    append_round_trip(s, p.y());
    s += ' ';
    append_round_trip(s, p.z());
    s += '\n';
    flush_if_full();
  }
  for (const auto& t : m.triangles) {
    s += face_prefix + std::to_string(t[0] + base) + " " + std::to_string(t[1] + base) + " " + std::to_string(t[2] + base) + "\n";
    flush_if_full();
  }
  out << s;
}

void write_off(std::ostream& out, const solids::TriangleMesh& m) {
  write_text_mesh(out, m, "OFF\n" + std::to_string(m.vertices.size()) + " " + std::to_string(m.triangles.size()) + " 0\n", "",
                  "3 ", 0);
}

void write_obj(std::ostream& out, const solids::TriangleMesh& m) { write_text_mesh(out, m, "# ffd mesh\n", "v ", "f ", 1); }

void write_ply(std::ostream& out, const solids::TriangleMesh& m) {
  out << "ply\nformat binary_little_endian 1.0\ncomment ffd mesh\nelement vertex " << m.vertices.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : m.vertices)
    for (int c = 0; c < 3; ++c) put_le<double>(out, p[c]);
  for (const auto& t : m.triangles) {
    put_le<unsigned char>(out, 3);
    for (int k = 0; k < 3; ++k) put_le<std::int32_t>(out, static_cast<std::int32_t>(t[k]));
  }
}

}  // namespace

void write_mesh(const std::string& path, const solids::TriangleMesh& mesh, const MeshWriteOptions& options) {
  const std::string ext = file_extension(path);
  if (!is_mesh_output_extension(ext))
    throw ParseError(path, "cannot write a mesh here: the extension must be one of " + extension_list(mesh_output_extensions()) +
                               " (3MF and AMF are read only)");
  for (const auto& t : mesh.triangles)
    for (auto v : t)
      if (v >= mesh.vertices.size()) throw kernel::InvalidArgument("write_mesh: triangle index out of range");
  write_file_atomically(path, [&](std::ostream& out) {
    if (ext == ".stl") {
      if (options.ascii)
        write_stl_ascii(out, mesh);
      else
        write_stl_binary(out, mesh);
    } else if (ext == ".off") {
      write_off(out, mesh);
    } else if (ext == ".obj") {
      write_obj(out, mesh);
    } else {
      write_ply(out, mesh);
    }
  });
}

namespace {

// A closed box (8 corners, 12 outward triangles): around each end c0, c1 the corners c ± a ± b, with a, b orthogonal
// to c1 - c0 and a × b along c1 - c0 (right-handed), which the winding below assumes.
void add_box(solids::TriangleMesh& m, const Vec3& c0, const Vec3& c1, const Vec3& a, const Vec3& b) {
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  // Corners 0..3 around the end c0, 4..7 around c1, in the order (-a-b), (+a-b), (+a+b), (-a+b).
  for (const Vec3& c : {c0, c1}) {
    m.vertices.push_back(c - a - b);
    m.vertices.push_back(c + a - b);
    m.vertices.push_back(c + a + b);
    m.vertices.push_back(c - a + b);
  }
  static const std::uint32_t quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                            {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& q : quads) {
    m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
    m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

}  // namespace

void write_wireframe(const std::string& path, const std::vector<Vec3>& points,
                     const std::vector<std::array<int, 2>>& edges, double tube_radius) {
  const std::string ext = file_extension(path);
  for (const auto& e : edges)
    for (int v : e)
      if (v < 0 || static_cast<std::size_t>(v) >= points.size())
        throw kernel::InvalidArgument("write_wireframe: edge index out of range");
  if (ext == ".obj") {
    write_file_atomically(path, [&](std::ostream& out) {
      std::string buf = "# ffd lattice control net: " + std::to_string(points.size()) + " points, " +
                        std::to_string(edges.size()) + " edges\n";
      for (const Vec3& p : points) {
        buf += "v ";
        append_round_trip(buf, p.x());
        buf += ' ';
        append_round_trip(buf, p.y());
        buf += ' ';
        append_round_trip(buf, p.z());
        buf += '\n';
      }
      for (const auto& e : edges) buf += "l " + std::to_string(e[0] + 1) + " " + std::to_string(e[1] + 1) + "\n";
      out << buf;
    });
    return;
  }
  if (!is_mesh_output_extension(ext))
    throw ParseError(path, "cannot write a wireframe here: .obj (lines) or " + extension_list(mesh_output_extensions()) +
                               " (tubes)");
  if (!(tube_radius > 0.0) || !std::isfinite(tube_radius))
    throw kernel::InvalidArgument("write_wireframe: the tube radius must be positive");
  // Tubes: a square prism along each edge, a cube at each point; separate closed shells.
  solids::TriangleMesh m;
  for (const auto& e : edges) {
    const Vec3 p = points[e[0]], q = points[e[1]];
    const Vec3 d = q - p;
    if (d.norm() <= 0.0) continue;
    const Vec3 n = d.normalized();
    const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 a = tube_radius * n.cross(helper).normalized();
    const Vec3 b = tube_radius * n.cross(a).normalized();
    // Each tube starts and ends inside its points' cubes, so neighbouring tubes share no corner.
    const double inset = std::min(1.5 * tube_radius, 0.25 * d.norm());
    add_box(m, p + inset * n, q - inset * n, a, b);  // b = n × a, so a × b points along n
  }
  for (const Vec3& p : points) {
    const Vec3 h = 2.0 * tube_radius * Vec3::UnitZ();
    add_box(m, p - h, p + h, 2.0 * tube_radius * Vec3::UnitX(), 2.0 * tube_radius * Vec3::UnitY());
  }
  write_mesh(path, m);
}

}  // namespace ffd::io
