// The stack commands of `ffd` (docs/cli.md): `lattice init`, `check`, `map`, `inverse`.
//
// They parse arguments, call the io and kernel libraries and print; nothing else. Exit codes: 0 success,
// 1 invalid input (unreadable or malformed stack, points or solid file), 2 usage, 3 the result would be
// invalid. `check` exits 3 for every verdict other than `valid`, `undecided` included: an undecided stack
// could not be certified, and a script that gates on the exit code must not treat it as safe.
#include "common.hpp"
#include "ffd/report/certificate.hpp"
#include "ffd/report/edit.hpp"
#include "ffd/report/json.hpp"

#include "ffd/io/text/points.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/solid.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace ffd::cli {
namespace {

using kernel::Vec3;

/// Points from POINTS, or stdin when it is empty or "-". Malformed lines throw ParseError (exit 1).
kernel::PointsN3<double> read_input_points(const std::string& path) {
  if (path.empty() || path == "-") return io::read_points(std::cin, "<stdin>");
  return io::read_points(path);
}

/// Writes the n×3 result to stdout with round-trip precision; rows with !ok[i] print "nan nan nan".
/// Numbers are std::to_chars' shortest round-trip form (io::append_round_trip) rather than format_double's
/// printf loop: the same guarantee (reads back bit for bit), about 8 times faster on a million points.
void print_points(const double* xyz, std::size_t n, const std::vector<bool>* ok = nullptr) {
  constexpr std::size_t kBlock = 4096;  // points per write
  std::string buf;
  for (std::size_t begin = 0; begin < n; begin += kBlock) {
    buf.clear();
    const std::size_t end = std::min(n, begin + kBlock);
    for (std::size_t i = begin; i < end; ++i) {
      if (ok != nullptr && !(*ok)[i]) {
        buf += "nan nan nan\n";
        continue;
      }
      io::append_round_trip(buf, xyz[3 * i]);
      buf += ' ';
      io::append_round_trip(buf, xyz[3 * i + 1]);
      buf += ' ';
      io::append_round_trip(buf, xyz[3 * i + 2]);
      buf += '\n';
    }
    std::cout.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  }
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
}

// ---------------------------------------------------------------------------------------------------------
// lattice init

struct LatticeInitArgs {
  std::vector<double> box;
  std::vector<int> degree;
  std::string output;
  bool json = false;
};

void run_lattice_init(const LatticeInitArgs& a) {
  const Vec3 lo(a.box[0], a.box[1], a.box[2]);
  const Vec3 hi(a.box[3], a.box[4], a.box[5]);
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(lo[c]) || !std::isfinite(hi[c])) throw Failure(kExitUsage, "--box: the corners must be finite numbers");
    if (!(hi[c] > lo[c])) {
      static const char* const kAxis[] = {"X", "Y", "Z"};
      throw Failure(kExitUsage, std::string("--box: ") + kAxis[c] + "1 (" + format_double(hi[c]) + ") must be greater than " +
                                    kAxis[c] + "0 (" + format_double(lo[c]) + ")");
    }
  }
  kernel::DeformationStack stack;
  stack.push_back(std::make_unique<kernel::BernsteinStage>(
      kernel::BernsteinLattice(kernel::Frame::axis_aligned(lo, hi), {a.degree[0], a.degree[1], a.degree[2]})));
  if (a.json && (a.output.empty() || a.output == "-"))
    throw Failure(kExitUsage, "--json prints the report on stdout: give the stack file with -o");
  if (a.output.empty() || a.output == "-") {
    write_text_output("", io::stack_to_json(stack));
  } else {
    io::write_stack(stack, a.output);
  }
  if (a.json) std::cout << lattice_report_json("lattice init", "", a.output, stack).dump(2) << "\n";
}

// ---------------------------------------------------------------------------------------------------------
// check

struct CheckArgs {
  std::string stack;
  std::string solid;
  std::string grid;
  bool json = false;
  int effort = 1;
};

void run_check(const CheckArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  // The solid is loaded before the (possibly long) certificate so a bad SOLID fails fast with exit 1.
  std::unique_ptr<solids::Solid> solid;
  if (!a.grid.empty() && a.solid.empty()) throw Failure(kExitUsage, "--grid needs --solid");
  if (!a.solid.empty()) {
    check_grid_option(a.solid, a.grid);
    io::SolidLoadOptions o;
    o.grid_name = a.grid;
    solid = io::load_solid(a.solid, o);
  }

  kernel::CertifyOptions co;
  co.progress = terminal_progress("ffd check");
  // --effort K: K times the sub-box and patch-pair budgets, and two more halvings per doubling.
  co.max_boxes *= a.effort;
  co.max_patch_pairs *= a.effort;
  co.max_depth += 2 * static_cast<int>(std::floor(std::log2(double(a.effort))));
  const solids::SolidValidity validity = solids::certify_for(stack, solid.get(), co);
  if (a.json) {
    Json out = report_head("check", a.stack, a.stack, stack.units());
    out.update(certificate_json(stack, validity, a.stack, a.solid));
    std::cout << out.dump(2) << "\n";
    mark_json_report_printed();
  } else {
    std::cout << certificate_text(stack, validity, a.stack, a.solid);
  }
  std::cout.flush();
  // The report is the output; the exit code tells scripts that the deformation cannot be used as is, and one
  // line on stderr says where.
  if (!validity.valid()) throw Failure(kExitInvalidResult, a.stack + ": " + validity.message(stack));
}

// ---------------------------------------------------------------------------------------------------------
// map, inverse

struct PointsArgs {
  std::string stack;
  std::string points;
  bool json = false;
};

/// `map --json`, `inverse --json`: the common head and the points (null for a point without preimage).
void print_points_json(const char* command, const PointsArgs& a, const std::string& units, const double* xyz,
                       std::size_t n, const std::vector<kernel::InverseStatus>* status) {
  Json j = report_head(command, a.points.empty() ? "-" : a.points, a.stack, units);
  j["count"] = n;
  Json pts = Json::array();
  for (std::size_t i = 0; i < n; ++i)
    pts.push_back(status && !kernel::converged((*status)[i]) ? Json(nullptr)
                                                            : vec_json(Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2])));
  j["points"] = std::move(pts);
  if (status) {
    std::size_t no_preimage = 0, failed = 0;
    for (kernel::InverseStatus s : *status) {
      no_preimage += s == kernel::InverseStatus::NoPreimage;
      failed += s == kernel::InverseStatus::Failed;
    }
    j["no_preimage"] = no_preimage;
    j["failed"] = failed;
  }
  std::cout << j.dump(2) << "\n";
  std::cout.flush();
  if (!std::cout) throw Failure(kExitInvalidInput, "cannot write to stdout");
}

/// `map` and `inverse` work through any stack, but a folded one maps no valid solid: say so on stderr (a quick
/// certificate: det J only, a small budget; `check` gives the whole story).
void warn_if_folded(const kernel::DeformationStack& stack, const std::string& path) {
  kernel::CertifyOptions co;
  co.boundary_embedding = false;
  co.max_boxes = 2000;
  co.max_folds = 1;
  const kernel::StackReport rep = stack.certify(co);
  for (std::size_t i = 0; i < rep.stages.size(); ++i) {
    const kernel::ValidityReport& r = rep.stages[i];
    if (r.verdict != kernel::Verdict::Fold && r.verdict != kernel::Verdict::NotInjective) continue;
    std::cerr << "ffd: warning: " << path << ": stage " << i << " is not a valid deformation ("
              << kernel::to_string(r.verdict);
    if (!r.folds.empty()) std::cerr << ": det J = " << format_double(r.folds[0].det) << " at " << point_text(r.folds[0].point);
    std::cerr << "); the points are mapped anyway (ffd check " << path << " says more)\n";
  }
}

void run_map(const PointsArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  warn_if_folded(stack, a.stack);
  kernel::PointsN3<double> pts = read_input_points(a.points);
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  stack.map(pts.data(), pts.data(), n);
  if (a.json) return print_points_json("map", a, stack.units(), pts.data(), n, nullptr);
  print_points(pts.data(), n);
}

void run_inverse(const PointsArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  warn_if_folded(stack, a.stack);
  const kernel::PointsN3<double> pts = read_input_points(a.points);
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  kernel::PointsN3<double> out(pts.rows(), 3);
  std::vector<kernel::InverseStatus> status(n);
  kernel::InverseOptions options;
  options.progress = terminal_progress("ffd inverse");
  stack.inverse(pts.data(), out.data(), status.data(), n, options);
  if (a.json) return print_points_json("inverse", a, stack.units(), out.data(), n, &status);
  std::vector<bool> ok(n);
  std::size_t no_preimage = 0, failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ok[i] = kernel::converged(status[i]);
    no_preimage += status[i] == kernel::InverseStatus::NoPreimage;
    failed += status[i] == kernel::InverseStatus::Failed;
  }
  print_points(out.data(), n, &ok);
  if (no_preimage > 0) std::cerr << "ffd: " << no_preimage << " of " << n << " points have no preimage (printed as nan nan nan)\n";
  if (failed > 0) {
    std::cerr << "ffd: the inverse did not converge for " << failed << " of " << n << " points (printed as nan nan nan)\n";
  }
}

// ---------------------------------------------------------------------------------------------------------

void add_commands(CLI::App& app) {
  {
    auto args = std::make_shared<LatticeInitArgs>();
    CLI::App* cmd = lattice_parent(app)->add_subcommand("init", "An undeformed one-stage stack on an axis-aligned box");
    cmd->add_option("--box", args->box, "Box corners X0 Y0 Z0 X1 Y1 Z1 (model units)")->expected(6)->required();
    cmd->add_option("--degree", args->degree, "Lattice degrees L M N (each 1.." + std::to_string(kernel::kMaxDegree) + ")")
        ->expected(3)
        ->required()
        ->check(CLI::Range(1, kernel::kMaxDegree));
    cmd->add_option("-o,--output", args->output, "Stack file to write (stdout when absent)");
    cmd->add_flag("--json", args->json, "Print a JSON report of the stack written (needs -o)");
    cmd->callback([args] { run_lattice_init(*args); });
  }
  {
    auto args = std::make_shared<CheckArgs>();
    CLI::App* cmd = app.add_subcommand("check", "Validity certificate of a stack (exit 0 valid, 3 otherwise)");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("--solid", args->solid, "Also check that this solid lies strictly inside each global stage's box");
    cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
    cmd->add_option("--effort", args->effort,
                    "Multiply the certificate's budgets (sub-boxes, patch pairs) by K, for an undecided stage (default 1)")
        ->check(CLI::Range(1, 1024));
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_check(*args); });
  }
  {
    auto args = std::make_shared<PointsArgs>();
    CLI::App* cmd = app.add_subcommand("map", "Forward map: points (x y z per line) from POINTS or stdin to stdout");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("POINTS", args->points, "Points file (stdin when absent or -)");
    cmd->add_flag("--json", args->json, "Print one JSON object with the mapped points");
    cmd->callback([args] { run_map(*args); });
  }
  {
    auto args = std::make_shared<PointsArgs>();
    CLI::App* cmd = app.add_subcommand("inverse", "Inverse map; a point without preimage prints nan nan nan");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("POINTS", args->points, "Points file (stdin when absent or -)");
    cmd->add_flag("--json", args->json, "Print one JSON object: the preimages (null without one) and the counts");
    cmd->callback([args] { run_inverse(*args); });
  }
}

const Registrar kRegistrar(10, add_commands);

}  // namespace
}  // namespace ffd::cli
