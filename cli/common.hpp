// Shared pieces of the `ffd` program (docs/cli.md): command registration, exit codes, output helpers.
// Command files only parse arguments and call into the libraries.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include <memory>

namespace ffd::kernel {
class DeformationStack;
}  // namespace ffd::kernel
namespace ffd::io {
struct MeshReadReport;
}  // namespace ffd::io
namespace ffd::solids {
class Solid;
class VdbSolid;
struct LevelSetOptions;
struct TriangleMesh;
}  // namespace ffd::solids

namespace ffd::report {}  // the reports' writers (report/): used unqualified by every command

namespace ffd::cli {

using namespace ffd::report;

/// Exit codes of docs/cli.md.
enum ExitCode : int { kExitOk = 0, kExitInvalidInput = 1, kExitUsage = 2, kExitInvalidResult = 3 };

/// Thrown by a command to end with a given exit code and a one-line message on stderr.
class Failure : public std::runtime_error {
 public:
  Failure(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

/// A command file registers its subcommands through one static Registrar:
///   static ffd::cli::Registrar reg(20, [](CLI::App& app) { ... });
/// `order` sorts the --help listing. The callback adds subcommands and sets their callbacks.
struct Registrar {
  Registrar(int order, std::function<void(CLI::App&)> add);
};
/// All registrations, sorted by order.
std::vector<std::pair<int, std::function<void(CLI::App&)>>>& registrations();

/// Writes text to `path` atomically, or to stdout when path is empty or "-".
void write_text_output(const std::string& path, const std::string& text);

/// True when stderr is a terminal (progress bars only then).
bool stderr_is_terminal();

/// The `lattice` parent subcommand, shared by several command files (`lattice init`, `lattice fit`): the existing
/// one, or a new one when this is the first file to register a child.
CLI::App* lattice_parent(CLI::App& app);

/// Progress of a long library call on stderr, for anything that runs longer than about a second and only when
/// stderr is a terminal (empty otherwise): "\rWHAT: NN%", one update per percent. The libraries call a progress
/// hook from the calling thread only (ffd/kernel/progress.hpp); the lock keeps it safe for any other caller too.
std::function<bool(double)> terminal_progress(const std::string& what);

/// The warnings of io::read_mesh (an extension that disagrees with the content, an AMF unit, the repair's) on
/// stderr, one "ffd: warning: PATH: ..." line each, as load_solid_file prints them.
void print_mesh_warnings(const std::string& path, const io::MeshReadReport& report);

/// Any SOLID file (io::load_solid) for a command: --grid checked, warnings printed on stderr.
std::unique_ptr<solids::Solid> load_solid_file(const std::string& path, bool allow_self_intersections, const std::string& grid);

/// Exit 3 unless every stage is certified valid and the solid lies strictly inside every global stage's box
/// (solids::certify_for), with its one message.
void require_valid_for(const solids::Solid& solid, const kernel::DeformationStack& stack, const std::string& stack_path);

/// Adds `--grid NAME` (which grid of a .vdb SOLID to read) to a command.
void add_grid_option(CLI::App* cmd, std::string& grid);
/// Usage error (exit 2) when --grid was given for a solid that is not a .vdb file.
void check_grid_option(const std::string& solid_path, const std::string& grid);

/// The zero level of a level set as a closed, outward, 2-manifold mesh without self-intersections or
/// degenerate triangles (OpenVDB's volumeToMesh at `adaptivity`, then the mesh repair of the readers), or exit
/// 3 naming `what` and the problem.
solids::TriangleMesh solid_mesh_of_level_set(const solids::VdbSolid& ls, double adaptivity, const std::string& what);

/// A level set of any SOLID file (convert.cpp): a .vdb as read (its --grid), an implicit .json or a mesh converted at
/// `voxel` (0: 1/200 of the longest side of its box) with the other options of `lo`; a voxel budget exceeded is
/// invalid input (exit 1) naming --voxel and --max-voxels.
std::unique_ptr<solids::VdbSolid> level_set_of_file(const std::string& in, const std::string& grid, double voxel,
                                                    solids::LevelSetOptions lo);

/// Set by a command once its --json report is on stdout: a failure after that (check's exit 3) prints no second
/// object.
void mark_json_report_printed();
bool json_report_printed();

}  // namespace ffd::cli
