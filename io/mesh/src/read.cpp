// Reading mesh files through CGAL's polygon-soup readers (STL, OFF, OBJ, PLY), with our own checks of what the
// readers let through (face indices, non-finite coordinates) and messages that name the file, then the repair of
// solids::repair_polygon_soup. The format is the one the content shows (sniff.hpp); 3MF and AMF have readers of
// their own (read_3mf.cpp, read_amf.cpp). The CGAL translation unit of ffd_io_mesh.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/mesh/file.hpp"
#include "syntax.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "read_3mf.hpp"
#include "read_amf.hpp"
#include "sniff.hpp"

#include <Eigen/Geometry>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace ffd::io {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;

std::string plural(std::size_t n, const std::string& word) {
  if (n == 1) return "1 " + word;
  if (word.size() >= 6 && word.compare(word.size() - 6, 6, "vertex") == 0)
    return std::to_string(n) + " " + word.substr(0, word.size() - 2) + "ices";
  return std::to_string(n) + " " + word + "s";
}

// First line holding a token that reads as a non-finite number (nan, inf, infinity, with sign), 0 when none.
long find_non_finite_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream ls(line);
    std::string tok;
    while (ls >> tok) {
      std::string t = tok;
      std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
      if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.erase(0, 1);
      if (t == "nan" || t == "inf" || t == "infinity" || t.rfind("nan(", 0) == 0) return number;
    }
  }
  return 0;
}

}  // namespace

const std::vector<std::string>& mesh_input_extensions() {
  static const std::vector<std::string> kExtensions{".stl", ".off", ".obj", ".ply", ".3mf", ".amf"};
  return kExtensions;
}

const std::vector<std::string>& mesh_output_extensions() {
  static const std::vector<std::string> kExtensions{".stl", ".off", ".obj", ".ply"};
  return kExtensions;
}

bool is_mesh_input_extension(const std::string& ext) {
  const auto& e = mesh_input_extensions();
  return std::find(e.begin(), e.end(), ext) != e.end();
}

bool is_mesh_output_extension(const std::string& ext) {
  const auto& e = mesh_output_extensions();
  return std::find(e.begin(), e.end(), ext) != e.end();
}

std::string extension_list(const std::vector<std::string>& extensions) {
  std::string s;
  for (const std::string& e : extensions) s += (s.empty() ? "" : " ") + e;
  return s;
}

std::string MeshReadReport::summary() const {
  const auto& r = repair;
  std::string s = std::to_string(r.polygons_in) + " faces read (" + format + "), " + plural(r.shells, "shell");
  std::vector<std::string> did;
  if (r.merged_vertices) did.push_back("merged " + plural(r.merged_vertices, "duplicate vertex"));
  if (r.dropped_degenerate_faces) did.push_back("dropped " + plural(r.dropped_degenerate_faces, "degenerate face"));
  if (r.dropped_duplicate_faces) did.push_back("dropped " + plural(r.dropped_duplicate_faces, "duplicate face"));
  if (r.triangulated_polygons) did.push_back("triangulated " + plural(r.triangulated_polygons, "polygon"));
  if (r.reoriented_polygons) did.push_back("reoriented " + plural(r.reoriented_polygons, "face"));
  if (r.inverted_shells) did.push_back("turned " + plural(r.inverted_shells, "inside-out shell") + " outward");
  if (r.self_intersections) did.push_back("accepted " + plural(r.self_intersections, "self-intersecting pair"));
  for (std::size_t i = 0; i < did.size(); ++i) s += (i == 0 ? "; " : ", ") + did[i];
  return s;
}

solids::PolygonSoup read_mesh_soup(const std::string& path, MeshReadReport* report) {
  const std::string ext = file_extension(path);
  if (!is_mesh_input_extension(ext))
    throw ParseError(path, "not a mesh file: the extension must be one of " + extension_list(mesh_input_extensions()));
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(path, path + ": cannot open: no such file");
  if (S_ISDIR(st.st_mode)) throw IoError(path, path + ": cannot open: is a directory");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw IoError(path, path + ": cannot open: permission denied or unreadable");
  }
  if (st.st_size == 0) throw ParseError(path, "empty file");
  // The content decides the grammar; the extension only said "a mesh" (docs/design.md §6).
  const detail::MeshFormatChoice choice = detail::choose_mesh_format(path, ext, static_cast<long long>(st.st_size));
  if (report && !choice.warning.empty()) report->warnings.push_back(choice.warning);
  if (choice.format == detail::MeshFormat::ThreeMf) {  // a zip container: lib3mf does the parsing (read_3mf.cpp)
    if (report) report->format = "3mf";
    return detail::read_3mf_soup(path);
  }
  if (choice.format == detail::MeshFormat::Amf) {
    detail::AmfSoup amf = detail::read_amf_soup(path);
    if (report) {
      report->format = "amf";
      report->unit = amf.unit;
      if (amf.unit != "millimeter")
        report->warnings.push_back("AMF unit '" + amf.unit +
                                   "': coordinates are read as written, in model units, not converted to millimeters");
    }
    return std::move(amf.soup);
  }
  const detail::MeshFormat grammar = choice.format;
  const bool stl = grammar == detail::MeshFormat::Stl || grammar == detail::MeshFormat::StlAscii ||
                   grammar == detail::MeshFormat::StlBinary;
  // Our own syntax pass first: precise messages, and counts bounded by the file size before CGAL allocates.
  const bool binary_stl = detail::check_mesh_syntax(path, grammar, static_cast<long long>(st.st_size)).binary_stl;
  std::string format = grammar == detail::MeshFormat::Off ? "off" : grammar == detail::MeshFormat::Obj ? "obj" : "ply";
  if (stl) format = binary_stl ? "stl_binary" : "stl_ascii";
  if (report) report->format = format;

  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  const auto np = CGAL::parameters::verbose(false);
  if (stl) {
    std::ifstream in(path, std::ios::binary);
    ok = CGAL::IO::read_STL(in, points, polygons, np.use_binary_mode(binary_stl));
  } else if (grammar == detail::MeshFormat::Off) {
    ok = CGAL::IO::read_OFF(path, points, polygons, np);
  } else if (grammar == detail::MeshFormat::Obj) {
    ok = CGAL::IO::read_OBJ(path, points, polygons, np);
  } else {
    ok = CGAL::IO::read_PLY(path, points, polygons, np);
  }
  if (!ok || polygons.empty()) {
    if (!binary_stl) {
      if (const long line = find_non_finite_line(path)) throw ParseError(path, "non-finite coordinate", line);
    }
    // CGAL's readers also stop on a face index out of range: say which.
    for (std::size_t i = 0; i < polygons.size(); ++i)
      for (std::size_t v : polygons[i])
        if (v >= points.size())
          throw ParseError(path, "face " + std::to_string(i) + " refers to vertex " + std::to_string(v) + " but the file has " +
                                     plural(points.size(), "vertex"));
    if (ok) throw ParseError(path, "empty mesh: the file holds no faces");
    if (points.empty() && polygons.empty())
      throw ParseError(path, "no mesh could be read (empty, truncated or not a " + format + " file)");
    throw ParseError(path, "malformed " + format + " file: the reader stopped after " + plural(points.size(), "vertex") +
                               " and " + plural(polygons.size(), "face") + " (truncated or a syntax error)");
  }
  solids::PolygonSoup soup;
  soup.points.reserve(points.size());
  for (const Point& p : points) soup.points.emplace_back(p.x(), p.y(), p.z());
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    const auto& poly = polygons[i];
    if (poly.size() < 3)
      throw ParseError(path, "face " + std::to_string(i) + " has " + plural(poly.size(), "vertex") + " (at least 3 needed)");
    for (std::size_t v : poly) {
      if (v >= soup.points.size())
        throw ParseError(path, "face " + std::to_string(i) + " refers to vertex " + std::to_string(v) +
                                   " but the file has " + plural(soup.points.size(), "vertex"));
      if (!soup.points[v].allFinite())
        throw ParseError(path, "face " + std::to_string(i) + ": vertex " + std::to_string(v) +
                                   " has a non-finite coordinate " + solids::format_point(soup.points[v]));
    }
  }
  soup.polygons = std::move(polygons);
  return soup;
}

MeshReadResult read_mesh(const std::string& path, const MeshReadOptions& options) {
  MeshReadResult out;
  solids::PolygonSoup soup = read_mesh_soup(path, &out.report);
  if (soup.polygons.empty()) throw ParseError(path, "empty mesh: the file holds no faces");
  solids::MeshRepairOptions ro;
  ro.allow_self_intersections = options.allow_self_intersections;
  solids::MeshRepairResult r = solids::repair_polygon_soup(std::move(soup), ro);
  out.report.repair = r.report;
  if (!r.ok()) {
    std::string msg;
    switch (r.report.status) {
      case solids::MeshRepairStatus::Empty: msg = "empty mesh: " + r.report.problem; break;
      case solids::MeshRepairStatus::NonManifold: msg = "not a 2-manifold solid: " + r.report.problem; break;
      case solids::MeshRepairStatus::SelfIntersecting:
        msg = r.report.problem + " (a self-intersecting mesh is not a valid solid; it can be accepted explicitly)";
        break;
      default: msg = r.report.problem; break;
    }
    throw ParseError(path, msg);
  }
  out.mesh = std::move(r.mesh);
  return out;
}

std::unique_ptr<solids::Solid> load_mesh_solid(const std::string& path, const SolidLoadOptions& options) {
  MeshReadOptions ro;
  ro.allow_self_intersections = options.allow_self_intersections;
  MeshReadResult r = read_mesh(path, ro);
  if (options.warnings) {
    for (const std::string& w : r.report.warnings) options.warnings->push_back(path + ": " + w);
    for (const std::string& w : r.report.repair.warnings) options.warnings->push_back(path + ": " + w);
    const auto& rep = r.report.repair;
    if (rep.reoriented_polygons || rep.inverted_shells || rep.dropped_degenerate_faces || rep.dropped_duplicate_faces)
      options.warnings->push_back(path + ": repaired: " + r.report.summary());
  }
  const std::size_t shells = r.report.repair.shells;
  try {
    return std::make_unique<solids::MeshSolid>(std::move(r.mesh), shells);
  } catch (const kernel::InvalidArgument& e) {
    throw ParseError(path, e.what());
  }
}

}  // namespace ffd::io
