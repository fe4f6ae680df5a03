// Telling a mesh file's format from its first bytes (sniff.hpp, docs/design.md §6). The signatures are the ones
// each format's readers rely on; only the binary STL has none (its 80-byte header is free text, "solid ..." in
// some exporters), so it is known by its size agreeing exactly with the triangle count it declares.
#include "sniff.hpp"

#include "ffd/io/core/errors.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

namespace ffd::io::detail {
namespace {

// The bytes inspected: enough for the comments exporters put before the first statement and for the start of
// an AMF's XML; a signature further in is not looked for.
constexpr std::size_t kProbeBytes = 4096;
// A binary STL is an 80-byte header, a 4-byte triangle count and 50 bytes per triangle.
constexpr long long kStlHeaderBytes = 84;
constexpr long long kStlTriangleBytes = 50;
// A zip local file header: the signature, then the name's length at offset 26 and the name at 30.
constexpr std::size_t kZipNameLengthAt = 26;
constexpr std::size_t kZipNameAt = 30;
// How much of the first bytes a message shows.
constexpr std::size_t kShownTextChars = 40;
constexpr std::size_t kShownBinaryBytes = 8;

bool is_text_byte(unsigned char c) { return c >= 0x20 ? c != 0x7f : (c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'); }

/// Text: printable ASCII, blanks and line ends, and well-formed UTF-8 sequences (a sequence cut by the end of
/// the probe counts as well formed).
bool is_text(std::string_view probe) {
  for (std::size_t i = 0; i < probe.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(probe[i]);
    if (c < 0x80) {
      if (!is_text_byte(c)) return false;
      continue;
    }
    const int follow = (c & 0xE0) == 0xC0 ? 1 : (c & 0xF0) == 0xE0 ? 2 : (c & 0xF8) == 0xF0 ? 3 : -1;
    if (follow < 0 || c == 0xC0 || c == 0xC1 || c > 0xF4) return false;
    for (int k = 1; k <= follow && i + k < probe.size(); ++k)
      if ((static_cast<unsigned char>(probe[i + k]) & 0xC0) != 0x80) return false;
    i += static_cast<std::size_t>(follow);
  }
  return true;
}

std::string lower(std::string_view s) {
  std::string t(s);
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t;
}

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

std::string_view skip_blanks(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

/// The first whitespace-separated token of the first line that holds one, '#' comments skipped (OFF and OBJ);
/// empty when the probe ends first (the token must end inside the probe, or it may be cut).
std::string_view first_statement(std::string_view probe) {
  std::size_t i = 0;
  while (i < probe.size()) {
    const std::size_t end = std::min(probe.find('\n', i), probe.size());
    std::string_view line = probe.substr(i, end - i);
    line = line.substr(0, line.find('#'));
    line = skip_blanks(line);
    if (!line.empty()) {
      std::size_t n = 0;
      while (n < line.size() && !std::isspace(static_cast<unsigned char>(line[n]))) ++n;
      if (n == line.size() && end == probe.size()) return {};  // cut by the probe
      return line.substr(0, n);
    }
    i = end + 1;
  }
  return {};
}

/// [ST][C][N][4][n]OFF: the OFF grammar reads the 3-dimensional variants and names the others it refuses.
bool is_off_keyword(std::string_view t) {
  if (t.size() < 3 || t.size() > 8 || t.substr(t.size() - 3) != "OFF") return false;
  return std::all_of(t.begin(), t.end() - 3, [](char c) { return std::strchr("STCN4n", c) != nullptr; });
}

bool is_obj_keyword(std::string_view t) {
  static constexpr std::array<std::string_view, 12> kStatements{"v", "vt", "vn", "vp", "f", "o", "g", "s", "usemtl", "mtllib", "l", "p"};
  return std::find(kStatements.begin(), kStatements.end(), t) != kStatements.end();
}

/// An <amf element in the probe, after an optional byte-order mark and XML declaration or comments.
bool is_amf_xml(std::string_view probe) {
  if (starts_with(probe, "\xEF\xBB\xBF")) probe.remove_prefix(3);
  probe = skip_blanks(probe);
  if (!starts_with(probe, "<")) return false;
  for (std::size_t at = probe.find("<amf"); at != std::string_view::npos; at = probe.find("<amf", at + 1)) {
    if (at + 4 == probe.size()) return false;
    const char next = probe[at + 4];
    if (next == '>' || next == '/' || std::isspace(static_cast<unsigned char>(next))) return true;
  }
  return false;
}

struct Sniff {
  MeshFormat format = MeshFormat::Unknown;
  bool text = false;         // the probe is text (is_text)
  bool opens_solid = false;  // opening with "solid" (after blanks), as an ASCII STL
  std::string zip_entry;     // the first member of a zip archive
  std::string other;         // a known kind that is not a mesh, for the refusal
};

Sniff sniff(std::string_view probe, long long size) {
  Sniff s;
  s.text = is_text(probe);
  const std::string_view body = skip_blanks(probe);
  s.opens_solid = lower(body.substr(0, 5)) == "solid";
  if (size >= kStlHeaderBytes && probe.size() >= static_cast<std::size_t>(kStlHeaderBytes)) {
    std::uint32_t count = 0;
    std::memcpy(&count, probe.data() + 80, 4);
    if (kStlHeaderBytes + kStlTriangleBytes * static_cast<long long>(count) == size) {
      s.format = MeshFormat::StlBinary;
      return s;
    }
  }
  if (starts_with(probe, "PK\x03\x04")) {
    if (probe.size() >= kZipNameAt) {
      const std::size_t n = static_cast<unsigned char>(probe[kZipNameLengthAt]) |
                            static_cast<std::size_t>(static_cast<unsigned char>(probe[kZipNameLengthAt + 1])) << 8;
      s.zip_entry = std::string(probe.substr(kZipNameAt, std::min(n, probe.size() - kZipNameAt)));
    }
    const std::string entry = lower(s.zip_entry);
    const bool amf = entry.size() >= 4 && entry.compare(entry.size() - 4, 4, ".amf") == 0;
    s.format = amf ? MeshFormat::AmfZip : MeshFormat::ThreeMf;
    return s;
  }
  if (starts_with(probe, "\x1f\x8b")) {
    s.other = "gzip-compressed data: decompress it first";
    return s;
  }
  if (starts_with(probe, " BDV")) {  // OPENVDB_MAGIC 0x56444220, little endian
    s.other = "an OpenVDB file: a level set is read from a .vdb";
    return s;
  }
  // The PLY header is text, its data may be binary.
  const std::size_t eol = std::min(probe.find('\n'), probe.size());
  std::string_view first_line = skip_blanks(probe.substr(0, eol));
  while (!first_line.empty() && std::isspace(static_cast<unsigned char>(first_line.back()))) first_line.remove_suffix(1);
  if (first_line == "ply" && eol < probe.size()) {
    s.format = MeshFormat::Ply;
    return s;
  }
  // The text signatures do not ask the whole probe to be text: a stray control byte further on is a damaged file
  // of that format, for its grammar to name.
  const std::string keywords = lower(body);
  if (s.opens_solid && (keywords.find("facet") != std::string::npos || keywords.find("endsolid") != std::string::npos)) {
    s.format = MeshFormat::StlAscii;
    return s;
  }
  if (is_amf_xml(probe)) {
    s.format = MeshFormat::Amf;
    return s;
  }
  const std::string_view token = first_statement(probe);
  if (is_off_keyword(token)) {
    s.format = MeshFormat::Off;
  } else if (is_obj_keyword(token)) {
    s.format = MeshFormat::Obj;
  } else if (starts_with(body, "{") || starts_with(body, "[")) {
    s.other = "JSON: an implicit solid is read from a .json";
  }
  return s;
}

/// "text 'OFF 8 12 0 ...'" or "the bytes 89 50 4e 47 0d 0a 1a 0a".
std::string describe(std::string_view probe, bool text) {
  if (text) {
    std::string shown;
    for (char c : skip_blanks(probe)) {
      if (shown.size() >= kShownTextChars) {
        shown += "...";
        break;
      }
      const unsigned char u = static_cast<unsigned char>(c);
      if (std::isspace(u)) {
        if (!shown.empty() && shown.back() != ' ') shown += ' ';
      } else {
        shown += u < 0x80 ? c : '?';
      }
    }
    while (!shown.empty() && shown.back() == ' ') shown.pop_back();
    return "text '" + shown + "'";
  }
  std::string hex = "the bytes";
  for (std::size_t i = 0; i < std::min(probe.size(), kShownBinaryBytes); ++i) {
    char b[4];
    std::snprintf(b, sizeof b, " %02x", static_cast<unsigned char>(probe[i]));
    hex += b;
  }
  return hex + (probe.size() > kShownBinaryBytes ? " ..." : "");
}

MeshFormat extension_format(const std::string& ext) {
  if (ext == ".stl") return MeshFormat::Stl;
  if (ext == ".off") return MeshFormat::Off;
  if (ext == ".obj") return MeshFormat::Obj;
  if (ext == ".ply") return MeshFormat::Ply;
  if (ext == ".3mf") return MeshFormat::ThreeMf;
  if (ext == ".amf") return MeshFormat::Amf;
  return MeshFormat::Unknown;
}

MeshFormat family(MeshFormat f) {
  if (f == MeshFormat::StlAscii || f == MeshFormat::StlBinary) return MeshFormat::Stl;
  if (f == MeshFormat::AmfZip) return MeshFormat::Amf;
  return f;
}

}  // namespace

const char* mesh_format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::Unknown: return "unknown";
    case MeshFormat::Stl: return "STL";
    case MeshFormat::StlBinary: return "binary STL";
    case MeshFormat::StlAscii: return "ASCII STL";
    case MeshFormat::Off: return "OFF";
    case MeshFormat::Obj: return "OBJ";
    case MeshFormat::Ply: return "PLY";
    case MeshFormat::ThreeMf: return "3MF";
    case MeshFormat::Amf: return "AMF";
    case MeshFormat::AmfZip: return "compressed AMF";
  }
  return "unknown";
}

MeshFormatChoice choose_mesh_format(const std::string& path, const std::string& ext, long long size) {
  std::string probe(kProbeBytes, '\0');
  {
    std::ifstream in(path, std::ios::binary);
    in.read(probe.data(), static_cast<std::streamsize>(probe.size()));
    probe.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  }
  const Sniff s = sniff(probe, size);
  const MeshFormat named = extension_format(ext);
  MeshFormatChoice c;
  if (s.format == MeshFormat::AmfZip) {
    throw ParseError(path, "compressed AMF (a zip archive holding '" + s.zip_entry +
                               "') is not read: unzip it and read the .amf inside");
  }
  if (s.format != MeshFormat::Unknown) {
    c.format = s.format;
    if (family(s.format) != named) {
      c.warning = std::string("the content is ") + mesh_format_name(s.format) + ", not the " + mesh_format_name(named) +
                  " its extension " + ext + " names: read as " + mesh_format_name(s.format);
    }
    return c;
  }
  if (!s.other.empty()) throw ParseError(path, "not a mesh file: the content is " + s.other);
  // No signature: a damaged file of the extension's format goes to that grammar, which says what is wrong where.
  // For STL, anything but text longer than a binary header: a truncated binary STL has no signature, and text
  // in place of the header and count would declare at least 0x20202020 triangles (27 GB).
  const bool stl_like = !s.text || s.opens_solid || size < kStlHeaderBytes;
  const bool damaged_own = (named == MeshFormat::Stl && stl_like) ||
                           (s.text && (named == MeshFormat::Off || named == MeshFormat::Obj || named == MeshFormat::Ply)) ||
                           (s.text && named == MeshFormat::Amf && starts_with(skip_blanks(probe), "<"));
  if (damaged_own) {
    c.format = named;
    return c;
  }
  throw ParseError(path, "the content is no mesh format read here (binary or ASCII STL, OFF, OBJ, PLY, 3MF, AMF): it begins with " +
                             describe(probe, s.text));
}

}  // namespace ffd::io::detail
