// Loading any kind of SOLID file by its extension (docs/cli.md): a mesh (.stl .off .obj .ply .3mf .amf, whose format
// its content decides, io/mesh), a level set (.vdb), or an implicit-solid description (.json). Each kind's own loader
// is declared in its library's header.
#pragma once

#include "ffd/io/core/solid_options.hpp"
#include "ffd/solids/core/solid.hpp"

#include <memory>
#include <string>

namespace ffd::io {

/// Throws ParseError (naming the file and the problem) on a malformed or unacceptable file, IoError when it
/// cannot be read, and ParseError "unknown solid file type" for other extensions.
std::unique_ptr<solids::Solid> load_solid(const std::string& path, const SolidLoadOptions& options = {});

}  // namespace ffd::io
