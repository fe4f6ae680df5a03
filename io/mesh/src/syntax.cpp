// The syntax pass of syntax.hpp: the entry point, choosing the grammar by extension (one file per grammar in
// syntax/, the shared line reader in syntax/line_reader.hpp).
#include "syntax.hpp"

#include "syntax/line_reader.hpp"

namespace ffd::io::detail {

MeshSyntax check_mesh_syntax(const std::string& path, const std::string& ext, long long size) {
  if (ext == ".stl") return mesh_syntax::check_stl(path, size);
  if (ext == ".off") mesh_syntax::check_off(path, size);
  if (ext == ".obj") mesh_syntax::check_obj(path);
  if (ext == ".ply") mesh_syntax::check_ply(path, size);
  return {};
}

}  // namespace ffd::io::detail
