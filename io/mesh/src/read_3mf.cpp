// Reading 3MF through CGAL::IO::read_3MF (lib3mf 1.8, Debian's lib3mf-dev), the container OpenSCAD and FreeCAD
// write with full float32 precision. lib3mf reports failures on std::cerr; that stream is silenced for the
// call so the user sees one message, ours, naming the file.
#include "read_3mf.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"

#ifdef FFD_HAVE_3MF
#define CGAL_LINKED_WITH_3MF 1
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/3MF.h>
#endif

#include <cmath>
#include <iostream>
#include <sstream>
#include <vector>

namespace ffd::io {

bool can_read_3mf() {
#ifdef FFD_HAVE_3MF
  return true;
#else
  return false;
#endif
}

namespace detail {

solids::PolygonSoup read_3mf_soup(const std::string& path) {
#ifdef FFD_HAVE_3MF
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::vector<std::vector<Point>> points;
  std::vector<std::vector<std::vector<std::size_t>>> triangles;
  std::vector<std::vector<CGAL::IO::Color>> colors;
  std::vector<std::string> names;
  bool ok = false;
  {
    // One reader at a time may swap the stream buffer; reading is not on a hot path.
    std::ostringstream sink;
    std::streambuf* old = std::cerr.rdbuf(sink.rdbuf());
    try {
      ok = CGAL::IO::read_3MF(path, points, triangles, colors, names);
    } catch (...) {
      std::cerr.rdbuf(old);
      throw;
    }
    std::cerr.rdbuf(old);
  }
  if (!ok) throw ParseError(path, "not a readable 3MF file (lib3mf could not parse it)");
  solids::PolygonSoup soup;
  for (std::size_t m = 0; m < points.size() && m < triangles.size(); ++m) {
    const std::size_t base = soup.points.size();
    for (const Point& p : points[m]) soup.points.emplace_back(p.x(), p.y(), p.z());
    for (std::size_t t = 0; t < triangles[m].size(); ++t) {
      std::vector<std::size_t> poly;
      for (std::size_t v : triangles[m][t]) {
        if (v >= points[m].size())
          throw ParseError(path, "object " + std::to_string(m) + " triangle " + std::to_string(t) + " refers to vertex " +
                                     std::to_string(v) + " of " + std::to_string(points[m].size()));
        poly.push_back(base + v);
      }
      soup.polygons.push_back(std::move(poly));
    }
  }
  for (std::size_t i = 0; i < soup.points.size(); ++i)
    if (!soup.points[i].allFinite()) throw ParseError(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  if (soup.polygons.empty()) throw ParseError(path, "empty mesh: the 3MF file holds no triangles");
  return soup;
#else
  throw ParseError(path, "3MF is not supported by this build (lib3mf was not found); export STL, OFF, OBJ or PLY");
#endif
}

}  // namespace detail
}  // namespace ffd::io
