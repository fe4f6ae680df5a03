// Reading AMF (Additive Manufacturing File Format, ISO/ASTM 52915), OpenSCAD's other export, with expat (Debian's
// libexpat1-dev): a streaming parser, so the file is read in blocks and only the vertices and triangles are kept.
// expat is C: the handlers never throw through it, they record the first problem and stop the parser
// (XML_StopParser), and the reader throws once XML_ParseBuffer has returned. Element numbers in messages are
// 0-based and per object (the indices a triangle uses), as in the other mesh messages.
#include "read_amf.hpp"

#include "ffd/io/core/errors.hpp"
#include "syntax/line_reader.hpp"

#include <expat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ffd::io::detail {
namespace {

using mesh_syntax::Number;
using mesh_syntax::quote;

// Bytes handed to expat per call.
constexpr int kBlockBytes = 1 << 16;
// The longest value of a coordinate or an index: a number is far shorter; a longer text is not buffered.
constexpr std::size_t kMaxValueChars = 256;

// The elements the reader understands, each under one parent. Anything else is skipped with what it holds.
enum class El { None, Amf, Object, Mesh, Vertices, Vertex, Coordinates, X, Y, Z, Volume, Triangle, V1, V2, V3 };

struct Known {
  const char* name;
  El element;
  El parent;
};

constexpr std::array<Known, 14> kKnown{{
    {"amf", El::Amf, El::None},
    {"object", El::Object, El::Amf},
    {"mesh", El::Mesh, El::Object},
    {"vertices", El::Vertices, El::Mesh},
    {"vertex", El::Vertex, El::Vertices},
    {"coordinates", El::Coordinates, El::Vertex},
    {"x", El::X, El::Coordinates},
    {"y", El::Y, El::Coordinates},
    {"z", El::Z, El::Coordinates},
    {"volume", El::Volume, El::Mesh},
    {"triangle", El::Triangle, El::Volume},
    {"v1", El::V1, El::Triangle},
    {"v2", El::V2, El::Triangle},
    {"v3", El::V3, El::Triangle},
}};

const Known* known(std::string_view name) {
  for (const Known& k : kKnown)
    if (name == k.name) return &k;
  return nullptr;
}

const char* name_of(El e) {
  for (const Known& k : kKnown)
    if (k.element == e) return k.name;
  return "";
}

std::string tag(const char* name) { return std::string("<") + name + ">"; }

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// The unit attribute for the report and its warning: lower case, at most kMaxValueChars, control characters
/// as '?'.
std::string unit_text(std::string_view attribute) {
  std::string u = mesh_syntax::lower(trimmed(attribute).substr(0, kMaxValueChars));
  for (char& c : u)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return u;
}

class AmfParser {
 public:
  explicit AmfParser(const std::string& path) : path_(path), parser_(XML_ParserCreate(nullptr)) {
    if (!parser_) throw IoError(path, path + ": cannot read: out of memory for the XML parser");
    XML_SetUserData(parser_.get(), this);
    XML_SetElementHandler(parser_.get(), &AmfParser::on_start, &AmfParser::on_end);
    XML_SetCharacterDataHandler(parser_.get(), &AmfParser::on_text);
    XML_SetStartDoctypeDeclHandler(parser_.get(), &AmfParser::on_doctype);
  }

  AmfSoup read() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw IoError(path_, path_ + ": cannot open: permission denied or unreadable");
    for (bool last = false; !last;) {
      void* buf = XML_GetBuffer(parser_.get(), kBlockBytes);
      if (!buf) throw IoError(path_, path_ + ": cannot read: out of memory for the XML parser");
      in.read(static_cast<char*>(buf), kBlockBytes);
      const std::streamsize n = in.gcount();
      if (in.bad()) throw IoError(path_, path_ + ": read error");
      last = n < kBlockBytes;
      if (XML_ParseBuffer(parser_.get(), static_cast<int>(n), last) != XML_STATUS_OK) fail_parse();
    }
    if (out_.soup.polygons.empty())
      throw ParseError(path_, "empty mesh: the AMF file holds no triangles (" +
                                  mesh_syntax::count_text(static_cast<long long>(out_.soup.points.size()), "vertex", "vertices") + ")");
    return std::move(out_);
  }

 private:
  struct Freer {
    void operator()(XML_Parser p) const { XML_ParserFree(p); }
  };

  static AmfParser& self(void* data) { return *static_cast<AmfParser*>(data); }
  static void XMLCALL on_start(void* d, const XML_Char* name, const XML_Char** attributes) { self(d).start(name, attributes); }
  static void XMLCALL on_end(void* d, const XML_Char* name) { self(d).end(name); }
  static void XMLCALL on_text(void* d, const XML_Char* s, int len) { self(d).text(std::string_view(s, static_cast<std::size_t>(len))); }
  static void XMLCALL on_doctype(void* d, const XML_Char*, const XML_Char*, const XML_Char*, int) {
    self(d).stop("a DOCTYPE declaration is not expected in an AMF file");
  }

  long line() const { return static_cast<long>(XML_GetCurrentLineNumber(parser_.get())); }

  /// Records the first problem and stops the parser (no exception may cross expat's C frames).
  void stop(const std::string& what, long at = 0) {
    if (!error_.empty()) return;
    error_ = what;
    error_line_ = at ? at : line();
    XML_StopParser(parser_.get(), XML_FALSE);
  }

  [[noreturn]] void fail_parse() {
    if (!error_.empty()) throw ParseError(path_, error_, error_line_);
    const XML_Error code = XML_GetErrorCode(parser_.get());
    std::string what = std::string("malformed XML: ") + XML_ErrorString(code);
    const bool at_end = code == XML_ERROR_NO_ELEMENTS || code == XML_ERROR_UNCLOSED_TOKEN || code == XML_ERROR_PARTIAL_CHAR;
    if (at_end && !open_.empty()) what += " (the file ends inside " + tag(open_.back().c_str()) + ": truncated?)";
    throw ParseError(path_, what, line());
  }

  /// "object 0": the object's id as written (quoted unless a number), or its place in the file when it has none.
  std::string object_text() const {
    if (object_id_.empty()) return "object " + std::to_string(objects_ - 1);
    const bool number = std::all_of(object_id_.begin(), object_id_.end(), [](unsigned char c) { return std::isdigit(c); });
    return "object " + (number && object_id_.size() <= 20 ? object_id_ : quote(object_id_));
  }

  void start(const char* name, const char** attributes) {
    open_.emplace_back(name);
    if (!error_.empty()) return;  // expat may still report what it had parsed
    if (skip_depth_ > 0) {
      ++skip_depth_;
      return;
    }
    if (collecting_) return stop("unexpected " + tag(name) + " inside " + tag(open_[open_.size() - 2].c_str()));
    const Known* k = known(name);
    const El parent = elements_.empty() ? El::None : elements_.back();
    if (elements_.empty() && (!k || k->element != El::Amf)) return stop("the root element is " + tag(name) + ", not <amf>");
    if (!k) {
      if (std::strcmp(name, "constellation") == 0)
        return stop("AMF constellations (placed instances of objects) are not read: export the objects themselves");
      skip_depth_ = 1;  // metadata, color, material, normal, edge, texmap, ...: nothing a solid needs
      return;
    }
    if (k->parent != parent) {
      if (k->parent == El::None) return stop("<amf> must be the root element, not inside " + tag(open_[open_.size() - 2].c_str()));
      return stop(tag(name) + " must be inside " + tag(name_of(k->parent)) + ", not inside " + tag(open_[open_.size() - 2].c_str()));
    }
    elements_.push_back(k->element);
    switch (k->element) {
      case El::Amf:
        out_.unit = "millimeter";
        for (const char** a = attributes; a[0]; a += 2)
          if (std::strcmp(a[0], "unit") == 0) out_.unit = unit_text(a[1]);
        break;
      case El::Object:
        ++objects_;
        object_id_.clear();
        for (const char** a = attributes; a[0]; a += 2)
          if (std::strcmp(a[0], "id") == 0) object_id_ = a[1];
        vertex_ = 0;
        triangle_ = 0;
        break;
      case El::Mesh:
        base_ = out_.soup.points.size();
        vertex_ = 0;
        max_index_ = -1;
        break;
      case El::Vertex:
        have_ = {false, false, false};
        point_ = kernel::Vec3::Zero();
        vertex_line_ = line();
        break;
      case El::Triangle:
        have_ = {false, false, false};
        corners_ = {0, 0, 0};
        triangle_line_ = line();
        break;
      case El::X:
      case El::Y:
      case El::Z:
      case El::V1:
      case El::V2:
      case El::V3:
        collecting_ = true;
        value_.clear();
        break;
      default: break;
    }
  }

  void text(std::string_view s) {
    if (!collecting_ || !error_.empty()) return;
    if (value_.size() + s.size() > kMaxValueChars)
      return stop("the value of " + tag(open_.back().c_str()) + " is longer than " + std::to_string(kMaxValueChars) + " characters");
    value_ += s;
  }

  void end(const char* name) {
    open_.pop_back();
    if (!error_.empty()) return;
    if (skip_depth_ > 0) {
      --skip_depth_;
      return;
    }
    const El e = elements_.back();
    elements_.pop_back();
    collecting_ = false;
    switch (e) {
      case El::X:
      case El::Y:
      case El::Z: coordinate(static_cast<int>(e) - static_cast<int>(El::X), name); break;
      case El::V1:
      case El::V2:
      case El::V3: corner(static_cast<int>(e) - static_cast<int>(El::V1), name); break;
      case El::Vertex: {
        const std::string where = object_text() + ", vertex " + std::to_string(vertex_);
        for (int c = 0; c < 3; ++c)
          if (!have_[c]) return stop(where + " has no <" + "xyz"[c] + "> coordinate", vertex_line_);
        out_.soup.points.push_back(point_);
        ++vertex_;
        break;
      }
      case El::Triangle: {
        for (int c = 0; c < 3; ++c)
          if (!have_[c]) return stop(triangle_text() + " has no <v" + std::to_string(c + 1) + ">", triangle_line_);
        for (int c = 0; c < 3; ++c) {
          if (static_cast<long long>(corners_[c]) > max_index_) {
            max_index_ = static_cast<long long>(corners_[c]);
            max_triangle_ = triangle_;
            max_corner_ = c;
            max_line_ = triangle_line_;
          }
        }
        out_.soup.polygons.push_back({base_ + corners_[0], base_ + corners_[1], base_ + corners_[2]});
        ++triangle_;
        break;
      }
      case El::Mesh:
        // The indices are checked once the mesh's vertices are all known (the standard puts <vertices> first,
        // but nothing here depends on it).
        if (max_index_ >= static_cast<long long>(vertex_)) {
          return stop(object_text() + ", triangle " + std::to_string(max_triangle_) + ": <v" + std::to_string(max_corner_ + 1) +
                          "> " + std::to_string(max_index_) + " is out of range (the object has " +
                          mesh_syntax::count_text(static_cast<long long>(vertex_), "vertex", "vertices") + ", indices from 0)",
                      max_line_);
        }
        break;
      default: break;
    }
  }

  std::string triangle_text() const { return object_text() + ", triangle " + std::to_string(triangle_); }

  void coordinate(int c, const char* name) {
    const std::string where = object_text() + ", vertex " + std::to_string(vertex_);
    if (have_[c]) return stop(where + " has two " + tag(name) + " coordinates");
    const std::string_view v = trimmed(value_);
    double x = 0.0;
    const Number n = mesh_syntax::parse_double(v, x);
    if (v.empty()) return stop(where + ": " + tag(name) + " is empty");
    if (n == Number::NotNumber) return stop(where + ": " + tag(name) + " " + quote(v) + " is not a number");
    if (n == Number::NonFinite) return stop(where + ": non-finite coordinate " + tag(name) + " " + quote(v));
    point_[c] = x;
    have_[c] = true;
  }

  void corner(int c, const char* name) {
    if (have_[c]) return stop(triangle_text() + " has two " + tag(name) + " indices");
    const std::string_view v = trimmed(value_);
    long long i = 0;
    if (!mesh_syntax::parse_integer(v, i)) return stop(triangle_text() + ": " + tag(name) + " " + quote(v) + " is not a vertex index");
    if (i < 0) return stop(triangle_text() + ": " + tag(name) + " " + std::to_string(i) + " is negative (indices from 0)");
    corners_[c] = static_cast<std::size_t>(i);
    have_[c] = true;
  }

  const std::string& path_;
  std::unique_ptr<XML_ParserStruct, Freer> parser_;
  AmfSoup out_;
  std::vector<std::string> open_;  // every open element, for messages
  std::vector<El> elements_;       // the open elements this reader understands
  int skip_depth_ = 0;             // > 0 inside a skipped element
  bool collecting_ = false;        // inside <x> ... <v3>: its text is the value
  std::string value_;
  std::string error_;
  long error_line_ = 0;
  std::size_t objects_ = 0;
  std::string object_id_;
  std::size_t base_ = 0;    // the soup index of the mesh's vertex 0
  std::size_t vertex_ = 0;  // vertices of the current mesh so far
  std::size_t triangle_ = 0;
  std::array<bool, 3> have_{};
  kernel::Vec3 point_ = kernel::Vec3::Zero();
  std::array<std::size_t, 3> corners_{};
  long vertex_line_ = 0, triangle_line_ = 0;
  long long max_index_ = -1;
  std::size_t max_triangle_ = 0;
  int max_corner_ = 0;
  long max_line_ = 0;
};

}  // namespace

AmfSoup read_amf_soup(const std::string& path) { return AmfParser(path).read(); }

}  // namespace ffd::io::detail
