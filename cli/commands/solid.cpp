// The commands on any SOLID (docs/cli.md): `lattice fit`, `mass`, `classify`. They work for meshes, level sets and
// implicit solids through the Solid interface, parse arguments, call the libraries and print; nothing else.
// Exit codes: 0 success, 1 invalid input, 2 usage, 3 the stack is not certified valid for the solid.
#include "common.hpp"
#include "ffd/report/json.hpp"
#include "ffd/report/edit.hpp"
#include "ffd/report/mass.hpp"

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

// ---------------------------------------------------------------------------------------------------------
// lattice fit

struct FitArgs {
  std::string solid;
  std::vector<int> degree;
  double margin = 0.1;
  std::string output;
  std::string grid;
  bool allow_self_intersections = false;
  bool json = false;
};

void run_lattice_fit(const FitArgs& a) {
  if (!(std::isfinite(a.margin) && a.margin > 0.0))
    throw Failure(kExitUsage, "--margin must be a positive number (a fraction of the solid's extent per side)");
  const auto solid = load_solid_file(a.solid, a.allow_self_intersections, a.grid);
  const kernel::Box3 b = solid->bounds();
  if (b.empty()) throw Failure(kExitInvalidInput, a.solid + ": the solid is empty");
  // Each side moves out by margin times the largest extent, so thin solids still get a proper box.
  const double pad = a.margin * (b.hi - b.lo).maxCoeff();
  kernel::DeformationStack stack;
  stack.push_back(std::make_unique<kernel::BernsteinStage>(kernel::BernsteinLattice(
      kernel::Frame::axis_aligned(b.lo - Vec3::Constant(pad), b.hi + Vec3::Constant(pad)), {a.degree[0], a.degree[1], a.degree[2]})));
  if (a.json && (a.output.empty() || a.output == "-"))
    throw Failure(kExitUsage, "--json prints the report on stdout: give the stack file with -o");
  if (a.output.empty() || a.output == "-") {
    write_text_output("", io::stack_to_json(stack));
  } else {
    io::write_stack(stack, a.output);
  }
  if (a.json) std::cout << lattice_report_json("lattice fit", a.solid, a.output, stack).dump(2) << "\n";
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
  std::string units;
};

void run_mass(const MassArgs& a) {
  if (!(std::isfinite(a.density) && a.density > 0.0)) throw Failure(kExitUsage, "--density must be a positive number");
  const auto solid = load_solid_file(a.solid, a.allow_self_intersections, a.grid);
  kernel::DeformationStack stack;
  if (!a.stack.empty()) {
    stack = io::read_stack(a.stack);
    require_valid_for(*solid, stack, a.stack);
  }
  // The solid's unit as the user states it; a stack made for another unit deforms the wrong part.
  if (!a.units.empty() && !a.stack.empty() && a.units != stack.units())
    std::cerr << "ffd: warning: " << a.stack << " is in " << stack.units() << " but --units says the solid is in " << a.units
              << ": the lattice may not sit where it was made to\n";
  const std::string units = !a.units.empty() ? a.units : stack.units();
  solids::MassOptions o;
  o.density = a.density;
  o.progress = terminal_progress("ffd mass");
  o.assume_valid = true;  // require_valid_for above reported any problem (an empty stack needs no certificate)
  const solids::MassProperties p = solid->mass_properties(stack, o);
  // A mesh with several closed components is one solid with several shells (cavities included): say how many.
  const auto* mesh = dynamic_cast<const solids::MeshSolid*>(solid.get());
  if (a.json) {
    Json out = report_head("mass", a.solid, a.stack, units);
    out.update(mass_json(p));
    out["kind"] = std::string(solid->kind());
    if (mesh) out["shells"] = mesh->shells();
    std::cout << out.dump(2) << "\n";
  } else {
    std::ostringstream o;
    o << a.solid << (a.stack.empty() ? "" : " deformed by " + a.stack) << " (" << solid->kind();
    if (mesh) o << ", " << mesh->shells() << (mesh->shells() == 1 ? " shell" : " shells");
    o << ", density " << format_double(p.density) << ")\n" << mass_text(p, units);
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
  bool echo = false;
  bool json = false;
};

/// Default band half-width relative to the solid's bounding-box diagonal.
constexpr double kDefaultBandRelative = 1e-6;

void run_classify(const ClassifyArgs& a) {
  if (a.tolerance_given && !(std::isfinite(a.tolerance) && a.tolerance >= 0.0))
    throw Failure(kExitUsage, "--tolerance must be a number >= 0 (model units)");
  const auto solid = load_solid_file(a.solid, a.allow_self_intersections, a.grid);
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
  std::size_t counts[3] = {0, 0, 0};
  for (solids::PointClass c : out) ++counts[static_cast<int>(c)];
  if (a.json) {
    Json j = report_head("classify", a.solid, a.stack, stack.units());
    j["points_file"] = path_json(a.points);
    j["tolerance"] = tol;
    Json labels = Json::array(), points = Json::array();
    for (std::size_t i = 0; i < n; ++i) {
      labels.push_back(std::string(solids::to_string(out[i])));
      points.push_back(vec_json(Vec3(pts(i, 0), pts(i, 1), pts(i, 2))));
    }
    j["points"] = std::move(points);
    j["labels"] = std::move(labels);
    for (solids::PointClass c : {solids::PointClass::Inside, solids::PointClass::Outside, solids::PointClass::Boundary})
      j[std::string(solids::to_string(c))] = counts[static_cast<int>(c)];
    std::cout << j.dump(2) << "\n";
    std::cout.flush();
    if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
    return;
  }
  std::string buf;
  buf.reserve((a.echo ? 60 : 9) * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (a.echo) {
      // The point as read, then its label: "x y z label".
      for (int c = 0; c < 3; ++c) {
        io::append_round_trip(buf, pts(static_cast<Eigen::Index>(i), c));
        buf += ' ';
      }
    }
    buf += solids::to_string(out[i]);
    buf += '\n';
  }
  std::cout << buf;
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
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
    cmd->add_flag("--json", args->json, "Print a JSON report of the stack written (needs -o)");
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
    cmd->add_option("--units", args->units, "The solid's model unit (default: the stack's, mm); warns when the stack's differs");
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
    cmd->add_flag("--echo", args->echo, "Print each point before its label: \"x y z label\"");
    cmd->add_flag("--json", args->json, "Print one JSON object: the points, their labels and the counts");
    add_grid_option(cmd, args->grid);
    cmd->callback([args, tol] {
      args->tolerance_given = tol->count() > 0;
      run_classify(*args);
    });
  }
}

const Registrar kRegistrar(20, add_commands);

}  // namespace
}  // namespace ffd::cli
