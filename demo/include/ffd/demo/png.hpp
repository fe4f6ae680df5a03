// PNG pictures (libpng): 8-bit RGB, written atomically.
#pragma once

#include "ffd/demo/render.hpp"

#include <string>

namespace ffd::demo {

/// Writes `image` as an 8-bit RGB PNG. Throws kernel::InvalidArgument when the image's size and buffer disagree,
/// IoError naming the path when it cannot be written (the target is then left untouched).
void write_png(const std::string& path, const RgbImage& image);

/// Reads an 8-bit RGB (or RGBA, alpha dropped) PNG, for tests. Throws IoError / ParseError.
RgbImage read_png(const std::string& path);

}  // namespace ffd::demo
