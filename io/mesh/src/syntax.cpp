// The syntax pass of io/mesh/src/syntax.hpp. One small grammar per format, read line by line (binary data in blocks),
// with no allocation proportional to a declared count: counts are compared with the bytes left first.
// Element numbers in messages are 0-based, as in the other mesh messages ("face 3", "triangle 0").
#include "syntax.hpp"

#include "ffd/io/core/errors.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string_view>
#include <system_error>
#include <vector>

namespace ffd::io::detail {
namespace {

using Tokens = std::vector<std::string_view>;

// The shortest text a vertex or face can take, used to bound declared counts by the bytes that follow them:
// an OFF/PLY vertex "0 0 0\n" is 6 bytes, a triangle "3 0 1 2\n" 8 bytes; a binary STL triangle is 50 bytes.
constexpr long long kMinTextVertexBytes = 6;
constexpr long long kMinTextFaceBytes = 8;
constexpr long long kStlHeaderBytes = 84;
constexpr long long kStlTriangleBytes = 50;
// Bytes of an STL file inspected to tell ASCII from binary (a binary header may also start with "solid").
constexpr std::size_t kStlProbeBytes = 512;

/// A value read from the file, for a message: exact when it is an integer a long long holds, else %.6g (casting
/// 1e70 to an integer is undefined behaviour).
std::string number_text(double v) {
  if (std::abs(v) < 9e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string quote(std::string_view s) {
  constexpr std::size_t kShown = 40;  // keep a garbage token from making the one-line message huge
  std::string t(s.substr(0, kShown));
  for (char& c : t)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) == 0x7f) c = '?';
  return "'" + t + (s.size() > kShown ? "...'" : "'");
}

std::string lower(std::string_view s) {
  std::string t(s);
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t;
}

std::string count_text(long long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

Tokens split(std::string_view line) {
  Tokens out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

enum class Number { Ok, NotNumber, NonFinite };

Number parse_double(std::string_view tok, double& v) {
  std::string_view d = tok;
  if (d.size() > 1 && d[0] == '+' && d[1] != '-' && d[1] != '+') d.remove_prefix(1);
  const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), v, std::chars_format::general);
  if (end != d.data() + d.size() || d.empty()) return Number::NotNumber;
  if (ec == std::errc::result_out_of_range) {
    // Underflow reads as 0 (as strtod would); overflow is not a finite coordinate.
    std::string e = lower(d);
    const std::size_t x = e.find('e');
    const bool negative_exponent = x != std::string::npos && x + 1 < e.size() && e[x + 1] == '-';
    if (!negative_exponent) return Number::NonFinite;
    v = 0.0;
    return Number::Ok;
  }
  if (ec != std::errc()) return Number::NotNumber;
  return std::isfinite(v) ? Number::Ok : Number::NonFinite;
}

bool parse_integer(std::string_view tok, long long& v) {
  std::string_view d = tok;
  if (d.size() > 1 && d[0] == '+') d.remove_prefix(1);
  const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), v);
  return ec == std::errc() && end == d.data() + d.size() && !d.empty();
}

/// Reads lines with their 1-based numbers; strips '\r' and, when `comment` is non-zero, everything from it.
class LineReader {
 public:
  LineReader(const std::string& path, char comment) : in_(path, std::ios::binary), comment_(comment) {}
  bool next(std::string_view& line) {
    if (!std::getline(in_, text_)) return false;
    ++number_;
    consumed_ += static_cast<long long>(text_.size()) + 1;
    if (comment_ != 0) {
      const auto c = text_.find(comment_);
      if (c != std::string::npos) text_.resize(c);
    }
    if (!text_.empty() && text_.back() == '\r') text_.pop_back();
    line = text_;
    return true;
  }
  /// The next line holding a token (comments and blank lines skipped).
  bool next_tokens(Tokens& t) {
    std::string_view line;
    while (next(line)) {
      t = split(line);
      if (!t.empty()) return true;
    }
    return false;
  }
  long number() const { return number_; }
  long long consumed() const { return consumed_; }

 private:
  std::ifstream in_;
  std::string text_;
  char comment_;
  long number_ = 0;
  long long consumed_ = 0;
};

// ---------------------------------------------------------------------------------------------------------
// STL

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

// ---------------------------------------------------------------------------------------------------------
// OFF

/// [ST][C][N]OFF: texture coordinates, colours and normals after each vertex's x y z. Sets `values` to the
/// least number of values a vertex line of that variant holds (x y z, 3 normal, 3 colour, 2 texture).
bool is_off_header(const std::string& h, std::size_t& values, bool& colours, bool& normals, bool& textures) {
  std::string_view v = h;
  values = 3;
  textures = v.substr(0, 2) == "ST";
  if (textures) v.remove_prefix(2), values += 2;
  colours = !v.empty() && v[0] == 'C';
  if (colours) v.remove_prefix(1), values += 3;
  normals = !v.empty() && v[0] == 'N';
  if (normals) v.remove_prefix(1), values += 3;
  return v == "OFF";
}

/// An OFF colour as CGAL's scanner reads it: one value is an index into its colour map, three or four are
/// RGB(A), integers 0..255 or fractions 0..1. Anything else made it index out of its map or convert an
/// out-of-range double to an integer (undefined behaviour; found by fuzz_mesh_off). Returns what is wrong,
/// or an empty string.
std::string off_colour_problem(const Tokens& t, std::size_t first, std::size_t count) {
  if (count == 0) return {};
  if (count == 2 || count > 4)
    return "a colour has " + std::to_string(count) + " values (1 colour-map index, 3 RGB or 4 RGBA)";
  double c[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < count; ++i) {
    if (parse_double(t[first + i], c[i]) != Number::Ok)
      return "colour value " + quote(t[first + i]) + " is not a finite number";
  }
  if (count == 1) {
    constexpr double kMaxColourIndex = 2147483647.0;
    if (!(c[0] >= 0.0 && c[0] <= kMaxColourIndex)) return "colour-map index " + quote(t[first]) + " is out of range";
    return {};
  }
  const bool integers = std::floor(c[0]) == c[0] && std::floor(c[1]) == c[1] && std::floor(c[2]) == c[2];
  for (std::size_t i = 0; i < 3; ++i) {
    if (integers ? !(c[i] >= 0.0 && c[i] <= 255.0) : !(c[i] >= 0.0 && c[i] <= 1.0))
      return "colour value " + quote(t[first + i]) + " is out of range (" +
             (integers ? "integers 0 to 255" : "fractions 0 to 1") + ")";
  }
  return {};
}

void check_off(const std::string& path, long long size) {
  LineReader r(path, '#');
  auto fail = [&](const std::string& what) { throw ParseError(path, what, r.number()); };
  Tokens t;
  if (!r.next_tokens(t)) fail("no OFF header (the file holds only comments or blanks)");
  const std::string head(t[0]);
  std::size_t vertex_values = 3;
  bool colours = false, normals = false, textures = false;
  if (!is_off_header(head, vertex_values, colours, normals, textures)) {
    if (head.size() > 3 && head.compare(head.size() - 3, 3, "OFF") == 0)
      fail("unsupported OFF variant " + quote(head) + " (only 3-dimensional OFF, COFF, NOFF, STOFF are read)");
    fail("missing the OFF header: the first line must be 'OFF', found " + quote(head));
  }
  t.erase(t.begin());
  if (!t.empty() && lower(t[0]) == "binary") fail("binary OFF is not supported (write ASCII OFF)");
  if (t.empty() && !r.next_tokens(t)) fail("file ends before the counts line 'vertices faces edges'");
  const long counts_line = r.number();
  if (t.size() < 2 || t.size() > 3) fail("expected the counts 'vertices faces edges', found " + std::to_string(t.size()) + " values");
  long long nv = 0, nf = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    long long c;
    if (!parse_integer(t[i], c)) fail("count " + quote(t[i]) + " is not an integer (expected 'vertices faces edges')");
    if (c < 0) fail("negative count " + std::to_string(c) + " (expected 'vertices faces edges')");
    if (i == 0) nv = c;
    if (i == 1) nf = c;
  }
  const long long left = size - r.consumed();
  // Bound the counts by the bytes that follow before anything is read or allocated (no overflow: both are
  // below 2^63 / 8 or the comparison is decided by the first term).
  const long double need = static_cast<long double>(nv) * kMinTextVertexBytes + static_cast<long double>(nf) * kMinTextFaceBytes;
  if (need > static_cast<long double>(left)) {
    fail("declares " + count_text(nv, "vertex", "vertices") + " and " + count_text(nf, "face", "faces") +
         ", which needs at least " + std::to_string(static_cast<unsigned long long>(std::min(need, 1e19L))) +
         " bytes, but only " + std::to_string(left) + " bytes follow (wrong counts or a truncated file)");
  }
  for (long long v = 0; v < nv; ++v) {
    if (!r.next_tokens(t)) {
      fail("file ends after " + std::to_string(v) + " of " + std::to_string(nv) + " vertices (counts on line " +
           std::to_string(counts_line) + ")");
    }
    if (t.size() < 3) fail("vertex " + std::to_string(v) + " has " + std::to_string(t.size()) + " coordinates, expected 3");
    // CGAL's scanner reads the variant's extra values whether or not the line has them (an STOFF vertex line
    // without its texture pair made it read out of bounds: found by fuzz_mesh_off).
    if (t.size() < vertex_values)
      fail("vertex " + std::to_string(v) + " has " + std::to_string(t.size()) + " values, but a " + head + " vertex has " +
           std::to_string(vertex_values));
    for (std::size_t c = 0; c < t.size(); ++c) {
      double x;
      const Number n = parse_double(t[c], x);
      if (n == Number::NotNumber) fail("vertex " + std::to_string(v) + ": " + quote(t[c]) + " is not a number");
      if (n == Number::NonFinite && c < 3) fail("non-finite coordinate " + quote(t[c]) + " (vertex " + std::to_string(v) + ")");
    }
    if (colours) {  // x y z, [normal], colour, [texture]
      const std::size_t first = normals ? 6 : 3;
      const std::size_t count = t.size() - first - (textures ? 2 : 0);
      const std::string why = off_colour_problem(t, first, count);
      if (!why.empty()) fail("vertex " + std::to_string(v) + ": " + why);
    }
  }
  constexpr std::size_t kMaxColourValues = 4;  // an optional RGB or RGBA colour after a face's indices
  for (long long f = 0; f < nf; ++f) {
    if (!r.next_tokens(t)) {
      fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces (counts on line " +
           std::to_string(counts_line) + ")");
    }
    const std::string face = "face " + std::to_string(f);
    long long k;
    if (!parse_integer(t[0], k)) fail(face + ": vertex count " + quote(t[0]) + " is not an integer");
    if (k < 3) fail(face + " has " + std::to_string(k) + " vertices (at least 3 needed)");
    if (static_cast<long long>(t.size()) - 1 < k)
      fail(face + " declares " + std::to_string(k) + " vertices but lists " + std::to_string(t.size() - 1));
    if (static_cast<long long>(t.size()) - 1 - k > static_cast<long long>(kMaxColourValues))
      fail(face + " declares " + std::to_string(k) + " vertices but the line holds " + std::to_string(t.size() - 1) + " values");
    const std::string why = off_colour_problem(t, static_cast<std::size_t>(k) + 1, t.size() - 1 - static_cast<std::size_t>(k));
    if (!why.empty()) fail(face + ": " + why);
    for (long long i = 1; i <= k; ++i) {
      long long idx;
      if (!parse_integer(t[i], idx)) fail(face + ": vertex index " + quote(t[i]) + " is not an integer");
      if (idx < 0) fail(face + ": vertex index " + std::to_string(idx) + " is negative");
      if (idx >= nv)
        fail(face + ": vertex index " + std::to_string(idx) + " is out of range (the file has " +
             count_text(nv, "vertex", "vertices") + ", indices from 0)");
    }
  }
  if (r.next_tokens(t))
    fail("unexpected data after the " + count_text(nf, "face", "faces") + " declared on line " + std::to_string(counts_line) +
         ": " + quote(t[0]));
}

// ---------------------------------------------------------------------------------------------------------
// OBJ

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

// ---------------------------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type(std::string_view name, PlyType& t) {
  static const std::array<std::pair<const char*, PlyType>, 16> kTypes{{
      {"char", PlyType::Int8},     {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},   {"uint8", PlyType::UInt8},
      {"short", PlyType::Int16},   {"int16", PlyType::Int16},     {"ushort", PlyType::UInt16}, {"uint16", PlyType::UInt16},
      {"int", PlyType::Int32},     {"int32", PlyType::Int32},     {"uint", PlyType::UInt32},   {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32}, {"float32", PlyType::Float32}, {"double", PlyType::Float64}, {"float64", PlyType::Float64},
  }};
  for (const auto& [n, ty] : kTypes)
    if (name == n) {
      t = ty;
      return true;
    }
  return false;
}

int ply_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

bool ply_is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8;
  PlyType type = PlyType::Float32;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
  long line = 0;
  long long min_bytes() const {
    long long b = 0;
    for (const auto& p : properties) b += p.list ? ply_size(p.count_type) : ply_size(p.type);
    return b;
  }
};

/// Reads binary PLY values in either byte order.
class BinaryReader {
 public:
  BinaryReader(std::ifstream& in, bool big_endian) : in_(in), swap_(big_endian) {}
  bool read(PlyType t, double& v) {
    unsigned char b[8];
    const int n = ply_size(t);
    if (!in_.read(reinterpret_cast<char*>(b), n)) return false;
    if (swap_) std::reverse(b, b + n);
    switch (t) {
      case PlyType::Int8: v = static_cast<std::int8_t>(b[0]); break;
      case PlyType::UInt8: v = b[0]; break;
      case PlyType::Int16: v = get<std::int16_t>(b); break;
      case PlyType::UInt16: v = get<std::uint16_t>(b); break;
      case PlyType::Int32: v = get<std::int32_t>(b); break;
      case PlyType::UInt32: v = get<std::uint32_t>(b); break;
      case PlyType::Float32: v = get<float>(b); break;
      case PlyType::Float64: v = get<double>(b); break;
    }
    return true;
  }

 private:
  template <class T>
  static T get(const unsigned char* b) {
    T x;
    std::memcpy(&x, b, sizeof x);
    return x;
  }
  std::ifstream& in_;
  bool swap_;
};

void check_ply(const std::string& path, long long size) {
  LineReader r(path, 0);
  auto fail = [&](const std::string& what) { throw ParseError(path, what, r.number()); };
  std::string_view line;
  if (!r.next(line) || split(line).size() != 1 || split(line)[0] != "ply") fail("not a PLY file (the first line must be 'ply')");
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  Tokens t;
  while (!ended && r.next_tokens(t)) {
    const std::string_view key = t[0];
    // The format line comes straight after the magic line (and CGAL's reader relies on it).
    if (format.empty() && key != "format") fail("expected the 'format' line right after 'ply', found " + quote(key));
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (t.size() != 3) fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      format = std::string(t[1]);
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        fail("unsupported PLY format " + quote(t[1]) + " (ascii, binary_little_endian or binary_big_endian)");
      if (t[2] != "1.0") fail("unsupported PLY version " + quote(t[2]) + " (1.0 is read)");
    } else if (key == "element") {
      if (t.size() != 3) fail("expected 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(t[1]);
      e.line = r.number();
      if (!parse_integer(t[2], e.count) || e.count < 0)
        fail("element '" + e.name + "' count " + quote(t[2]) + " is not a non-negative integer");
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) fail("'property' before any 'element'");
      PlyProperty p;
      if (t.size() >= 2 && t[1] == "list") {
        if (t.size() != 5) fail("expected 'property list <count type> <item type> <name>'");
        if (!ply_type(t[2], p.count_type)) fail("unsupported property type " + quote(t[2]));
        if (!ply_is_integer(p.count_type)) fail("list count type " + quote(t[2]) + " must be an integer type");
        if (!ply_type(t[3], p.type)) fail("unsupported property type " + quote(t[3]));
        p.list = true;
        p.name = std::string(t[4]);
      } else {
        if (t.size() != 3) fail("expected 'property <type> <name>'");
        if (!ply_type(t[1], p.type)) fail("unsupported property type " + quote(t[1]));
        p.name = std::string(t[2]);
      }
      elements.back().properties.push_back(std::move(p));
    } else if (key == "end_header") {
      ended = true;
    } else {
      fail("unexpected " + quote(key) + " in the PLY header");
    }
  }
  if (!ended) fail("file ends before 'end_header'");
  if (format.empty()) fail("the header has no 'format' line");

  // What a solid needs: vertices with x y z, faces with a list of vertex indices.
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  for (const auto& e : elements) {
    if (e.name == "vertex") vertex = &e;
    if (e.name == "face") face = &e;
  }
  if (!vertex) throw ParseError(path, "the PLY header declares no 'vertex' element");
  for (const char* c : {"x", "y", "z"}) {
    const auto it = std::find_if(vertex->properties.begin(), vertex->properties.end(), [&](const PlyProperty& p) { return p.name == c; });
    if (it == vertex->properties.end() || it->list)
      throw ParseError(path, std::string("element 'vertex' has no scalar property '") + c + "'", vertex->line);
    // CGAL reads coordinates as float or double only (an int16 'z' made it call through a null pointer:
    // found by fuzz_mesh_ply).
    if (ply_is_integer(it->type))
      throw ParseError(path, std::string("vertex property '") + c + "' must be float or double, not an integer type",
                       vertex->line);
  }
  if (face) {
    const auto it = std::find_if(face->properties.begin(), face->properties.end(), [](const PlyProperty& p) {
      return p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
    });
    if (it == face->properties.end())
      throw ParseError(path, "element 'face' has no list property 'vertex_indices'", face->line);
    if (!ply_is_integer(it->type))
      throw ParseError(path, "face property 'vertex_indices' must hold integers, not floating point", face->line);
  }

  const long long left = size - r.consumed();
  const long long nv = vertex->count;
  auto is_coordinate = [](const PlyElement& e, const PlyProperty& p) {
    return e.name == "vertex" && (p.name == "x" || p.name == "y" || p.name == "z");
  };
  auto is_indices = [](const PlyElement& e, const PlyProperty& p) {
    return e.name == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index");
  };

  if (format != "ascii") {
    long double need = 0;
    for (const auto& e : elements) need += static_cast<long double>(e.count) * e.min_bytes();
    if (need > static_cast<long double>(left)) {
      std::string declared;
      for (const auto& d : elements) declared += (declared.empty() ? "" : ", ") + std::to_string(d.count) + " " + d.name;
      throw ParseError(path, "the header declares " + declared + " elements, at least " +
                                 std::to_string(static_cast<unsigned long long>(std::min(need, 1e19L))) +
                                 " bytes of data, but only " + std::to_string(left) +
                                 " bytes follow it (wrong counts or a truncated file)");
    }
    std::ifstream in(path, std::ios::binary);
    in.seekg(r.consumed());
    BinaryReader br(in, format == "binary_big_endian");
    for (const auto& e : elements) {
      for (long long i = 0; i < e.count; ++i) {
        const std::string where = e.name + " " + std::to_string(i);
        for (const auto& p : e.properties) {
          double v;
          if (!p.list) {
            if (!br.read(p.type, v)) throw ParseError(path, "data ends inside " + where + " (truncated file)");
            if (is_coordinate(e, p) && !std::isfinite(v))
              throw ParseError(path, where + " has a non-finite coordinate " + p.name);
            continue;
          }
          double k;
          if (!br.read(p.count_type, k)) throw ParseError(path, "data ends inside " + where + " (truncated file)");
          if (k < 0) throw ParseError(path, where + ": negative list length " + number_text(k));
          if (k != std::floor(k)) throw ParseError(path, where + ": list length " + number_text(k) + " is not an integer");
          // Every item takes at least a byte: a longer list cannot be in the file (and is no long long).
          if (k > static_cast<double>(size))
            throw ParseError(path, where + ": a list of " + number_text(k) + " items, longer than the file (" +
                                       std::to_string(size) + " bytes)");
          if (is_indices(e, p) && k < 3)
            throw ParseError(path, where + " has " + number_text(k) + " vertices (at least 3 needed)");
          for (long long j = 0; j < static_cast<long long>(k); ++j) {
            if (!br.read(p.type, v)) throw ParseError(path, "data ends inside " + where + " (truncated file)");
            if (is_indices(e, p) && (v < 0 || v >= static_cast<double>(nv)))
              throw ParseError(path, where + ": vertex index " + number_text(v) +
                                         " is out of range (the file has " + count_text(nv, "vertex", "vertices") + ")");
          }
        }
      }
    }
    in.peek();
    if (!in.eof()) {
      const long long pos = static_cast<long long>(in.tellg());
      throw ParseError(path, std::to_string(size - pos) + " bytes follow the last declared element (wrong counts)");
    }
    return;
  }

  // ASCII: one element per line.
  long long need = 0;
  for (const auto& e : elements) {
    if (e.count > left) need = left + 1;
    else need += e.count * 2;  // each element at least one value and a line end
  }
  if (need > left) {
    throw ParseError(path, "the header declares more elements than the " + std::to_string(left) +
                               " bytes after it can hold (wrong counts or a truncated file)");
  }
  for (const auto& e : elements) {
    for (long long i = 0; i < e.count; ++i) {
      const std::string where = e.name + " " + std::to_string(i);
      if (!r.next_tokens(t)) {
        fail("file ends after " + std::to_string(i) + " of " + std::to_string(e.count) + " " + e.name +
             " elements (declared on line " + std::to_string(e.line) + ")");
      }
      std::size_t pos = 0;
      for (const auto& p : e.properties) {
        auto value = [&](PlyType ty, const char* what) {
          if (pos >= t.size()) fail(where + ": the line ends before " + what + " '" + p.name + "'");
          double v;
          const Number n = parse_double(t[pos], v);
          if (n == Number::NotNumber || (ply_is_integer(ty) && v != std::floor(v)))
            fail(where + ": " + quote(t[pos]) + " is not a valid " + (ply_is_integer(ty) ? "integer" : "number") + " for '" + p.name + "'");
          if (n == Number::NonFinite) fail(where + ": non-finite value " + quote(t[pos]) + " for '" + p.name + "'");
          ++pos;
          return v;
        };
        if (!p.list) {
          value(p.type, "property");
          continue;
        }
        const double k = value(p.count_type, "the length of");
        if (k < 0) fail(where + ": negative list length");
        // Bounded by what the line holds before any cast (a length of 1e70 is not a long long).
        if (k > static_cast<double>(t.size() - pos))
          fail(where + ": a list of " + quote(t[pos - 1]) + " items, but the line holds only " +
               std::to_string(t.size() - pos) + " more values");
        if (is_indices(e, p) && k < 3) fail(where + " has " + std::to_string(static_cast<long long>(k)) + " vertices (at least 3 needed)");
        for (long long j = 0; j < static_cast<long long>(k); ++j) {
          const double v = value(p.type, "an item of");
          if (is_indices(e, p) && (v < 0 || v >= static_cast<double>(nv)))
            fail(where + ": vertex index " + number_text(v) + " is out of range (the file has " +
                 count_text(nv, "vertex", "vertices") + ")");
        }
      }
      if (pos != t.size())
        fail(where + ": " + std::to_string(t.size()) + " values on the line, the header declares " + std::to_string(pos));
    }
  }
  if (r.next_tokens(t)) fail("unexpected data after the last declared element: " + quote(t[0]));
}

}  // namespace

MeshSyntax check_mesh_syntax(const std::string& path, const std::string& ext, long long size) {
  if (ext == ".stl") return check_stl(path, size);
  if (ext == ".off") check_off(path, size);
  if (ext == ".obj") check_obj(path);
  if (ext == ".ply") check_ply(path, size);
  return {};
}

}  // namespace ffd::io::detail
