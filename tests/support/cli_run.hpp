// Running the `ffd` program from a test: a scratch directory per test process (CTest runs test cases as parallel
// processes), the exit code and both output streams of one run, and small file helpers.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace ffd::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

/// build/test-tmp/GROUP/PID, created on first use.
inline std::string cli_scratch(const std::string& group) {
  const std::filesystem::path d = std::filesystem::path(FFD_BINARY_DIR) / "test-tmp" / group / std::to_string(::getpid());
  std::filesystem::create_directories(d);
  return d.string();
}

inline std::string slurp_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// Runs `PROGRAM ARGS` (the built ffd by default) with stdin from /dev/null; the command line, exit code and stderr
/// are logged for a failing check.
inline CliRun run_cli(const std::string& group, const std::string& args,
                      const std::string& program = std::string(FFD_BINARY_DIR) + "/bin/ffd") {
  static int counter = 0;
  const std::string tag = std::to_string(counter++);
  const std::string o = cli_scratch(group) + "/stdout-" + tag, e = cli_scratch(group) + "/stderr-" + tag;
  const std::string cmd = program + " " + args + " > '" + o + "' 2> '" + e + "' < /dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp_file(o);
  r.err = slurp_file(e);
  std::filesystem::remove(o);
  std::filesystem::remove(e);
  UNSCOPED_INFO(program << " " << args << "\n  exit " << r.code << "\n  stderr: " << r.err);
  return r;
}

}  // namespace ffd::test
