#include "common.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/solids/core/validity.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>

#include <unistd.h>

namespace ffd::cli {

std::vector<std::pair<int, std::function<void(CLI::App&)>>>& registrations() {
  static std::vector<std::pair<int, std::function<void(CLI::App&)>>> r;
  return r;
}

Registrar::Registrar(int order, std::function<void(CLI::App&)> add) {
  registrations().emplace_back(order, std::move(add));
}

CLI::App* lattice_parent(CLI::App& app) {
  // CLI11 2.1.2 has no get_subcommand_no_throw (get_subcommand(name) throws): scan the definitions.
  for (CLI::App* sub : app.get_subcommands(std::function<bool(CLI::App*)>{})) {
    if (sub->get_name() == "lattice") return sub;
  }
  CLI::App* lattice = app.add_subcommand("lattice", "Create deformation stacks (lattice init, lattice fit)");
  lattice->require_subcommand(1);
  return lattice;
}

std::function<bool(double)> terminal_progress(const std::string& what) {
  if (!stderr_is_terminal()) return {};
  struct State {
    std::mutex mutex;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    int last = -1;
  };
  auto state = std::make_shared<State>();
  return [what, state](double f) {
    const int pct = static_cast<int>(100.0 * f);
    const std::lock_guard<std::mutex> lock(state->mutex);
    // Quiet for the first second: a quick call prints nothing; a long one shows where it is.
    if (state->last < 0 && std::chrono::steady_clock::now() - state->start < std::chrono::seconds(1)) return true;
    if (pct != state->last) {
      state->last = pct;
      std::fprintf(stderr, "\r%s: %3d%%%s", what.c_str(), pct, pct >= 100 ? "\n" : "");
      std::fflush(stderr);
    }
    return true;
  };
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

namespace {
bool g_report_printed = false;  // the program's one thread of command code sets and reads it
}  // namespace

void mark_json_report_printed() { g_report_printed = true; }
bool json_report_printed() { return g_report_printed; }

void print_mesh_warnings(const std::string& path, const io::MeshReadReport& report) {
  for (const std::string& w : report.warnings) std::cerr << "ffd: warning: " << path << ": " << w << "\n";
  for (const std::string& w : report.repair.warnings) std::cerr << "ffd: warning: " << path << ": " << w << "\n";
}

std::unique_ptr<solids::Solid> load_solid_file(const std::string& path, bool allow_self_intersections, const std::string& grid) {
  check_grid_option(path, grid);
  io::SolidLoadOptions o;
  o.allow_self_intersections = allow_self_intersections;
  o.grid_name = grid;
  std::vector<std::string> warnings;
  o.warnings = &warnings;
  auto solid = io::load_solid(path, o);
  for (const std::string& w : warnings) std::cerr << "ffd: warning: " << w << "\n";
  return solid;
}

void require_valid_for(const solids::Solid& solid, const kernel::DeformationStack& stack, const std::string& stack_path) {
  const solids::SolidValidity validity = solids::certify_for(stack, &solid);
  if (!validity.valid()) throw Failure(kExitInvalidResult, stack_path + ": " + validity.message(stack));
}

}  // namespace ffd::cli
