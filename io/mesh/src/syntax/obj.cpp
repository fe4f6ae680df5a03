// The OBJ grammar of the mesh syntax pass (../syntax.hpp, shared pieces in line_reader.hpp).
#include "line_reader.hpp"

#include "ffd/io/core/errors.hpp"

#include <array>
#include <string>
#include <string_view>

namespace ffd::io::detail::mesh_syntax {
namespace {

/// The OBJ statements CGAL's reader accepts (it refuses the file at any other, 'l' and 'mg' included).
bool is_known_obj_statement(std::string_view s) {
  static const std::array<const char*, 47> kKnown{
      "v",        "vt",       "vn",     "vp",    "f",     "p",        "o",      "g",      "s",
      "usemtl",   "mtllib",   "bevel",  "lod",   "ctech", "c_interp", "usemap",  "stech",  "d_interp", "shadow_obj",
      "trace_obj", "cstype",  "deg",    "step",  "bmat",  "con",     "curv",     "curv2",  "surf",   "parm",
      "trim",     "hole",     "scrv",   "sp",    "end",   "surf_1",  "q0_1",     "q1_1",   "curv2d_1", "surf_2",
      "q0_2",     "q1_2",     "curv2d_2", "bsp", "bzp",   "cdc",     "cdp",      "res"};
  return std::any_of(kKnown.begin(), kKnown.end(), [&](const char* k) { return s == k; });
}

}  // namespace

void check_obj(const std::string& path) {
  LineReader r(path, '#');
  auto fail = [&](const std::string& what) { throw ParseError(path, what, r.number()); };
  long long vertices = 0, faces = 0;
  long long max_index = 0, max_face = -1;
  long max_line = 0;
  Tokens t;
  while (r.next_tokens(t)) {
    if (t[0] == "v") {
      if (t.size() < 4) fail("vertex " + std::to_string(vertices) + " ('v') has " + std::to_string(t.size() - 1) + " coordinates, expected 3");
      for (std::size_t c = 1; c < t.size(); ++c) {
        double x;
        const Number n = parse_double(t[c], x);
        if (n == Number::NotNumber) fail("vertex " + std::to_string(vertices) + ": " + quote(t[c]) + " is not a number");
        if (n == Number::NonFinite) fail("non-finite coordinate " + quote(t[c]) + " (vertex " + std::to_string(vertices) + ")");
      }
      ++vertices;
    } else if (t[0] == "f") {
      const std::string face = "face " + std::to_string(faces);
      if (t.size() < 4) fail(face + " has " + std::to_string(t.size() - 1) + " vertices (at least 3 needed)");
      for (std::size_t i = 1; i < t.size(); ++i) {
        const std::string_view ref = t[i].substr(0, t[i].find('/'));
        long long idx;
        if (!parse_integer(ref, idx)) fail(face + ": " + quote(t[i]) + " is not a vertex index");
        if (idx == 0) fail(face + ": vertex index 0 (OBJ indices start at 1)");
        if (idx < 0 && vertices + idx < 0)
          fail(face + ": relative vertex index " + std::to_string(idx) + " reaches before the first vertex (" +
               count_text(vertices, "vertex is", "vertices are") + " defined above it)");
        if (idx > max_index) {
          max_index = idx;
          max_face = faces;
          max_line = r.number();
        }
      }
      ++faces;
    } else if (!is_known_obj_statement(t[0])) {
      fail("OBJ statement " + quote(t[0]) + " is unknown or not supported (a solid needs 'v' and 'f' lines)");
    }
    // The other statements (vn, vt, g, o, s, usemtl, mtllib, p, ...) carry nothing the solid needs.
  }
  if (faces == 0)
    throw ParseError(path, "empty mesh: no faces ('f' lines) in the file, " + count_text(vertices, "vertex", "vertices"));
  if (max_index > vertices) {
    throw ParseError(path, "face " + std::to_string(max_face) + " refers to vertex " + std::to_string(max_index) +
                               " but the file has " + count_text(vertices, "vertex", "vertices"),
                     max_line);
  }
}

}  // namespace ffd::io::detail::mesh_syntax
