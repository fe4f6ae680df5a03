// Typed file errors: every message names the file and, where known, the line or element.
#pragma once

#include <stdexcept>
#include <string>

namespace ffd::io {

/// A file could not be read or written (missing, permissions, disk full).
class IoError : public std::runtime_error {
 public:
  IoError(std::string path, const std::string& what);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// A file was read but its content is malformed or not acceptable (bad JSON field, open mesh, ...).
/// `line` is 0 when unknown. what() reads "PATH:LINE: message" (or "PATH: message").
class ParseError : public IoError {
 public:
  ParseError(std::string path, const std::string& message, long line = 0);
  long line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  long line_;
  std::string message_;
};

}  // namespace ffd::io
