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

}  // namespace ffd::io
