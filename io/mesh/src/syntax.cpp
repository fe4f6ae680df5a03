// The syntax pass of syntax.hpp: the entry point, the grammar of the format the content showed (sniff.hpp) (one file per grammar in
// syntax/, the shared line reader in syntax/line_reader.hpp).
#include "syntax.hpp"

#include "syntax/line_reader.hpp"

namespace ffd::io::detail {

MeshSyntax check_mesh_syntax(const std::string& path, MeshFormat format, long long size) {
  switch (format) {
    // The STL grammar tells ASCII from binary the way the sniffer does, and decides a damaged STL alone.
    case MeshFormat::Stl:
    case MeshFormat::StlAscii:
    case MeshFormat::StlBinary: return mesh_syntax::check_stl(path, size);
    case MeshFormat::Off: mesh_syntax::check_off(path, size); break;
    case MeshFormat::Obj: mesh_syntax::check_obj(path); break;
    case MeshFormat::Ply: mesh_syntax::check_ply(path, size); break;
    default: break;
  }
  return {};
}

}  // namespace ffd::io::detail
