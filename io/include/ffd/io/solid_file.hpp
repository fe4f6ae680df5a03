// Loading any kind of SOLID file by its extension (CLI.md): a mesh (.stl .off .obj .ply .3mf), a level set
// (.vdb), or an implicit-solid description (.json).
#pragma once

#include "ffd/solids/solid.hpp"

#include <memory>
#include <string>

namespace ffd::io {

struct SolidLoadOptions {
  /// For .vdb: the grid to read (empty: the first float level-set grid).
  std::string grid_name;
  /// For meshes: accept self-intersecting input with a warning instead of refusing it.
  bool allow_self_intersections = false;
  /// Warnings (non-fatal findings) are appended here when non-null.
  std::vector<std::string>* warnings = nullptr;
};

/// Throws ParseError (naming the file and the problem) on a malformed or unacceptable file, IoError when it
/// cannot be read, and ParseError "unknown solid file type" for other extensions.
std::unique_ptr<solids::Solid> load_solid(const std::string& path, const SolidLoadOptions& options = {});

/// Lower-case extension with the dot (".stl"), or "" when none.
std::string file_extension(const std::string& path);
bool is_mesh_extension(const std::string& ext);

// Per-kind loaders (each defined in the library of its kind).
std::unique_ptr<solids::Solid> load_mesh_solid(const std::string& path, const SolidLoadOptions& options);
std::unique_ptr<solids::Solid> load_vdb_solid(const std::string& path, const SolidLoadOptions& options);
std::unique_ptr<solids::Solid> load_implicit_solid(const std::string& path, const SolidLoadOptions& options);

}  // namespace ffd::io
