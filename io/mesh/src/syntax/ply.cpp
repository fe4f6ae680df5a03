// The PLY grammar of the mesh syntax pass (../syntax.hpp, shared pieces in line_reader.hpp).
#include "line_reader.hpp"

#include "ffd/io/core/errors.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ffd::io::detail::mesh_syntax {
namespace {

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

}  // namespace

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

}  // namespace ffd::io::detail::mesh_syntax
