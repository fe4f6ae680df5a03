#include "ffd/io/core/errors.hpp"

namespace ffd::io {

IoError::IoError(std::string path, const std::string& what) : std::runtime_error(what), path_(std::move(path)) {}

static std::string located(const std::string& path, long line, const std::string& message) {
  return line > 0 ? path + ":" + std::to_string(line) + ": " + message : path + ": " + message;
}

ParseError::ParseError(std::string path, const std::string& message, long line)
    : IoError(path, located(path, line, message)), line_(line), message_(message) {}

}  // namespace ffd::io
