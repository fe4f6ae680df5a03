// The OFF grammar of the mesh syntax pass (../syntax.hpp, shared pieces in line_reader.hpp).
#include "line_reader.hpp"

#include "ffd/io/core/errors.hpp"

#include <cstddef>
#include <string>
#include <string_view>

namespace ffd::io::detail::mesh_syntax {
namespace {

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

}  // namespace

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

}  // namespace ffd::io::detail::mesh_syntax
