// Mesh files (docs/design.md §6): STL (ASCII and binary), OFF, OBJ, PLY and 3MF read as polygon soups through
// CGAL's IO, AMF through expat, each by the format its first bytes show whatever the extension says (a disagreement
// is a warning); then repaired into a closed, oriented, 2-manifold triangle mesh (solids::repair_polygon_soup: merge
// duplicate vertices, drop degenerate faces, orient, triangulate polygons). A file that cannot become a closed solid
// is refused with a message that names the file and says why and where. Writers for STL, OFF, OBJ, PLY (binary STL
// by default; 3MF and AMF are read only), always atomic (temporary file, then rename).
#pragma once

#include "ffd/io/core/solid_options.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ffd::io {

struct MeshReadOptions {
  /// Accept a self-intersecting mesh (reported as a warning) instead of refusing it.
  bool allow_self_intersections = false;
};

struct MeshReadReport {
  /// The format the content showed: "stl_ascii", "stl_binary", "off", "obj", "ply", "3mf" or "amf".
  std::string format;
  /// The length unit the file declares (AMF's unit attribute, "millimeter" when absent), empty when the format
  /// has none. Coordinates are never scaled: they are model units, as in the other formats (docs/design.md §6).
  std::string unit;
  /// Findings that did not stop the read, without the path (as repair.warnings): an extension that disagrees
  /// with the content, an AMF unit other than millimeter.
  std::vector<std::string> warnings;
  /// What the repair did (merged vertices, dropped faces, reoriented polygons, shells, ...).
  solids::MeshRepairReport repair;
  /// One line for people, e.g. "1232 triangles, 1 shell; merged 3696 duplicate vertices".
  std::string summary() const;
};

struct MeshReadResult {
  solids::TriangleMesh mesh;
  MeshReadReport report;
};

/// The extensions read_mesh takes, lower case with the dot: .stl .off .obj .ply .3mf .amf. The one list of them:
/// commands and load_solid ask is_mesh_input_extension. The extension only says "a mesh"; the content picks the
/// grammar. 3MF needs can_read_3mf() (the build found lib3mf; CGAL's 3MF reader).
const std::vector<std::string>& mesh_input_extensions();
/// The extensions write_mesh writes: .stl .off .obj .ply (3MF and AMF are read only).
const std::vector<std::string>& mesh_output_extensions();
bool is_mesh_input_extension(const std::string& ext);
bool is_mesh_output_extension(const std::string& ext);
/// The extensions separated by spaces, for messages: ".stl .off .obj .ply".
std::string extension_list(const std::vector<std::string>& extensions);
bool can_read_3mf();

/// Reads the file as a polygon soup without repair, by the format its first bytes show (docs/design.md §6);
/// fills `report`'s format, unit and warnings when given. Throws IoError when it cannot be opened, ParseError
/// ("PATH: ...") when it is empty, malformed, has a face index out of range or a non-finite coordinate (naming
/// the face and vertex), has an extension that is not a mesh input extension, or content that is no mesh format
/// (the message says what the first bytes look like).
solids::PolygonSoup read_mesh_soup(const std::string& path, MeshReadReport* report = nullptr);

/// Reads and repairs. Throws as read_mesh_soup, and ParseError when the result is not a closed solid
/// ("PATH: not a closed surface: 12 boundary edges; the first joins (…) and (…)").
MeshReadResult read_mesh(const std::string& path, const MeshReadOptions& options = {});

struct MeshWriteOptions {
  /// STL only: ASCII instead of binary (binary STL stores float32 coordinates).
  bool ascii = false;
};

/// Writes by extension (mesh_output_extensions: .stl .off .obj .ply) atomically; OFF/OBJ/ASCII STL with round-trip decimals, PLY binary
/// little-endian doubles. Throws ParseError for an unknown extension, IoError when the file cannot be written
/// (the target is then left untouched).
void write_mesh(const std::string& path, const solids::TriangleMesh& mesh, const MeshWriteOptions& options = {});

/// The mesh file, repaired, as a Solid (for load_solid, io/solid): throws as read_mesh.
std::unique_ptr<solids::Solid> load_mesh_solid(const std::string& path, const SolidLoadOptions& options);

/// A lattice's control net, to look at beside the part (`ffd lattice export`): .obj gets the points as vertices and
/// the edges as `l` lines; a mesh extension (.stl .off .ply) gets closed tubes instead, a square prism of half-width
/// `tube_radius` along each edge and a cube of half-width 2·tube_radius at each point (separate shells, outward).
/// Atomic. Throws ParseError for another extension, InvalidArgument for an edge index out of range or a radius that
/// is not positive.
void write_wireframe(const std::string& path, const std::vector<kernel::Vec3>& points,
                     const std::vector<std::array<int, 2>>& edges, double tube_radius);

}  // namespace ffd::io
