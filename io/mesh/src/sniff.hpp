// Private to ffd_io_mesh: which mesh format a file holds, told from its first bytes and its size rather than its
// extension (docs/design.md §6, "Mesh files are known by their content"), and the grammar chosen when the content
// shows none. Needs no CGAL.
#pragma once

#include <string>

namespace ffd::io::detail {

enum class MeshFormat {
  Unknown,
  Stl,  ///< STL, ASCII or binary as the STL grammar decides (a damaged STL the content alone does not show)
  StlBinary,
  StlAscii,
  Off,
  Obj,
  Ply,
  ThreeMf,
  Amf,
  AmfZip,  ///< a zip archive holding an .amf (compressed AMF)
};

/// For messages: "binary STL", "ASCII STL", "STL", "OFF", "OBJ", "PLY", "3MF", "AMF", "compressed AMF".
const char* mesh_format_name(MeshFormat f);

struct MeshFormatChoice {
  MeshFormat format = MeshFormat::Unknown;
  /// Set when the content and the extension disagree: names the extension and the format read (no path).
  std::string warning;
};

/// The format to read `path` as (`ext` its lower-case extension, one of mesh_input_extensions(); `size` its
/// size in bytes, > 0). The content decides: binary STL (84 + 50 x its declared count bytes exactly), ASCII STL
/// (opening with 'solid' and holding 'facet' or 'endsolid'), OFF (first token [ST][C][N]OFF after '#'
/// comments), PLY (first line 'ply'), OBJ (first statement an OBJ one: v, f, o, g, ...), 3MF (a zip), AMF (XML
/// with an <amf> element). When the content shows none of them but may be a damaged file of the extension's
/// format (text for OFF, OBJ, PLY and AMF; for STL anything but text that does not open with 'solid' and is longer
/// than a binary header), that grammar is chosen, so that its message says what is wrong and where. Otherwise
/// throws ParseError naming the file and what its first bytes look like; also for a compressed AMF, an OpenVDB
/// file or gzip data (saying so).
MeshFormatChoice choose_mesh_format(const std::string& path, const std::string& ext, long long size);

}  // namespace ffd::io::detail
