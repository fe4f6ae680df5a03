// `ffd warp IN OUT --stack STACK` (docs/cli.md): mesh -> mesh by adaptive refinement to a chordal tolerance
// (docs/warp-refinement.md), level set -> level set by inverse resampling, level set -> mesh through its extracted
// surface. Exit codes: 0 success, 1 invalid input (or a budget reached), 2 usage, 3 the result would be invalid
// (the stack is not certified valid, the solid crosses a global stage's box, the warped mesh would
// self-intersect) — nothing is written then.
#include "common.hpp"
#include "ffd/report/json.hpp"
#include "ffd/report/warp.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/text/points.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"
#include "ffd/solids/core/solid.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace ffd::cli {
namespace {

using kernel::Vec3;

/// The mesh warp's rounds on stderr, only when it is a terminal: round, triangles and what the last solid
/// check left (one line each, so a long refinement shows where it is).
std::function<bool(const solids::WarpRoundInfo&)> terminal_rounds() {
  if (!stderr_is_terminal()) return {};
  auto checked_once = std::make_shared<bool>(false);  // no pairs to tell of before the first solid check
  return [checked_once](const solids::WarpRoundInfo& r) {
    *checked_once = *checked_once || r.checked;
    if (r.checked)
      std::fprintf(stderr, "\rffd warp: round %d, %zu triangles, checked: %zu intersecting pairs left\n", r.round,
                   r.triangles, r.pairs_left);
    else if (*checked_once)
      std::fprintf(stderr, "\rffd warp: round %d, %zu triangles, %zu edges split, %zu pairs left\n", r.round, r.triangles,
                   r.split_edges, r.pairs_left);
    else
      std::fprintf(stderr, "\rffd warp: round %d, %zu triangles, %zu edges split (not checked yet)\n", r.round,
                   r.triangles, r.split_edges);
    std::fflush(stderr);
    return true;
  };
}
// ---------------------------------------------------------------------------------------------------------
// warp

/// Default --max-seconds of a mesh warp: the fixtures take well under a second; a refinement that is still going
/// after a minute is better refused, with the option named, than left running.
constexpr double kDefaultWarpSeconds = 60.0;

struct WarpArgs {
  std::string in;
  std::string out;
  std::string stack;
  double tolerance = 0.0;
  bool tolerance_given = false;
  bool json = false;
  bool ascii = false;
  std::string grid;
  std::size_t max_voxels = solids::VdbWarpOptions().max_voxels;
  std::size_t max_triangles = solids::WarpOptions().max_triangles;
  double max_seconds = kDefaultWarpSeconds;
  double adaptivity = 0.0;
  bool adaptivity_given = false;
};

// Level sets: `ffd warp IN.vdb OUT.vdb --stack STACK [--json]` — inverse resampling (docs/design.md §4). The stack
// must be certified valid for the solid (exit 3 otherwise, nothing written).
void warp_level_set_file(const WarpArgs& a) {
  if (a.tolerance_given) std::cerr << "ffd: warning: --tolerance does not apply to level sets (the source's voxel size is kept)\n";
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  const std::unique_ptr<solids::VdbSolid> source = io::read_vdb(a.in, a.grid);
  require_valid_for(*source, stack, a.stack);
  solids::VdbWarpOptions o;
  o.progress = terminal_progress("ffd warp");
  o.assume_valid = true;  // require_valid_for above
  if (a.max_voxels == 0) throw Failure(kExitUsage, "--max-voxels must be a positive integer");
  o.max_voxels = a.max_voxels;
  solids::VdbWarpResult r;
  try {
    r = solids::warp_level_set(*source, stack, o);
  } catch (const solids::ResourceLimit& e) {
    throw Failure(kExitInvalidInput, a.in + ": " + e.what() + "; raise --max-voxels (now " + std::to_string(a.max_voxels) + ")");
  }
  io::write_vdb(a.out, *r.solid);
  if (!a.json) return;
  solids::MassOptions mo;
  mo.assume_valid = true;  // require_valid_for above
  // The true deformed volume from the source (∫ det J over the source solid) and the written grid's own volume.
  const solids::MassProperties exact = source->mass_properties(stack, mo);
  const solids::MassProperties written = r.solid->mass_properties(kernel::DeformationStack{}, mo);
  std::cout << level_set_warp_json({a.in, a.out, a.stack, stack.units()}, r, source->voxel_size(), exact, written).dump(2) << "\n";
}

// Meshes (and level sets to meshes): adaptive refinement to the chordal tolerance, checked by CGAL (docs/warp-refinement.md).
void warp_to_mesh(const WarpArgs& a, const std::string& in_ext, const std::string& out_ext) {
  if (a.tolerance_given && !(std::isfinite(a.tolerance) && a.tolerance > 0.0))
    throw Failure(kExitUsage, "--tolerance must be a positive number (model units)");
  if (a.ascii && out_ext != ".stl") throw Failure(kExitUsage, "--ascii applies to .stl output only");
  if (a.max_triangles == 0) throw Failure(kExitUsage, "--max-triangles must be a positive integer");
  if (!(a.max_seconds > 0.0)) throw Failure(kExitUsage, "--max-seconds must be a positive number");
  if (!(a.adaptivity >= 0.0 && a.adaptivity <= 1.0)) throw Failure(kExitUsage, "--adaptivity must be between 0 and 1");
  if (a.adaptivity_given && in_ext != ".vdb") throw Failure(kExitUsage, "--adaptivity applies to a level set (.vdb) IN only");
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  std::unique_ptr<solids::MeshSolid> solid;
  if (in_ext == ".vdb") {
    // Level set in, mesh out: the source's zero level as a mesh, then the mesh warp (the map is applied to the
    // exact surface of the extraction, refined to the tolerance, rather than resampled on voxels).
    const std::unique_ptr<solids::VdbSolid> ls = io::read_vdb(a.in, a.grid);
    solid = std::make_unique<solids::MeshSolid>(solid_mesh_of_level_set(*ls, a.adaptivity, a.in));
  } else {
    io::MeshReadResult read = io::read_mesh(a.in);
    print_mesh_warnings(a.in, read.report);
    try {
      solid = std::make_unique<solids::MeshSolid>(std::move(read.mesh), read.report.repair.shells);
    } catch (const kernel::InvalidArgument& e) {
      throw io::ParseError(a.in, e.what());
    }
  }
  solids::WarpOptions o;
  o.max_triangles = a.max_triangles;
  o.max_seconds = a.max_seconds;
  o.tolerance = a.tolerance;
  o.float32_vertices = out_ext == ".stl" && !a.ascii;  // binary STL stores float32: check what is written
  o.progress = terminal_progress("ffd warp");
  o.on_round = terminal_rounds();
  const solids::WarpResult r = solids::warp_mesh(*solid, stack, o);
  const solids::WarpReport& rep = r.report;
  if (rep.status == solids::WarpStatus::TooManyTriangles)
    throw Failure(kExitInvalidInput, a.in + ": " + rep.message + "; raise --max-triangles (now " +
                                         std::to_string(a.max_triangles) + ") or --tolerance; nothing written");
  if (rep.status == solids::WarpStatus::TimeLimit)
    throw Failure(kExitInvalidInput, a.in + ": " + rep.message + "; raise --max-seconds (now " + format_double(a.max_seconds) +
                                         ") or --tolerance; nothing written");
  if (!rep.ok()) throw Failure(kExitInvalidResult, a.stack + ": " + rep.message + "; nothing written");
  io::MeshWriteOptions wo;
  wo.ascii = a.ascii;
  io::write_mesh(a.out, r.mesh, wo);
  if (a.json) {
    std::cout << mesh_warp_json({a.in, a.out, a.stack, stack.units()}, rep).dump(2) << "\n";
  } else {
    std::ostringstream s;
    s << a.out << ": " << rep.triangles_out << " triangles (from " << rep.triangles_in << "), closed, 2-manifold, outward, "
      << rep.self_intersections << " self-intersections\n";
    s << "  chordal tolerance " << format_double(rep.tolerance) << ", largest measured deviation "
      << format_double(rep.max_chordal_error) << "\n";
    s << "  volume: exact " << format_double(rep.volume_exact) << ", mesh " << format_double(rep.volume_mesh) << "\n";
    std::cout << s.str();
  }
  std::cout.flush();
}

void run_warp(const WarpArgs& a) {
  check_grid_option(a.in, a.grid);
  const std::string in_ext = io::file_extension(a.in), out_ext = io::file_extension(a.out);
  const bool in_mesh = io::is_mesh_input_extension(in_ext);
  if (in_ext == ".vdb" && out_ext == ".vdb") {
    if (a.adaptivity_given) throw Failure(kExitUsage, "--adaptivity applies to a level set warped to a mesh (OUT a mesh file)");
    warp_level_set_file(a);
    return;
  }
  if (!in_mesh && in_ext != ".vdb")
    throw Failure(kExitUsage, a.in + ": warp needs a mesh (" + io::extension_list(io::mesh_input_extensions()) +
                                  ") or a level set (.vdb)");
  if (!io::is_mesh_output_extension(out_ext))
    throw Failure(kExitUsage, a.out + ": OUT must be a mesh file (" + io::extension_list(io::mesh_output_extensions()) +
                                  "), or a .vdb when IN is a level set");
  warp_to_mesh(a, in_ext, out_ext);
}

void add_commands(CLI::App& app) {
  {
    auto args = std::make_shared<WarpArgs>();
    CLI::App* cmd = app.add_subcommand("warp", "Deformed solid written to OUT (mesh -> mesh, .vdb -> .vdb or mesh)");
    cmd->add_option("IN", args->in, "Input solid (" + io::extension_list(io::mesh_input_extensions()) + ", or .vdb)")->required();
    cmd->add_option("OUT", args->out, "Output file (a mesh, or a .vdb for a .vdb IN; written atomically)")->required();
    cmd->add_option("--stack", args->stack, "Deformation stack (JSON)")->required();
    CLI::Option* tol = cmd->add_option("--tolerance", args->tolerance,
                                       "Chordal tolerance in model units (default 1e-3 of the deformed bounding-box "
                                       "diagonal)");
    cmd->add_flag("--json", args->json, "Print the report as one JSON object");
    cmd->add_flag("--ascii", args->ascii, "Write ASCII STL instead of binary (STL output only)");
    cmd->add_option("--max-voxels", args->max_voxels,
                    "Level sets: refuse a warp that would evaluate more target voxels than this (default " +
                        std::to_string(solids::VdbWarpOptions().max_voxels) + ")");
    cmd->add_option("--max-triangles", args->max_triangles,
                    "Meshes: refuse a warp whose refinement would need more triangles than this (default " +
                        std::to_string(solids::WarpOptions().max_triangles) + ")");
    cmd->add_option("--max-seconds", args->max_seconds,
                    "Meshes: refuse a warp still refining after this many seconds (default " +
                        format_double(kDefaultWarpSeconds) + ")");
    CLI::Option* adapt = cmd->add_option("--adaptivity", args->adaptivity,
                                         "Level set -> mesh: volumeToMesh adaptivity of the extraction, 0 to 1 "
                                         "(default 0)");
    add_grid_option(cmd, args->grid);
    cmd->callback([args, tol, adapt] {
      args->tolerance_given = tol->count() > 0;
      args->adaptivity_given = adapt->count() > 0;
      run_warp(*args);
    });
  }
}

const Registrar kRegistrar(25, add_commands);

}  // namespace
}  // namespace ffd::cli
