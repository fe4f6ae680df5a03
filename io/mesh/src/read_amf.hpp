// Private to ffd_io_mesh: the AMF reader (its own translation unit, the one that includes expat's header; the
// library links expat privately, so nothing public depends on it).
#pragma once

#include "ffd/solids/mesh/repair.hpp"

#include <string>

namespace ffd::io::detail {

struct AmfSoup {
  /// Every <volume>'s triangles of every <object>, concatenated (several objects are shells of one solid, as
  /// in the other formats); coordinates as written.
  solids::PolygonSoup soup;
  /// The <amf unit="..."> attribute, lower case; "millimeter" (the AMF default) when absent.
  std::string unit;
};

/// Reads an uncompressed AMF file (ISO/ASTM 52915: <amf><object><mesh><vertices><vertex><coordinates><x>..</x>
/// <y>..</y><z>..</z>, then <volume><triangle><v1>..</v1><v2>..</v2><v3>..</v3>; indices 0-based into the
/// object's vertices). Metadata, colours, materials, normals and curved-edge data are skipped. Throws
/// ParseError "PATH:LINE: what" (expat's line numbers) for malformed XML (a truncated file named as such), a
/// root that is not <amf>, a constellation (placed instances are not read), a vertex missing a coordinate or
/// with one that is not a finite number, a triangle missing an index or with one that is out of range (naming
/// the object and the triangle), or a file without triangles.
AmfSoup read_amf_soup(const std::string& path);

}  // namespace ffd::io::detail
