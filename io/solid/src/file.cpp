// SOLID files by extension: meshes, level sets, implicit descriptions (docs/cli.md).
#include "ffd/io/solid/file.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/io/mesh/file.hpp"

#include <filesystem>

namespace ffd::io {

std::unique_ptr<solids::Solid> load_solid(const std::string& path, const SolidLoadOptions& options) {
  const std::string ext = file_extension(path);
  if (!std::filesystem::exists(path)) throw IoError(path, path + ": cannot read: no such file");
  if (is_mesh_input_extension(ext)) return load_mesh_solid(path, options);
  if (ext == ".vdb") return load_vdb_solid(path, options);
  if (ext == ".json") return load_implicit_solid(path, options);
  throw ParseError(path, "unknown solid file type '" + ext + "' (expected a mesh " + extension_list(mesh_input_extensions()) +
                             ", a level set .vdb or an implicit .json)");
}

}  // namespace ffd::io
