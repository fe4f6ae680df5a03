// SOLID files by extension: meshes, level sets, implicit descriptions (CLI.md).
#include "ffd/io/solid_file.hpp"

#include "ffd/io/errors.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace ffd::io {

std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_mesh_extension(const std::string& ext) {
  return ext == ".stl" || ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".3mf";
}

std::unique_ptr<solids::Solid> load_solid(const std::string& path, const SolidLoadOptions& options) {
  const std::string ext = file_extension(path);
  if (!std::filesystem::exists(path)) throw IoError(path, path + ": cannot read: no such file");
#ifdef FFD_IO_HAS_MESH
  if (is_mesh_extension(ext)) return load_mesh_solid(path, options);
#endif
#ifdef FFD_IO_HAS_VDB
  if (ext == ".vdb") return load_vdb_solid(path, options);
#endif
#ifdef FFD_IO_HAS_IMPLICIT
  if (ext == ".json") return load_implicit_solid(path, options);
#endif
  throw ParseError(path, "unknown solid file type '" + ext +
                             "' (expected a mesh .stl .off .obj .ply .3mf, a level set .vdb or an implicit .json)");
}

}  // namespace ffd::io
