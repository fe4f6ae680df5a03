// The STL grammar of the mesh syntax pass (../syntax.hpp, shared pieces in line_reader.hpp).
#include "line_reader.hpp"

#include "ffd/io/core/errors.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace ffd::io::detail::mesh_syntax {
namespace {

// A binary STL is an 80-byte header, a 4-byte triangle count and 50 bytes per triangle.
constexpr long long kStlHeaderBytes = 84;
constexpr long long kStlTriangleBytes = 50;
// Bytes of an STL file inspected to tell ASCII from binary (a binary header may also start with "solid").
constexpr std::size_t kStlProbeBytes = 512;

void check_binary_stl(const std::string& path, long long size) {
  if (size < kStlHeaderBytes) {
    throw ParseError(path, "truncated binary STL: " + std::to_string(size) +
                               " bytes, less than the 84-byte header and triangle count");
  }
  std::ifstream in(path, std::ios::binary);
  char header[kStlHeaderBytes];
  in.read(header, kStlHeaderBytes);
  std::uint32_t count = 0;
  std::memcpy(&count, header + 80, 4);
  const long long expected = kStlHeaderBytes + kStlTriangleBytes * static_cast<long long>(count);
  if (expected != size) {
    std::string msg = "binary STL declares " + count_text(count, "triangle", "triangles") + " (" +
                      std::to_string(expected) + " bytes) but the file has " + std::to_string(size) + " bytes";
    if (size < expected) {
      const long long whole = (size - kStlHeaderBytes) / kStlTriangleBytes;
      msg += ": truncated, triangle " + std::to_string(whole) + " is " +
             ((size - kStlHeaderBytes) % kStlTriangleBytes ? "incomplete" : "missing");
    } else {
      msg += ": " + std::to_string(size - expected) + " bytes follow the last declared triangle";
    }
    throw ParseError(path, msg);
  }
  // Vertex coordinates must be finite (normals are recomputed, so theirs do not matter).
  constexpr std::size_t kBlock = 4096;
  std::vector<char> buf(kBlock * kStlTriangleBytes);
  for (std::uint32_t first = 0; first < count; first += kBlock) {
    const std::uint32_t n = std::min<std::uint32_t>(kBlock, count - first);
    in.read(buf.data(), static_cast<std::streamsize>(n * kStlTriangleBytes));
    if (!in) throw ParseError(path, "binary STL: read error in triangle " + std::to_string(first));
    for (std::uint32_t t = 0; t < n; ++t) {
      for (int c = 0; c < 9; ++c) {
        float x;
        std::memcpy(&x, buf.data() + t * kStlTriangleBytes + 12 + 4 * c, 4);
        if (!std::isfinite(x)) {
          throw ParseError(path, "binary STL triangle " + std::to_string(first + t) + " has a non-finite coordinate (vertex " +
                                     std::to_string(c / 3) + ")");
        }
      }
    }
  }
}

void check_ascii_stl(const std::string& path) {
  enum class State { Start, Solid, Facet, Loop, EndLoop, AfterSolid };
  LineReader r(path, 0);
  State state = State::Start;
  long facet = -1;
  int vertices = 0;
  Tokens t;
  auto fail = [&](const std::string& what) { throw ParseError(path, what, r.number()); };
  auto found = [&](const Tokens& tk) { return quote(tk[0]); };
  while (r.next_tokens(t)) {
    const std::string key = lower(t[0]);
    switch (state) {
      case State::Start:
      case State::AfterSolid:
        if (key != "solid")
          fail(state == State::Start ? "expected 'solid', found " + found(t) : "unexpected " + found(t) + " after 'endsolid'");
        state = State::Solid;
        break;
      case State::Solid:
        if (key == "endsolid") {
          state = State::AfterSolid;
        } else if (key == "facet") {
          ++facet;
          if (t.size() > 1) {
            if (lower(t[1]) != "normal" || t.size() != 5)
              fail("facet " + std::to_string(facet) + ": expected 'facet normal nx ny nz'");
            for (int c = 2; c < 5; ++c) {
              double v;
              if (parse_double(t[c], v) == Number::NotNumber)
                fail("facet " + std::to_string(facet) + ": normal component " + quote(t[c]) + " is not a number");
            }
          }
          state = State::Facet;
        } else {
          fail("expected 'facet' or 'endsolid', found " + found(t));
        }
        break;
      case State::Facet:
        if (key != "outer" || t.size() != 2 || lower(t[1]) != "loop")
          fail("facet " + std::to_string(facet) + ": expected 'outer loop', found " + found(t));
        vertices = 0;
        state = State::Loop;
        break;
      case State::Loop:
        if (key == "vertex") {
          if (t.size() != 4)
            fail("facet " + std::to_string(facet) + ": expected 3 coordinates after 'vertex', found " + std::to_string(t.size() - 1));
          for (int c = 1; c < 4; ++c) {
            double v;
            const Number n = parse_double(t[c], v);
            if (n == Number::NotNumber) fail("facet " + std::to_string(facet) + ": coordinate " + quote(t[c]) + " is not a number");
            if (n == Number::NonFinite) fail("non-finite coordinate " + quote(t[c]) + " (facet " + std::to_string(facet) + ")");
          }
          ++vertices;
        } else if (key == "endloop") {
          if (vertices != 3)
            fail("facet " + std::to_string(facet) + " has " + count_text(vertices, "vertex", "vertices") +
                 " (an STL facet is a triangle)");
          state = State::EndLoop;
        } else {
          fail("facet " + std::to_string(facet) + ": expected 'vertex' or 'endloop', found " + found(t));
        }
        break;
      case State::EndLoop:
        if (key != "endfacet") fail("facet " + std::to_string(facet) + ": expected 'endfacet', found " + found(t));
        state = State::Solid;
        break;
    }
  }
  std::string what;
  switch (state) {
    case State::AfterSolid: return;
    case State::Start: what = "no 'solid' line (empty ASCII STL)"; break;
    case State::Solid: what = "file ends without 'endsolid'"; break;
    case State::Facet: what = "file ends inside facet " + std::to_string(facet) + " (expected 'outer loop')"; break;
    case State::Loop: what = "file ends inside facet " + std::to_string(facet) + " (missing 'endloop')"; break;
    case State::EndLoop: what = "file ends inside facet " + std::to_string(facet) + " (missing 'endfacet')"; break;
  }
  fail(what);
}

bool stl_looks_ascii(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char probe[kStlProbeBytes];
  in.read(probe, kStlProbeBytes);
  const std::size_t n = static_cast<std::size_t>(in.gcount());
  std::size_t i = 0;
  while (i < n && std::isspace(static_cast<unsigned char>(probe[i]))) ++i;
  if (n - i < 5 || lower(std::string_view(probe + i, 5)) != "solid") return false;
  for (std::size_t k = 0; k < n; ++k) {
    const unsigned char c = static_cast<unsigned char>(probe[k]);
    if ((c < 0x20 && !std::isspace(c)) || c == 0x7f) return false;
  }
  return true;
}

}  // namespace

MeshSyntax check_stl(const std::string& path, long long size) {
  MeshSyntax s;
  if (size >= kStlHeaderBytes) {
    std::ifstream in(path, std::ios::binary);
    char header[kStlHeaderBytes];
    in.read(header, kStlHeaderBytes);
    std::uint32_t count = 0;
    std::memcpy(&count, header + 80, 4);
    if (kStlHeaderBytes + kStlTriangleBytes * static_cast<long long>(count) == size) s.binary_stl = true;
  }
  if (!s.binary_stl && stl_looks_ascii(path)) {
    check_ascii_stl(path);
  } else {
    s.binary_stl = true;
    check_binary_stl(path, size);
  }
  return s;
}

}  // namespace ffd::io::detail::mesh_syntax
