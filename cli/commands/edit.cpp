// The control-point commands of `ffd` (docs/cli.md): `lattice points`, `lattice move`, `lattice drag`,
// `lattice preserve-volume`, `lattice export`.
//
// They parse arguments and call the kernel's edits (ffd/kernel/stages/bernstein/edit.hpp), with the mesh volume
// functional where a solid is given, and write an edited stack only when it is certified: the path of the move
// (det J > 0 for every fraction of it) and the written stack (solids::certify_for, with the solid when given). A path
// that folds exits 3 with its largest certified fraction t*, or with --clamp writes that fraction.
#include "common.hpp"
#include "ffd/report/edit.hpp"

#include "ffd/io/core/paths.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/io/text/points.hpp"
#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/solids/mesh/edit.hpp"
#include "ffd/solids/mesh/solid.hpp"

#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace ffd::cli {
namespace {

using kernel::Vec3;

// ---------------------------------------------------------------------------------------------------------
// Shared

struct EditCommonArgs {
  std::string stack;
  int stage = -1;
  int rest_layers = -1;
  std::string output;
  bool json = false;
};

/// --stage, or the stack's only lattice stage.
std::size_t choose_stage(const kernel::DeformationStack& stack, int given, const std::string& path) {
  if (given >= 0) {
    if (static_cast<std::size_t>(given) >= stack.size())
      throw Failure(kExitUsage, "--stage " + std::to_string(given) + ": " + path + " has " + std::to_string(stack.size()) +
                                    (stack.size() == 1 ? " stage" : " stages") + ", numbered from 0");
    if (stack.stage(static_cast<std::size_t>(given)).type() != "bernstein")
      throw Failure(kExitUsage, "--stage " + std::to_string(given) + ": stage " + std::to_string(given) + " of " + path +
                                    " is a " + std::string(stack.stage(static_cast<std::size_t>(given)).type()) +
                                    " stage; only a bernstein lattice has control points to edit");
    return static_cast<std::size_t>(given);
  }
  std::vector<std::size_t> lattices;
  for (std::size_t i = 0; i < stack.size(); ++i)
    if (stack.stage(i).type() == "bernstein") lattices.push_back(i);
  if (lattices.size() == 1) return lattices[0];
  if (lattices.empty()) throw Failure(kExitUsage, path + " has no bernstein lattice stage to edit");
  std::string list;
  for (std::size_t i : lattices) list += (list.empty() ? "" : ", ") + std::to_string(i);
  throw Failure(kExitUsage, path + " has " + std::to_string(lattices.size()) + " lattice stages (" + list +
                                "); choose one with --stage");
}

/// The mesh of a SOLID file for the volume functional: a mesh solid only (its volume and gradient are exact).
const solids::TriangleMesh& mesh_of(const solids::Solid& solid, const std::string& path, const char* option) {
  const auto* mesh = dynamic_cast<const solids::MeshSolid*>(&solid);
  if (!mesh)
    throw Failure(kExitUsage, std::string(option) + " " + path + ": the volume is kept exactly for a mesh solid (.stl .off "
                              ".obj .ply .3mf .amf); convert a level set or an implicit solid first (ffd convert IN OUT.stl)");
  return mesh->mesh();
}

kernel::EditOptions edit_options(const EditCommonArgs& a) {
  kernel::EditOptions o;
  o.rest_layers = a.rest_layers;
  o.path.progress = terminal_progress("ffd lattice: certifying the move");
  return o;
}

/// Writes the stack when a fraction was chosen, prints the report, and exits 3 when nothing was written.
void finish(const kernel::DeformationStack& original, const kernel::EditResult& r, EditOutcome& out,
            const solids::Solid* solid, const solids::TriangleMesh* mesh, const std::vector<kernel::DragPair>& pairs,
            bool clamp, const EditCommonArgs& a) {
  out.diameter = original.stage(r.stage).diameter();
  std::optional<kernel::DeformationStack> written;
  if (r.path.verdict == kernel::Verdict::Valid) {
    out.t_written = 1.0;
    written = r.stack;
  } else if (clamp && r.path.t_star > 0.0) {
    out.t_written = r.path.t_star;
    written = kernel::apply_move(original, r.stage, r.delta, r.path.t_star);
  }
  out.residual_max = kernel::drag_residual(written ? *written : r.stack, pairs);
  out.verdict = r.path.verdict;
  if (written) {
    kernel::CertifyOptions co;
    co.progress = terminal_progress("ffd lattice: certifying the result");
    out.validity = solids::certify_for(*written, solid, co);
    out.verdict = out.validity->verdict;
    if (mesh && *out.t_written != 1.0) out.volume_after = solids::MeshVolume(*mesh).volume(*written);
    if (mesh && *out.t_written == 1.0) out.volume_after = r.volume_after;
    if (!out.validity->valid()) out.t_written.reset();
  }
  const bool to_stdout = a.output.empty() || a.output == "-";
  if (out.t_written) {
    if (to_stdout) {
      write_text_output("", io::stack_to_json(*written));
    } else {
      io::write_stack(*written, a.output);
    }
  }
  const kernel::DeformationStack& shown = written ? *written : r.stack;
  if (a.json) {
    std::cout << edit_json(r, out, shown).dump(2) << "\n";
    std::cout.flush();
    mark_json_report_printed();
  } else {
    // With the stack on stdout the report goes to stderr.
    (to_stdout && out.t_written ? std::cerr : std::cout) << edit_text(r, out);
  }
  if (!out.t_written) {
    std::ostringstream why;
    if (r.path.verdict != kernel::Verdict::Valid) {
      why << a.stack << ": the move is not certified (" << kernel::to_string(r.path.verdict) << "): " << r.path.detail;
      if (r.path.t_star > 0.0 && !clamp) why << "; --clamp writes the certified fraction t* = " << format_double(r.path.t_star);
    } else {
      why << a.stack << ": the edited stack is not certified: " << out.validity->message(shown);
    }
    throw Failure(kExitInvalidResult, why.str());
  }
}

void add_common(CLI::App* cmd, EditCommonArgs& a) {
  cmd->add_option("--stage", a.stage, "Stage to edit, numbered from 0 (default: the stack's only lattice stage)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--rest-layers", a.rest_layers,
                  "Layers of control points kept at rest at each face (default: the lattice's own, 1 for an undeformed "
                  "one; 0 frees every point)")
      ->check(CLI::Range(0, kernel::kMaxDegree + 1));
  cmd->add_option("-o,--output", a.output, "Stack file to write (stdout when absent)");
  cmd->add_flag("--json", a.json, "Print the report as one JSON object (needs -o)");
}

void check_json_output(const EditCommonArgs& a) {
  if (a.json && (a.output.empty() || a.output == "-"))
    throw Failure(kExitUsage, "--json prints the report on stdout: give the stack file with -o");
}

// ---------------------------------------------------------------------------------------------------------
// lattice drag

struct DragArgs {
  EditCommonArgs common;
  std::vector<std::vector<double>> from, to;
  std::string pairs;
  std::string preserve_volume;
  std::string solid;
  std::string grid;
  bool clamp = false;
};

void run_drag(const DragArgs& a) {
  check_json_output(a.common);
  if (a.from.size() != a.to.size())
    throw Failure(kExitUsage, std::to_string(a.from.size()) + " --from and " + std::to_string(a.to.size()) +
                                  " --to: give one --to for each --from");
  if (!a.solid.empty() && !a.preserve_volume.empty() && a.solid != a.preserve_volume)
    throw Failure(kExitUsage, "--solid and --preserve-volume name different solids");
  const kernel::DeformationStack stack = io::read_stack(a.common.stack);
  const std::size_t stage = choose_stage(stack, a.common.stage, a.common.stack);
  std::vector<kernel::DragPair> pairs;
  for (std::size_t i = 0; i < a.from.size(); ++i)
    pairs.push_back({Vec3(a.from[i][0], a.from[i][1], a.from[i][2]), Vec3(a.to[i][0], a.to[i][1], a.to[i][2]),
                     "--from/--to pair " + std::to_string(i + 1)});
  if (!a.pairs.empty()) {
    std::vector<long> lines;
    const io::PointPairs p = io::read_point_pairs(a.pairs, &lines);
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      pairs.push_back({Vec3(p(i, 0), p(i, 1), p(i, 2)), Vec3(p(i, 3), p(i, 4), p(i, 5)),
                       a.pairs + ":" + std::to_string(lines[static_cast<std::size_t>(i)])});
    if (p.rows() == 0) throw Failure(kExitInvalidInput, a.pairs + ": no pair of points (expected \"x y z x' y' z'\" lines)");
  }
  for (const auto& pr : pairs)
    if (!pr.from.allFinite() || !pr.to.allFinite()) throw Failure(kExitUsage, "--from and --to must be finite numbers");
  if (pairs.empty()) throw Failure(kExitUsage, "nothing to drag: give --from X Y Z --to X Y Z, or --pairs FILE");

  const std::string solid_path = !a.preserve_volume.empty() ? a.preserve_volume : a.solid;
  std::unique_ptr<solids::Solid> solid;
  const solids::TriangleMesh* mesh = nullptr;
  if (!solid_path.empty()) {
    solid = load_solid_file(solid_path, false, a.grid);
    if (!a.preserve_volume.empty()) mesh = &mesh_of(*solid, solid_path, "--preserve-volume");
  }
  std::optional<solids::MeshVolume> volume;
  if (mesh) volume.emplace(*mesh);

  const kernel::EditResult r =
      kernel::drag(stack, stage, pairs, volume ? &*volume : nullptr, edit_options(a.common));
  EditOutcome out;
  out.command = "drag";
  out.stack_path = a.common.stack;
  out.solid_path = solid_path;
  out.output_path = a.common.output;
  out.pairs = pairs.size();
  finish(stack, r, out, solid.get(), mesh, pairs, a.clamp, a.common);
}

// ---------------------------------------------------------------------------------------------------------
// lattice preserve-volume

struct PreserveArgs {
  EditCommonArgs common;
  std::string solid;
  std::string grid;
  double target = 0.0;
  bool target_given = false;
  int passes = 12;
};

void run_preserve(const PreserveArgs& a) {
  check_json_output(a.common);
  if (a.target_given && !(std::isfinite(a.target) && a.target > 0.0))
    throw Failure(kExitUsage, "--target must be a positive volume");
  const kernel::DeformationStack stack = io::read_stack(a.common.stack);
  const std::size_t stage = choose_stage(stack, a.common.stage, a.common.stack);
  const auto solid = load_solid_file(a.solid, false, a.grid);
  const solids::TriangleMesh& mesh = mesh_of(*solid, a.solid, "SOLID");
  const solids::MeshVolume volume(mesh);
  kernel::EditOptions options = edit_options(a.common);
  options.max_volume_passes = a.passes;
  const kernel::EditResult r = kernel::preserve_volume(
      stack, stage, volume, a.target_given ? std::optional<double>(a.target) : std::nullopt, options);
  EditOutcome out;
  out.command = "preserve-volume";
  out.stack_path = a.common.stack;
  out.solid_path = a.solid;
  out.output_path = a.common.output;
  finish(stack, r, out, solid.get(), &mesh, {}, false, a.common);
  const double rel = std::abs(*r.volume_after - *r.volume_target) / std::abs(*r.volume_target);
  if (rel > 1e-12)
    std::cerr << "ffd: warning: the volume is within " << format_double(rel) << " of its target after "
              << r.volume_steps << " passes (later stages that do not keep volume make it nonlinear)\n";
}


// ---------------------------------------------------------------------------------------------------------
// lattice points

struct PointsListArgs {
  std::string stack;
  int stage = -1;
  int rest_layers = -1;
  bool json = false;
};

void run_points(const PointsListArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  const std::size_t stage = choose_stage(stack, a.stage, a.stack);
  const auto& L = dynamic_cast<const kernel::BernsteinStage&>(stack.stage(stage)).lattice();
  const kernel::FreePoints fp = kernel::free_control_points(L, a.rest_layers);
  std::vector<char> is_free(static_cast<std::size_t>(L.num_control_points()), 0);
  for (int i : fp.indices) is_free[static_cast<std::size_t>(i)] = 1;
  const kernel::Degree& d = L.degree();
  if (a.json) {
    Json j = report_head("lattice points", a.stack, a.stack, stack.units());
    j["stage"] = stage;
    j["name"] = stack.stage(stage).name();
    j["degree"] = d;
    j["rest_layers"] = fp.kept;
    j["free_points"] = fp.indices.size();
    Json pts = Json::array();
    for (int i = 0; i <= d[0]; ++i)
      for (int jj = 0; jj <= d[1]; ++jj)
        for (int k = 0; k <= d[2]; ++k) {
          const int idx = L.index(i, jj, k);
          pts.push_back({{"index", idx}, {"ijk", {i, jj, k}}, {"rest", vec_json(L.rest_position(i, jj, k))},
                         {"position", vec_json(L.control_point(i, jj, k))}, {"free", is_free[idx] != 0}});
        }
    j["points"] = std::move(pts);
    std::cout << j.dump(2) << "\n";
  } else {
    std::ostringstream o;
    o << a.stack << ", stage " << stage << (stack.stage(stage).name().empty() ? "" : " \"" + stack.stage(stage).name() + "\"")
      << ": degree " << d[0] << " " << d[1] << " " << d[2] << ", " << L.num_control_points() << " control points, "
      << fp.indices.size() << " free (rest layers kept per face s0 s1 t0 t1 u0 u1: " << fp.kept[0] << " " << fp.kept[1]
      << " " << fp.kept[2] << " " << fp.kept[3] << " " << fp.kept[4] << " " << fp.kept[5] << ")\n";
    o << "# index i j k  rest_x rest_y rest_z  x y z  free|rest\n";
    for (int i = 0; i <= d[0]; ++i)
      for (int jj = 0; jj <= d[1]; ++jj)
        for (int k = 0; k <= d[2]; ++k) {
          const int idx = L.index(i, jj, k);
          const Vec3 r = L.rest_position(i, jj, k), p = L.control_point(i, jj, k);
          o << idx << "  " << i << " " << jj << " " << k << "  " << format_double(r.x()) << " " << format_double(r.y()) << " "
            << format_double(r.z()) << "  " << format_double(p.x()) << " " << format_double(p.y()) << " "
            << format_double(p.z()) << "  " << (is_free[idx] ? "free" : "rest") << "\n";
        }
    std::cout << o.str();
  }
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
}

// ---------------------------------------------------------------------------------------------------------
// lattice move

struct MoveArgs {
  EditCommonArgs common;
  std::vector<std::vector<int>> ijk;
  std::vector<double> inside;
  std::vector<double> near;
  double radius = -1.0;
  std::vector<double> by;
  std::string solid;
  std::string grid;
  bool clamp = false;
};

void run_move(const MoveArgs& a) {
  check_json_output(a.common);
  const int ways = (!a.ijk.empty()) + (!a.inside.empty()) + (!a.near.empty());
  if (ways != 1) throw Failure(kExitUsage, "choose the control points one way: --ijk I J K, --inside X0 Y0 Z0 X1 Y1 Z1 or --near X Y Z --radius R");
  if (!a.near.empty() && !(a.radius >= 0.0)) throw Failure(kExitUsage, "--near needs --radius R (R >= 0)");
  if (a.near.empty() && a.radius >= 0.0) throw Failure(kExitUsage, "--radius goes with --near");
  const kernel::DeformationStack stack = io::read_stack(a.common.stack);
  const std::size_t stage = choose_stage(stack, a.common.stage, a.common.stack);
  const auto& L = dynamic_cast<const kernel::BernsteinStage&>(stack.stage(stage)).lattice();
  const kernel::Degree& d = L.degree();
  std::vector<int> chosen;
  if (!a.ijk.empty()) {
    for (const auto& t : a.ijk) {
      for (int c = 0; c < 3; ++c)
        if (t[c] < 0 || t[c] > d[c])
          throw Failure(kExitUsage, "--ijk " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
                                        ": each index is 0.." + std::to_string(d[c]) + " along its axis (degree " +
                                        std::to_string(d[0]) + " " + std::to_string(d[1]) + " " + std::to_string(d[2]) + ")");
      chosen.push_back(L.index(t[0], t[1], t[2]));
    }
  } else {
    const bool box = !a.inside.empty();
    const Vec3 lo = box ? Vec3(std::min(a.inside[0], a.inside[3]), std::min(a.inside[1], a.inside[4]), std::min(a.inside[2], a.inside[5])) : Vec3::Zero();
    const Vec3 hi = box ? Vec3(std::max(a.inside[0], a.inside[3]), std::max(a.inside[1], a.inside[4]), std::max(a.inside[2], a.inside[5])) : Vec3::Zero();
    const Vec3 c = box ? Vec3::Zero() : Vec3(a.near[0], a.near[1], a.near[2]);
    for (int i = 0; i < L.num_control_points(); ++i) {
      const Vec3& p = L.control_points()[static_cast<std::size_t>(i)];
      const bool in = box ? ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) : (p - c).norm() <= a.radius;
      if (in) chosen.push_back(i);
    }
    if (chosen.empty())
      throw Failure(kExitUsage, std::string("no control point of stage ") + std::to_string(stage) + " lies " +
                                    (box ? "inside that box" : "within that radius") + " (ffd lattice points lists them)");
  }
  const Vec3 by(a.by[0], a.by[1], a.by[2]);
  if (!by.allFinite()) throw Failure(kExitUsage, "--by must be finite numbers");
  std::unique_ptr<solids::Solid> solid;
  if (!a.solid.empty()) solid = load_solid_file(a.solid, false, a.grid);
  const kernel::EditResult r = kernel::move_points(stack, stage, chosen, by, edit_options(a.common));
  if (r.skipped > 0)
    std::cerr << "ffd: note: " << r.skipped << " of the " << chosen.size()
              << " control points chosen are kept at rest (a local lattice's rest layers) and stay; --rest-layers frees them\n";
  EditOutcome out;
  out.command = "move";
  out.stack_path = a.common.stack;
  out.solid_path = a.solid;
  out.output_path = a.common.output;
  finish(stack, r, out, solid.get(), nullptr, {}, a.clamp, a.common);
}

// ---------------------------------------------------------------------------------------------------------
// lattice export

struct ExportArgs {
  std::string stack;
  std::string out;
  int stage = -1;
  bool rest = false;
  double radius = 0.0;
  bool json = false;
};

void run_export(const ExportArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  std::vector<std::size_t> stages;
  if (a.stage >= 0) {
    stages.push_back(choose_stage(stack, a.stage, a.stack));
  } else {
    for (std::size_t i = 0; i < stack.size(); ++i)
      if (stack.stage(i).type() == "bernstein") stages.push_back(i);
    if (stages.empty()) throw Failure(kExitUsage, a.stack + " has no bernstein lattice stage to export");
  }
  std::vector<Vec3> points;
  std::vector<std::array<int, 2>> edges;
  double diameter = 0.0;
  for (std::size_t s : stages) {
    const auto& L = dynamic_cast<const kernel::BernsteinStage&>(stack.stage(s)).lattice();
    diameter = std::max(diameter, L.diameter());
    const int base = static_cast<int>(points.size());
    const kernel::Degree& d = L.degree();
    for (int i = 0; i <= d[0]; ++i)
      for (int j = 0; j <= d[1]; ++j)
        for (int k = 0; k <= d[2]; ++k) {
          Vec3 p = a.rest ? L.rest_position(i, j, k) : L.control_point(i, j, k);
          // A stage's net lives in its output space: where the later stages take it, next to the deformed part.
          if (!a.rest)
            for (std::size_t t = s + 1; t < stack.size(); ++t) p = stack.stage(t).map(p);
          points.push_back(p);
        }
    for (const auto& e : kernel::control_net_edges(d)) edges.push_back({base + e[0], base + e[1]});
  }
  const double radius = a.radius > 0.0 ? a.radius : diameter / 400.0;
  io::write_wireframe(a.out, points, edges, radius);
  if (a.json) {
    Json j = report_head("lattice export", a.stack, a.stack, stack.units());
    j["output"] = a.out;
    j["nets"] = stages.size();
    j["points"] = points.size();
    j["edges"] = edges.size();
    j["tubes"] = io::file_extension(a.out) != ".obj";
    j["tube_radius"] = radius;
    j["rest"] = a.rest;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << a.out << ": " << stages.size() << (stages.size() == 1 ? " control net" : " control nets") << ", "
            << points.size() << " points, " << edges.size() << " edges"
            << (io::file_extension(a.out) != ".obj" ? ", tubes of half-width " + format_double(radius) : std::string(", as lines"))
            << (a.rest ? " (undeformed)" : "") << "\n";
}

// ---------------------------------------------------------------------------------------------------------

void add_commands(CLI::App& app) {
  CLI::App* lattice = lattice_parent(app);
  {
    auto args = std::make_shared<PointsListArgs>();
    CLI::App* cmd = lattice->add_subcommand("points", "List a lattice's control points: index, (i, j, k), rest and current position, free or rest");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("--stage", args->stage, "Stage, numbered from 0 (default: the stack's only lattice stage)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--rest-layers", args->rest_layers, "Layers counted as kept at rest per face (as for move and drag)")
        ->check(CLI::Range(0, kernel::kMaxDegree + 1));
    cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
    cmd->callback([args] { run_points(*args); });
  }
  {
    auto args = std::make_shared<MoveArgs>();
    CLI::App* cmd = lattice->add_subcommand("move", "Move chosen free control points by a vector (certified, as drag)");
    cmd->add_option("STACK", args->common.stack, "Stack file (JSON)")->required();
    cmd->add_option("--ijk", args->ijk, "A control point by its indices I J K (repeat for several)")->expected(3);
    cmd->add_option("--inside", args->inside, "The control points inside the box X0 Y0 Z0 X1 Y1 Z1 (current positions)")->expected(6);
    cmd->add_option("--near", args->near, "The control points within --radius of X Y Z (current positions)")->expected(3);
    cmd->add_option("--radius", args->radius, "Radius for --near (model units)");
    cmd->add_option("--by", args->by, "The displacement DX DY DZ")->expected(3)->required();
    cmd->add_option("--solid", args->solid, "Certify the edited stack for this solid (global boxes, bends)");
    cmd->add_flag("--clamp", args->clamp, "When the move would fold, write its largest certified fraction t*");
    add_common(cmd, args->common);
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_move(*args); });
  }
  {
    auto args = std::make_shared<ExportArgs>();
    CLI::App* cmd = lattice->add_subcommand("export", "The lattices' control nets as a wireframe (.obj lines) or tubes (.stl .off .ply)");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("OUT", args->out, "Output: .obj (lines) or .stl .off .ply (thin tubes)")->required();
    cmd->add_option("--stage", args->stage, "Only this stage, numbered from 0 (default: every lattice stage)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--rest", args->rest, "The undeformed nets (default: the current nets, where the later stages take them)");
    cmd->add_option("--radius", args->radius, "Tube half-width, model units (default: 1/400 of the largest lattice diameter)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary line");
    cmd->callback([args] { run_export(*args); });
  }
  {
    auto args = std::make_shared<DragArgs>();
    CLI::App* cmd = lattice->add_subcommand(
        "drag", "Move points of the solid to targets by the least-norm change of a lattice's control points (certified)");
    cmd->add_option("STACK", args->common.stack, "Stack file (JSON)")->required();
    cmd->add_option("--from", args->from, "A point of the input solid (X Y Z; repeat with --to for several)")->expected(3);
    cmd->add_option("--to", args->to, "Where that point goes after the whole stack (X Y Z)")->expected(3);
    cmd->add_option("--pairs", args->pairs, "File of pairs, one \"x y z x' y' z'\" per line ('#' comments)");
    cmd->add_option("--preserve-volume", args->preserve_volume,
                    "Keep the exact volume of this mesh solid as it is before the drag (also checked against the edit)");
    cmd->add_option("--solid", args->solid, "Certify the edited stack for this solid (global boxes, bends)");
    cmd->add_flag("--clamp", args->clamp, "When the move would fold, write its largest certified fraction t*");
    add_common(cmd, args->common);
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_drag(*args); });
  }
  {
    auto args = std::make_shared<PreserveArgs>();
    CLI::App* cmd = lattice->add_subcommand(
        "preserve-volume", "Least-norm change of a lattice's control points that gives the deformed solid its volume back");
    cmd->add_option("STACK", args->common.stack, "Stack file (JSON)")->required();
    cmd->add_option("SOLID", args->solid, "Mesh solid (.stl .off .obj .ply .3mf .amf)")->required();
    cmd->add_option("--target", args->target, "Volume to reach (default: the undeformed solid's)")
        ->each([args](const std::string&) { args->target_given = true; });
    cmd->add_option("--passes", args->passes,
                    "Most axis passes (default 12; one is exact when the later stages keep volume, more converge "
                    "when they do not, e.g. a skin stage after the lattice)")
        ->check(CLI::Range(1, 100));
    add_common(cmd, args->common);
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_preserve(*args); });
  }
}

const Registrar kRegistrar(12, add_commands);

}  // namespace
}  // namespace ffd::cli
