// Temporary file + rename. The temporary lives in the target's directory so rename is atomic on POSIX.
#include "ffd/io/core/atomic_file.hpp"

#include "ffd/io/core/errors.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <unistd.h>

namespace ffd::io {
namespace {

std::string temporary_name(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::random_device rd;
  const auto tag = std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000);
  fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp-" + tag);
  return tmp.string();
}

void sync_file(const std::string& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void commit(const std::string& tmp, const std::string& path) {
  sync_file(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path, path + ": cannot write: " + why);
  }
}

}  // namespace

void write_path_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = temporary_name(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (!std::filesystem::exists(tmp)) throw IoError(path, path + ": cannot write: writer produced no file");
  commit(tmp, path);
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  write_path_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::out : std::ios::out);
    if (!out) throw IoError(path, path + ": cannot write: " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw IoError(path, path + ": cannot write: stream failed (disk full?)");
  });
}

}  // namespace ffd::io
