// File names: the one extension rule every reader and writer uses.
#pragma once

#include <string>

namespace ffd::io {

/// Lower-case extension with the dot (".stl"), or "" when none. std::filesystem's rule: a dot-file such as
/// "dir/.stl" has no extension.
std::string file_extension(const std::string& path);

}  // namespace ffd::io
