// `ffd convert IN OUT` (docs/cli.md): between meshes, level sets and implicit solids. Exit codes: 0 success,
// 1 invalid input (also a --voxel so small the level set would exceed --max-voxels), 2 usage, 3 the result would
// not be a closed solid — nothing is written then.
#include "common.hpp"
#include "ffd/report/certificate.hpp"
#include "ffd/report/json.hpp"
#include "ffd/report/mass.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/demo/png.hpp"
#include "ffd/io/core/paths.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/solids/implicit/solid.hpp"
#include "ffd/demo/handset.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"
#include "ffd/demo/render.hpp"
#include "ffd/solids/core/triangle_mesh.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <iomanip>
#include <sstream>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>


namespace ffd::cli {

using kernel::Box3;
using kernel::Vec3;

// OpenVDB places each cell's point inside the cell; where the part's faces lie on voxel planes (a bracket
// 40 x 20 x 4 at voxel 0.25) the zero crossings fall on voxel corners and two cells' points coincide in float:
// the quads between them are then degenerate triangles (CGAL reports each as a pair (f, f), "triangles N and
// N"), and the extraction was refused. The polygons go through the readers' repair instead: coincident points
// merged, collapsed polygons dropped, zero-area triangles removed by edge collapses and flips, then the closed,
// manifold and self-intersection checks (docs/warp-refinement.md).
solids::TriangleMesh solid_mesh_of_level_set(const solids::VdbSolid& ls, double adaptivity, const std::string& what) {
  const solids::MeshRepairResult r = solids::repair_triangle_soup(solids::level_set_to_mesh(ls, adaptivity));
  if (!r.ok())
    throw Failure(kExitInvalidResult, what + ": the extracted surface is not a valid solid (" + r.report.problem + "); nothing written");
  return r.mesh;
}

namespace {

/// ResourceLimit: the solid cannot be converted at that voxel size within the voxel budget. Invalid input (exit
/// 1) naming the input file, the budget and the flag that raises it.
template <class Fn>
auto with_voxel_guard(const std::string& in, std::size_t max_voxels, Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const solids::ResourceLimit& e) {
    std::string what = e.what();
    const std::string advice = "; choose a larger voxel";
    if (what.size() > advice.size() && what.compare(what.size() - advice.size(), advice.size(), advice) == 0)
      what.resize(what.size() - advice.size());
    throw Failure(kExitInvalidInput, in + ": " + what + "; choose a larger --voxel or raise --max-voxels (now " +
                                         std::to_string(max_voxels) + ")");
  }
}

double default_voxel(const Box3& b) {
  constexpr double kCellsAcross = 200.0;  // a default resolution: 200 voxels along the longest side
  return (b.hi - b.lo).maxCoeff() / kCellsAcross;
}


}  // namespace

std::unique_ptr<solids::VdbSolid> level_set_of_file(const std::string& in, const std::string& grid, double voxel,
                                                    solids::LevelSetOptions lo) {
  const std::string ie = io::file_extension(in);
  if (ie == ".vdb") return io::read_vdb(in, grid);
  if (ie == ".json") {
    const solids::ImplicitFunction f(io::read_implicit(in));
    lo.voxel_size = voxel > 0 ? voxel : default_voxel(f.bounds());
    return with_voxel_guard(in, lo.max_voxels, [&] { return solids::implicit_to_level_set(f, lo); });
  }
  io::MeshReadResult m = io::read_mesh(in);
  print_mesh_warnings(in, m.report);
  Box3 b;
  for (const Vec3& v : m.mesh.vertices) b.extend(v);
  lo.voxel_size = voxel > 0 ? voxel : default_voxel(b);
  return with_voxel_guard(in, lo.max_voxels, [&] { return solids::mesh_to_level_set(m.mesh, lo); });
}

namespace {

// ---------------------------------------------------------------------------------------------------------
// convert

struct ConvertArgs {
  std::string in, out, grid;
  double voxel = 0.0;
  double adaptivity = 0.0;
  double half_width = 3.0;
  std::size_t max_voxels = solids::LevelSetOptions().max_voxels;
  bool json = false;
};

void run_convert(const ConvertArgs& a) {
  const std::string ie = io::file_extension(a.in), oe = io::file_extension(a.out);
  const bool in_mesh = io::is_mesh_input_extension(ie), out_mesh = io::is_mesh_output_extension(oe);
  if (a.voxel != 0.0 && !(a.voxel > 0.0 && std::isfinite(a.voxel))) throw Failure(kExitUsage, "--voxel must be a positive number (model units)");
  if (!(a.half_width >= 2.0 && a.half_width <= 64.0)) throw Failure(kExitUsage, "--half-width must be between 2 and 64 voxels");
  if (!(a.adaptivity >= 0.0 && a.adaptivity <= 1.0)) throw Failure(kExitUsage, "--adaptivity must be between 0 and 1");
  if (!(in_mesh || ie == ".vdb" || ie == ".json"))
    throw Failure(kExitUsage, a.in + ": IN must be a mesh (" + io::extension_list(io::mesh_input_extensions()) +
                                  "), a .vdb level set or an implicit .json");
  if (!(out_mesh || oe == ".vdb"))
    throw Failure(kExitUsage, a.out + ": OUT must be a mesh (" + io::extension_list(io::mesh_output_extensions()) +
                                   ") or a .vdb level set");
  if ((in_mesh && out_mesh) || (ie == ".vdb" && oe == ".vdb"))
    throw Failure(kExitUsage, "convert changes the representation: mesh <-> level set, or implicit -> either");
  check_grid_option(a.in, a.grid);
  const auto t0 = std::chrono::steady_clock::now();
  solids::LevelSetOptions lo;
  lo.half_width_voxels = a.half_width;
  if (a.max_voxels == 0) throw Failure(kExitUsage, "--max-voxels must be a positive integer");
  lo.max_voxels = a.max_voxels;
  lo.progress = terminal_progress("ffd convert");

  const std::unique_ptr<solids::VdbSolid> ls = level_set_of_file(a.in, a.grid, a.voxel, lo);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (oe == ".vdb") {
    io::write_vdb(a.out, *ls);
    const solids::MassProperties mp = ls->mass_properties(kernel::DeformationStack(), solids::MassOptions());
    if (a.json) {
      Json j = report_head("convert", a.in, "", "mm");
      j["output"] = a.out;
      j["kind"] = "level_set";
      j["volume"] = number_json(mp.volume);
      j["error_estimate"] = number_json(mp.error_estimate);
      j["voxel_size"] = ls->voxel_size();
      j["half_width_voxels"] = ls->half_width_voxels();
      j["active_voxels"] = ls->active_voxels();
      j["seconds"] = secs;
      std::cout << j.dump(2) << "\n";
      return;
    }
    // The half width is a float ratio (background / voxel size): 6 digits, not 3.0000001192092896.
    std::ostringstream line;
    line << a.out << ": level set, voxel " << format_double(ls->voxel_size()) << ", half width "
         << std::setprecision(6) << ls->half_width_voxels() << " voxels, " << ls->active_voxels()
         << " active voxels, volume " << format_double(mp.volume) << " (+-" << std::setprecision(3)
         << mp.error_estimate * 100 << "%), " << secs << " s\n";
    std::cout << line.str();
    return;
  }
  const solids::TriangleMesh mesh = solid_mesh_of_level_set(*ls, a.adaptivity, a.in);
  io::write_mesh(a.out, mesh);
  // The volume change against the level set's own volume (its voxel quadrature): what the extraction (and the
  // adaptivity's coarser polygons) cost.
  const double v_mesh = solids::signed_volume(mesh);
  const solids::MassProperties ls_mass = ls->mass_properties(kernel::DeformationStack(), solids::MassOptions());
  const double v_ls = ls_mass.volume;
  if (a.json) {
    Json j = report_head("convert", a.in, "", "mm");
    j["output"] = a.out;
    j["kind"] = "mesh";
    // The mesh's own volume is exact for its triangles; the level set's is a voxel quadrature with its estimate.
    j["volume"] = number_json(v_mesh);
    j["error_estimate"] = 0.0;
    j["volume_level_set"] = number_json(v_ls);
    j["volume_level_set_error_estimate"] = number_json(ls_mass.error_estimate);
    j["triangles"] = mesh.triangles.size();
    j["adaptivity"] = a.adaptivity;
    j["voxel_size"] = ls->voxel_size();
    j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::ostringstream line;
  line << a.out << ": " << mesh.triangles.size() << " triangles (adaptivity " << a.adaptivity
       << "), closed, manifold, outward; volume " << format_double(v_mesh) << " (level set " << format_double(v_ls)
       << ", change " << std::showpos << std::setprecision(3) << 100.0 * (v_mesh - v_ls) / v_ls << "%)\n";
  std::cout << line.str();
}

const Registrar kRegistrar(60, [](CLI::App& app) {
  {
    auto args = std::make_shared<ConvertArgs>();
    CLI::App* cmd = app.add_subcommand("convert", "Mesh <-> level set, implicit -> level set or mesh");
    cmd->add_option("IN", args->in, "Input: mesh (" + io::extension_list(io::mesh_input_extensions()) +
                                        "), level set (.vdb) or implicit (.json)")->required();
    cmd->add_option("OUT", args->out, "Output: level set (.vdb) or mesh")->required();
    cmd->add_option("--voxel", args->voxel, "Voxel size, model units (default: 1/200 of the longest side)");
    cmd->add_option("--half-width", args->half_width, "Narrow-band half width, voxels (default 3)");
    cmd->add_option("--adaptivity", args->adaptivity,
                    "Level set -> mesh: OpenVDB's volumeToMesh adaptivity, 0 (every voxel, default) to 1 (fewest "
                    "triangles where the surface is flat)");
    add_grid_option(cmd, args->grid);
    cmd->add_option("--max-voxels", args->max_voxels,
                    "Refuse a level set of more narrow-band voxels than this (default " +
                        std::to_string(solids::LevelSetOptions().max_voxels) + ")");
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary line");
    cmd->callback([args] { run_convert(*args); });
  }
});

}  // namespace
}  // namespace ffd::cli
