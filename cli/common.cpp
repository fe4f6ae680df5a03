#include "common.hpp"

#include "ffd/io/atomic_file.hpp"
#include "ffd/io/solid_file.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <unistd.h>

namespace ffd::cli {

std::vector<std::pair<int, std::function<void(CLI::App&)>>>& registrations() {
  static std::vector<std::pair<int, std::function<void(CLI::App&)>>> r;
  return r;
}

Registrar::Registrar(int order, std::function<void(CLI::App&)> add) {
  registrations().emplace_back(order, std::move(add));
}

void write_text_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    std::cout.flush();
    return;
  }
  io::write_file_atomically(path, [&](std::ostream& out) { out << text; }, false);
}

void add_grid_option(CLI::App* cmd, std::string& grid) {
  cmd->add_option("--grid", grid, "For a .vdb solid: the grid to read (default: the first float level set)");
}

void check_grid_option(const std::string& solid_path, const std::string& grid) {
  if (grid.empty()) return;
  if (io::file_extension(solid_path) != ".vdb") throw Failure(kExitUsage, "--grid applies to level sets (.vdb) only, not " + solid_path);
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

std::string format_double(double v) {
  char buf[64];
  // Shortest of %.15g/%.16g/%.17g that round-trips.
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace ffd::cli
