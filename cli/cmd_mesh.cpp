// The solid commands of `ffd` (CLI.md): `lattice fit`, `mass`, `classify`, and `warp` for meshes.
//
// They parse arguments, call the io and solids libraries and print; nothing else. `mass` and `classify` work
// for any SOLID (mesh, level set, implicit) through the Solid interface; `warp` handles meshes here and hands
// `.vdb` inputs to warp_level_set_file() below. Exit codes: 0 success, 1 invalid input, 2 usage, 3 the result
// would be invalid (the stack is not certified valid, or the solid crosses a global stage's box, or the warped
// mesh would self-intersect) — nothing is written then.
#include "common.hpp"

#include "ffd/io/errors.hpp"
#include "ffd/io/mesh_file.hpp"
#include "ffd/io/points_file.hpp"
#include "ffd/io/solid_file.hpp"
#include "ffd/io/stack_json.hpp"
#include "ffd/io/vdb_file.hpp"
#include "ffd/kernel/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/mesh_solid.hpp"
#include "ffd/solids/mesh_warp.hpp"
#include "ffd/solids/solid.hpp"
#include "ffd/solids/vdb.hpp"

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

/// The `lattice` parent subcommand (created by whichever command file registers first; CLI11 2.1.2 has no
/// get_subcommand_no_throw, so scan the definitions).
CLI::App* lattice_parent(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands(std::function<bool(CLI::App*)>{})) {
    if (sub->get_name() == "lattice") return sub;
  }
  CLI::App* lattice = app.add_subcommand("lattice", "Create deformation stacks (lattice init, lattice fit)");
  lattice->require_subcommand(1);
  return lattice;
}

/// Progress on stderr, only when it is a terminal (README, "Using ffd"); one update per percent. The libraries call it from
/// the calling thread only (ffd/kernel/progress.hpp); the lock keeps it safe for any other caller too.
solids::ProgressFn terminal_progress(const std::string& what) {
  if (!stderr_is_terminal()) return {};
  struct State {
    std::mutex mutex;
    int last = -1;
  };
  auto state = std::make_shared<State>();
  return [what, state](double f) {
    const int pct = static_cast<int>(100.0 * f);
    const std::lock_guard<std::mutex> lock(state->mutex);
    if (pct != state->last) {
      state->last = pct;
      std::fprintf(stderr, "\r%s: %3d%%%s", what.c_str(), pct, pct >= 100 ? "\n" : "");
      std::fflush(stderr);
    }
    return true;
  };
}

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

std::string point_text(const Vec3& p) {
  return "(" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + ")";
}

nlohmann::ordered_json vec_json(const Vec3& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); }

/// JSON has no infinities or NaN: such values print as null.
nlohmann::ordered_json number_json(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

std::unique_ptr<solids::Solid> load(const std::string& path, bool allow_self_intersections, const std::string& grid) {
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

/// Exit 3 unless every stage is certified valid and the solid lies strictly inside every global stage's box.
void require_valid_for(const solids::Solid& solid, const kernel::DeformationStack& stack, const std::string& stack_path) {
  const kernel::StackReport cert = stack.certify();
  if (cert.verdict != kernel::Verdict::Valid) {
    std::string where;
    for (std::size_t i = 0; i < cert.stages.size(); ++i) {
      const auto& s = cert.stages[i];
      if (s.verdict == kernel::Verdict::Valid) continue;
      where = "stage " + std::to_string(i) + ": " + std::string(kernel::to_string(s.verdict));
      if (!s.folds.empty()) where += " at " + point_text(s.folds.front().point) + ", det J = " + format_double(s.folds.front().det);
      break;
    }
    throw Failure(kExitInvalidResult, stack_path + ": the stack is not certified valid (" + where + ")");
  }
  for (const solids::StageFit& f : solids::check_solid_fits(solid, stack)) {
    if (!f.fits)
      throw Failure(kExitInvalidResult, stack_path + ": the solid crosses the box of global stage " + std::to_string(f.stage) +
                                            " (" + solids::describe_misfit(f) + ")");
  }
}

// ---------------------------------------------------------------------------------------------------------
// lattice fit

struct FitArgs {
  std::string solid;
  std::vector<int> degree;
  double margin = 0.1;
  std::string output;
  std::string grid;
  bool allow_self_intersections = false;
};

void run_lattice_fit(const FitArgs& a) {
  if (!(std::isfinite(a.margin) && a.margin > 0.0))
    throw Failure(kExitUsage, "--margin must be a positive number (a fraction of the solid's extent per side)");
  const auto solid = load(a.solid, a.allow_self_intersections, a.grid);
  const kernel::Box3 b = solid->bounds();
  if (b.empty()) throw Failure(kExitInvalidInput, a.solid + ": the solid is empty");
  // Each side moves out by margin times the largest extent, so thin solids still get a proper box.
  const double pad = a.margin * (b.hi - b.lo).maxCoeff();
  kernel::DeformationStack stack;
  stack.push_back(std::make_unique<kernel::BernsteinStage>(kernel::BernsteinLattice(
      kernel::Frame::axis_aligned(b.lo - Vec3::Constant(pad), b.hi + Vec3::Constant(pad)), {a.degree[0], a.degree[1], a.degree[2]})));
  if (a.output.empty() || a.output == "-") {
    write_text_output("", io::stack_to_json(stack));
  } else {
    io::write_stack(stack, a.output);
  }
}

// ---------------------------------------------------------------------------------------------------------
// mass

struct MassArgs {
  std::string solid;
  std::string stack;
  double density = 1.0;
  bool json = false;
  std::string grid;
  bool allow_self_intersections = false;
};

void run_mass(const MassArgs& a) {
  if (!(std::isfinite(a.density) && a.density > 0.0)) throw Failure(kExitUsage, "--density must be a positive number");
  const auto solid = load(a.solid, a.allow_self_intersections, a.grid);
  kernel::DeformationStack stack;
  if (!a.stack.empty()) {
    stack = io::read_stack(a.stack);
    require_valid_for(*solid, stack, a.stack);
  }
  solids::MassOptions o;
  o.density = a.density;
  o.progress = terminal_progress("ffd mass");
  const solids::MassProperties p = solid->mass_properties(stack, o);
  // A mesh with several closed components is one solid with several shells (cavities included): say how many.
  const auto* mesh = dynamic_cast<const solids::MeshSolid*>(solid.get());
  if (a.json) {
    nlohmann::ordered_json out;
    out["volume"] = number_json(p.volume);
    out["mass"] = number_json(p.mass);
    out["centroid"] = vec_json(p.centroid);
    nlohmann::ordered_json inertia = nlohmann::ordered_json::array();
    for (int r = 0; r < 3; ++r) inertia.push_back(vec_json(p.inertia.row(r).transpose()));
    out["inertia"] = inertia;
    out["principal_moments"] = vec_json(p.principal_moments);
    nlohmann::ordered_json axes = nlohmann::ordered_json::array();  // one unit axis per principal moment
    for (int c = 0; c < 3; ++c) axes.push_back(vec_json(p.principal_axes.col(c)));
    out["principal_axes"] = axes;
    out["error_estimate"] = number_json(p.error_estimate);
    out["method"] = p.method;
    out["density"] = p.density;
    out["solid"] = a.solid;
    out["kind"] = std::string(solid->kind());
    if (mesh) out["shells"] = mesh->shells();
    out["stack"] = a.stack.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(a.stack);
    std::cout << out.dump(2) << "\n";
  } else {
    std::ostringstream o;
    o << a.solid << (a.stack.empty() ? "" : " deformed by " + a.stack) << " (" << solid->kind();
    if (mesh) o << ", " << mesh->shells() << (mesh->shells() == 1 ? " shell" : " shells");
    o << ", density " << format_double(p.density) << ")\n";
    o << "  volume            " << format_double(p.volume) << "\n";
    o << "  mass              " << format_double(p.mass) << "\n";
    o << "  centroid          " << point_text(p.centroid) << "\n";
    o << "  inertia (about the centroid)\n";
    for (int r = 0; r < 3; ++r)
      o << "    " << format_double(p.inertia(r, 0)) << " " << format_double(p.inertia(r, 1)) << " "
        << format_double(p.inertia(r, 2)) << "\n";
    o << "  principal moments " << format_double(p.principal_moments[0]) << " " << format_double(p.principal_moments[1])
      << " " << format_double(p.principal_moments[2]) << "\n";
    o << "  principal axes    ";
    for (int c = 0; c < 3; ++c) o << (c ? " " : "") << point_text(p.principal_axes.col(c));
    o << "\n  error estimate    " << format_double(p.error_estimate) << " (relative, volume)\n";
    o << "  method            " << p.method << "\n";
    std::cout << o.str();
  }
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
}

// ---------------------------------------------------------------------------------------------------------
// classify

struct ClassifyArgs {
  std::string solid;
  std::string stack;
  std::string points;
  double tolerance = 0.0;
  bool tolerance_given = false;
  std::string grid;
  bool allow_self_intersections = false;
};

/// Default band half-width relative to the solid's bounding-box diagonal.
constexpr double kDefaultBandRelative = 1e-6;

void run_classify(const ClassifyArgs& a) {
  if (a.tolerance_given && !(std::isfinite(a.tolerance) && a.tolerance >= 0.0))
    throw Failure(kExitUsage, "--tolerance must be a number >= 0 (model units)");
  const auto solid = load(a.solid, a.allow_self_intersections, a.grid);
  kernel::DeformationStack stack;
  if (!a.stack.empty()) {
    stack = io::read_stack(a.stack);
    require_valid_for(*solid, stack, a.stack);
  }
  const kernel::PointsN3<double> pts =
      (a.points.empty() || a.points == "-") ? io::read_points(std::cin, "<stdin>") : io::read_points(a.points);
  const double tol = a.tolerance_given ? a.tolerance : kDefaultBandRelative * solid->bounds().diagonal();
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  std::vector<solids::PointClass> out(n);
  if (stack.empty())
    solid->classify(pts.data(), n, tol, out.data());
  else
    solid->classify_deformed(stack, pts.data(), n, tol, out.data());
  std::string buf;
  buf.reserve(9 * n);
  for (solids::PointClass c : out) {
    buf += solids::to_string(c);
    buf += '\n';
  }
  std::cout << buf;
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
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

// Level sets: `ffd warp IN.vdb OUT.vdb --stack STACK [--json]` — inverse resampling (DESIGN.md §4). The stack
// must be certified valid for the solid (exit 3 otherwise, nothing written).
void warp_level_set_file(const WarpArgs& a) {
  if (a.tolerance_given) std::cerr << "ffd: warning: --tolerance does not apply to level sets (the source's voxel size is kept)\n";
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  const std::unique_ptr<solids::VdbSolid> source = io::read_vdb(a.in, a.grid);
  require_valid_for(*source, stack, a.stack);
  solids::VdbWarpOptions o;
  o.progress = terminal_progress("ffd warp");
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
  // The true deformed volume from the source (∫ det J over the source solid) and the written grid's own volume.
  const solids::MassProperties exact = source->mass_properties(stack, mo);
  const solids::MassProperties written = r.solid->mass_properties(kernel::DeformationStack{}, mo);
  nlohmann::ordered_json j;
  j["voxel_size"] = source->voxel_size();
  j["source_active_voxels"] = r.source_active_voxels;
  j["candidate_voxels"] = r.candidate_voxels;
  j["target_active_voxels"] = r.target_active_voxels;
  j["inverse_failures"] = r.inverse_failures;
  j["volume_exact"] = exact.volume;
  j["volume_exact_error_estimate"] = exact.error_estimate;
  j["volume_level_set"] = written.volume;
  j["volume_level_set_error_estimate"] = written.error_estimate;
  j["seconds"] = r.seconds;
  std::cout << j.dump() << "\n";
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
    for (const std::string& w : read.report.repair.warnings) std::cerr << "ffd: warning: " << a.in << ": " << w << "\n";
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
    nlohmann::ordered_json j;
    j["triangles_in"] = rep.triangles_in;
    j["triangles_out"] = rep.triangles_out;
    j["closed"] = rep.closed;
    j["manifold"] = rep.manifold;
    j["self_intersections"] = rep.self_intersections;
    j["volume_exact"] = number_json(rep.volume_exact);
    j["volume_mesh"] = number_json(rep.volume_mesh);
    j["max_chordal_error"] = number_json(rep.max_chordal_error);
    j["outward"] = rep.outward;
    j["degenerate_triangles"] = rep.degenerate_triangles;
    j["vertices_out"] = rep.vertices_out;
    j["tolerance"] = rep.tolerance;
    j["volume_exact_error_estimate"] = number_json(rep.volume_exact_error);
    j["refinement_rounds"] = rep.rounds;
    j["slivers_removed"] = rep.slivers_removed;
    j["intersection_rounds"] = rep.intersection_rounds;
    j["seconds"] = rep.seconds;
    j["input"] = a.in;
    j["output"] = a.out;
    std::cout << j.dump(2) << "\n";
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
  const bool in_mesh = io::is_mesh_file_extension(in_ext) || in_ext == ".3mf";
  if (in_ext == ".vdb" && out_ext == ".vdb") {
    if (a.adaptivity_given) throw Failure(kExitUsage, "--adaptivity applies to a level set warped to a mesh (OUT a mesh file)");
    warp_level_set_file(a);
    return;
  }
  if (!in_mesh && in_ext != ".vdb")
    throw Failure(kExitUsage, a.in + ": warp needs a mesh (.stl .off .obj .ply .3mf) or a level set (.vdb)");
  if (!io::is_mesh_file_extension(out_ext))
    throw Failure(kExitUsage, a.out + ": OUT must be a mesh file (.stl .off .obj .ply), or a .vdb when IN is a level set");
  warp_to_mesh(a, in_ext, out_ext);
}

// ---------------------------------------------------------------------------------------------------------

void add_commands(CLI::App& app) {
  {
    auto args = std::make_shared<FitArgs>();
    CLI::App* cmd = lattice_parent(app)->add_subcommand("fit", "An undeformed stack whose box encloses the solid");
    cmd->add_option("SOLID", args->solid, "Solid file (mesh, .vdb or implicit .json)")->required();
    cmd->add_option("--degree", args->degree, "Lattice degrees L M N (each 1.." + std::to_string(kernel::kMaxDegree) + ")")
        ->expected(3)
        ->required()
        ->check(CLI::Range(1, kernel::kMaxDegree));
    cmd->add_option("--margin", args->margin,
                    "Gap between the solid's bounding box and the lattice box, per side, as a fraction of the solid's "
                    "largest extent (default 0.1)");
    cmd->add_option("-o,--output", args->output, "Stack file to write (stdout when absent)");
    cmd->add_flag("--allow-self-intersections", args->allow_self_intersections, "Accept a self-intersecting mesh");
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_lattice_fit(*args); });
  }
  {
    auto args = std::make_shared<MassArgs>();
    CLI::App* cmd = app.add_subcommand("mass", "Mass properties (volume, centroid, inertia) of the (deformed) solid");
    cmd->add_option("SOLID", args->solid, "Solid file (mesh, .vdb or implicit .json)")->required();
    cmd->add_option("--stack", args->stack, "Deformation stack (JSON); the solid itself when absent");
    cmd->add_option("--density", args->density, "Density (mass per model unit^3, default 1)");
    cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
    cmd->add_flag("--allow-self-intersections", args->allow_self_intersections, "Accept a self-intersecting mesh");
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_mass(*args); });
  }
  {
    auto args = std::make_shared<ClassifyArgs>();
    CLI::App* cmd = app.add_subcommand("classify", "inside / outside / boundary for each point of the (deformed) solid");
    cmd->add_option("SOLID", args->solid, "Solid file (mesh, .vdb or implicit .json)")->required();
    cmd->add_option("POINTS", args->points, "Points file (stdin when absent or -)");
    cmd->add_option("--stack", args->stack, "Deformation stack (JSON); the solid itself when absent");
    CLI::Option* tol = cmd->add_option("--tolerance", args->tolerance,
                                       "Half-width of the boundary band in the deformed space, model units (default "
                                       "1e-6 of the solid's bounding-box diagonal)");
    cmd->add_flag("--allow-self-intersections", args->allow_self_intersections, "Accept a self-intersecting mesh");
    add_grid_option(cmd, args->grid);
    cmd->callback([args, tol] {
      args->tolerance_given = tol->count() > 0;
      run_classify(*args);
    });
  }
  {
    auto args = std::make_shared<WarpArgs>();
    CLI::App* cmd = app.add_subcommand("warp", "Deformed solid written to OUT (mesh -> mesh, .vdb -> .vdb or mesh)");
    cmd->add_option("IN", args->in, "Input solid (.stl .off .obj .ply .3mf, or .vdb)")->required();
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

const Registrar kRegistrar(20, add_commands);

}  // namespace
}  // namespace ffd::cli
