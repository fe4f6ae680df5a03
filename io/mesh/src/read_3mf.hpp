// Private to ffd_io_mesh: the 3MF reader (its own translation unit, because it needs lib3mf's headers and
// CGAL_LINKED_WITH_3MF; the build defines FFD_HAVE_3MF when lib3mf is found).
#pragma once

#include "ffd/solids/mesh/repair.hpp"

#include <string>

namespace ffd::io::detail {

/// Every mesh object of a 3MF file as one polygon soup (several objects are shells of one solid, as in the
/// other formats). Throws ParseError naming the file when lib3mf cannot parse it or it holds no triangles,
/// or when the build has no 3MF support.
solids::PolygonSoup read_3mf_soup(const std::string& path);

}  // namespace ffd::io::detail
