// The edit commands of `ffd` (docs/cli.md): `lattice drag`, `lattice preserve-volume`.
//
// They parse arguments, call kernel::drag / kernel::preserve_volume (ffd/kernel/stages/bernstein/edit.hpp) with the
// mesh volume functional where a solid is given, and write the edited stack only when it is certified: the path of
// the move (det J > 0 for every fraction of it) and the written stack (solids::certify_for, with the solid when
// given). A path that folds exits 3 with its largest certified fraction t*, or with --clamp writes that fraction.
#include "common.hpp"
#include "report/edit.hpp"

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
  const kernel::EditResult r = kernel::preserve_volume(
      stack, stage, volume, a.target_given ? std::optional<double>(a.target) : std::nullopt, edit_options(a.common));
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

void add_commands(CLI::App& app) {
  CLI::App* lattice = lattice_parent(app);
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
    add_common(cmd, args->common);
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_preserve(*args); });
  }
}

const Registrar kRegistrar(12, add_commands);

}  // namespace
}  // namespace ffd::cli
