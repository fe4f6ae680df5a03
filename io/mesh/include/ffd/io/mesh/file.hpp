// Mesh files (docs/design.md §6): STL (ASCII and binary), OFF, OBJ, PLY and 3MF read as polygon soups through CGAL's IO,
// then repaired into a closed, oriented, 2-manifold triangle mesh (solids::repair_polygon_soup: merge duplicate
// vertices, drop degenerate faces, orient, triangulate polygons); a file that cannot become a closed solid is
// refused with a message that names the file and says why and where. Writers for the same formats (binary STL by
// default; 3MF is read only), always atomic (temporary file, then rename).
#pragma once

#include "ffd/io/core/solid_options.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ffd::io {

struct MeshReadOptions {
  /// Accept a self-intersecting mesh (reported as a warning) instead of refusing it.
  bool allow_self_intersections = false;
};

struct MeshReadReport {
  /// "stl_ascii", "stl_binary", "off", "obj", "ply" or "3mf".
  std::string format;
  /// What the repair did (merged vertices, dropped faces, reoriented polygons, shells, ...).
  solids::MeshRepairReport repair;
  /// One line for people, e.g. "1232 triangles, 1 shell; merged 3696 duplicate vertices".
  std::string summary() const;
};

struct MeshReadResult {
  solids::TriangleMesh mesh;
  MeshReadReport report;
};

/// Extensions read_mesh and write_mesh know (lower case, with the dot). read_mesh also reads .3mf when
/// can_read_3mf() (the build found lib3mf; CGAL's 3MF reader).
bool is_mesh_file_extension(const std::string& ext);
bool can_read_3mf();

/// Reads the file as a polygon soup without repair. Throws IoError when it cannot be opened, ParseError
/// ("PATH: ...") when it is empty, malformed, has a face index out of range or a non-finite coordinate
/// (naming the face and vertex), or has an extension that is not a mesh format.
solids::PolygonSoup read_mesh_soup(const std::string& path, std::string* format = nullptr);

/// Reads and repairs. Throws as read_mesh_soup, and ParseError when the result is not a closed solid
/// ("PATH: not a closed surface: 12 boundary edges; the first joins (…) and (…)").
MeshReadResult read_mesh(const std::string& path, const MeshReadOptions& options = {});

struct MeshWriteOptions {
  /// STL only: ASCII instead of binary (binary STL stores float32 coordinates).
  bool ascii = false;
};

/// Writes by extension (.stl .off .obj .ply) atomically; OFF/OBJ/ASCII STL with round-trip decimals, PLY binary
/// little-endian doubles. Throws ParseError for an unknown extension, IoError when the file cannot be written
/// (the target is then left untouched).
void write_mesh(const std::string& path, const solids::TriangleMesh& mesh, const MeshWriteOptions& options = {});

/// The mesh file, repaired, as a Solid (for load_solid, io/solid): throws as read_mesh.
std::unique_ptr<solids::Solid> load_mesh_solid(const std::string& path, const SolidLoadOptions& options);

}  // namespace ffd::io
