// Shared helpers of the libFuzzer targets: a per-process temporary file for readers that only take a path,
// and one TBB worker per process (runs are reproducible and a fuzzing job takes one core, as -jobs asks).
#pragma once

#include <tbb/global_control.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace ffd::fuzz {

/// Every parallel loop of the libraries runs on the calling thread only.
inline const tbb::global_control kSerial(tbb::global_control::max_allowed_parallelism, 1);

/// A path "<dir>/input<ext>" in a directory created once per process under $TMPDIR (or /dev/shm when it
/// exists and TMPDIR is unset), removed at exit. The extension selects the reader (".stl", ".off", ...).
inline const std::string& temp_input_path(const char* ext) {
  static const std::string path = [ext] {
    const char* base = std::getenv("TMPDIR");
    std::string dir = base && *base ? base : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
    dir += "/ffd-fuzz-XXXXXX";
    if (!mkdtemp(dir.data())) std::abort();
    static std::string dir_for_cleanup = dir;
    static std::string file_for_cleanup = dir + "/input" + ext;
    std::atexit([] {
      std::remove(file_for_cleanup.c_str());
      rmdir(dir_for_cleanup.c_str());
    });
    return file_for_cleanup;
  }();
  return path;
}

/// Replaces the temporary file's content with the fuzzer's bytes.
inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
}

}  // namespace ffd::fuzz
