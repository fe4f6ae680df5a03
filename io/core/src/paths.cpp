#include "ffd/io/core/paths.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace ffd::io {

std::string file_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace ffd::io
