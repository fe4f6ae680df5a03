// The kernel commands of `ffd` (CLI.md): `lattice init`, `check`, `map`, `inverse`.
//
// They parse arguments, call the io and kernel libraries and print; nothing else. Exit codes: 0 success,
// 1 invalid input (unreadable or malformed stack, points or solid file), 2 usage, 3 the result would be
// invalid. `check` exits 3 for every verdict other than `valid`, `undecided` included: an undecided stack
// could not be certified, and a script that gates on the exit code must not treat it as safe.
#include "common.hpp"

#include "ffd/io/points_file.hpp"
#include "ffd/io/solid_file.hpp"
#include "ffd/io/stack_json.hpp"
#include "ffd/kernel/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/solid.hpp"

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

/// The `lattice` parent subcommand, shared by several command files (`lattice init` here, `lattice fit`
/// elsewhere). Registration order between files is not fixed, so every file that adds a `lattice` child gets
/// the parent through this lookup: it returns the existing `lattice` subcommand, or creates it when absent.
/// CLI11 2.1.2 has no get_subcommand_no_throw (and get_subcommand(name) throws), hence the scan of the
/// definition list.
CLI::App* lattice_parent(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands(std::function<bool(CLI::App*)>{})) {
    if (sub->get_name() == "lattice") return sub;
  }
  CLI::App* lattice = app.add_subcommand("lattice", "Create deformation stacks (lattice init, lattice fit)");
  lattice->require_subcommand(1);
  return lattice;
}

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
  if (a.output.empty() || a.output == "-") {
    write_text_output("", io::stack_to_json(stack));
  } else {
    io::write_stack(stack, a.output);
  }
}

// ---------------------------------------------------------------------------------------------------------
// check

struct CheckArgs {
  std::string stack;
  std::string solid;
  std::string grid;
  bool json = false;
};

/// JSON has no infinities: a bound that was not proven (-inf) or a minimum never seen (+inf) is null.
nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json point_json(const Vec3& p) { return nlohmann::ordered_json::array({p.x(), p.y(), p.z()}); }

std::string point_text(const Vec3& p) {
  return "(" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + ")";
}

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

  const kernel::StackReport report = stack.certify();
  std::vector<solids::StageFit> fits;
  if (solid) fits = solids::check_solid_fits(*solid, stack);

  kernel::Verdict overall = report.verdict;
  std::vector<kernel::Verdict> verdicts;
  for (std::size_t i = 0; i < report.stages.size(); ++i) {
    kernel::Verdict v = report.stages[i].verdict;
    if (i < fits.size() && !fits[i].fits) v = kernel::worse(v, kernel::Verdict::SolidOutsideLattice);
    verdicts.push_back(v);
    overall = kernel::worse(overall, v);
  }

  if (a.json) {
    nlohmann::ordered_json out;
    out["verdict"] = std::string(kernel::to_string(overall));
    out["stack"] = a.stack;
    if (solid) out["solid"] = a.solid;
    nlohmann::ordered_json stages = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < report.stages.size(); ++i) {
      const kernel::ValidityReport& r = report.stages[i];
      const kernel::Stage& st = stack.stage(i);
      nlohmann::ordered_json s;
      s["index"] = i;
      s["name"] = st.name();
      s["type"] = std::string(st.type());
      s["global"] = st.is_global();
      s["verdict"] = std::string(kernel::to_string(verdicts[i]));
      s["certificate_verdict"] = std::string(kernel::to_string(r.verdict));
      s["min_det_lower_bound"] = finite_or_null(r.min_det_lower_bound);
      s["min_det_found"] = finite_or_null(r.min_det_found);
      nlohmann::ordered_json folds = nlohmann::ordered_json::array();
      for (const kernel::Fold& f : r.folds) folds.push_back({{"point", point_json(f.point)}, {"det", f.det}});
      s["folds"] = folds;
      s["rule"] = r.rule;
      s["detail"] = r.detail;
      s["jacobian_positive"] = r.jacobian_positive;
      s["injective"] = r.injective;
      s["boxes_examined"] = r.boxes_examined;
      if (r.patch_pairs_examined > 0) {
        s["boundary_embedding"] = {{"patches_examined", r.patches_examined},
                                   {"patch_pairs_examined", r.patch_pairs_examined},
                                   {"seconds", r.injectivity_seconds}};
      }
      if (r.injectivity_witness) {
        s["injectivity_witness"] = {point_json(r.injectivity_witness->first), point_json(r.injectivity_witness->second)};
      }
      if (i < fits.size()) {
        nlohmann::ordered_json fit;
        fit["fits"] = fits[i].fits;
        if (!fits[i].fits) {
          fit["undecided"] = fits[i].undecided;
          fit["witness"] = point_json(fits[i].witness);
        }
        fit["margin"] = finite_or_null(fits[i].margin);
        s["solid_fit"] = fit;
      }
      stages.push_back(s);
    }
    out["stages"] = stages;
    std::cout << out.dump(2) << "\n";
  } else {
    std::ostringstream o;
    o << a.stack << ": " << kernel::to_string(overall) << " (" << stack.size() << (stack.size() == 1 ? " stage" : " stages")
      << (solid ? ", solid " + a.solid : std::string()) << ")\n";
    for (std::size_t i = 0; i < report.stages.size(); ++i) {
      const kernel::ValidityReport& r = report.stages[i];
      const kernel::Stage& st = stack.stage(i);
      o << "  stage " << i;
      if (!st.name().empty()) o << " \"" << st.name() << "\"";
      o << " (" << st.type() << ", " << (st.is_global() ? "global" : "local") << "): " << kernel::to_string(verdicts[i]) << "\n";
      o << "    det J >= " << (std::isfinite(r.min_det_lower_bound) ? format_double(r.min_det_lower_bound) : "(no bound proven)")
        << ", smallest det J seen " << (std::isfinite(r.min_det_found) ? format_double(r.min_det_found) : "(none)") << "\n";
      o << "    rule: " << (r.rule.empty() ? "(none)" : r.rule) << "; injective: " << (r.injective ? "yes" : "not proven") << "\n";
      if (!r.detail.empty()) o << "    " << r.detail << "\n";
      for (const kernel::Fold& f : r.folds) o << "    fold at " << point_text(f.point) << ": det J = " << format_double(f.det) << "\n";
      if (r.injectivity_witness) {
        o << "    two points with the same image: " << point_text(r.injectivity_witness->first) << " and "
          << point_text(r.injectivity_witness->second) << "\n";
      }
      if (i < fits.size() && fits[i].global) {
        o << "    solid " << (fits[i].fits ? "lies strictly inside the box" : "does not fit: " + solids::describe_misfit(fits[i]))
          << "\n";
      }
    }
    std::cout << o.str();
  }
  std::cout.flush();
  if (overall != kernel::Verdict::Valid) {
    // The report is the output; the exit code tells scripts that the deformation cannot be used as is.
    // One line that says where: the first stage that is not valid, and its first fold or the solid's witness.
    std::string where = std::string(kernel::to_string(overall));
    for (std::size_t i = 0; i < verdicts.size(); ++i) {
      if (verdicts[i] == kernel::Verdict::Valid) continue;
      where += "; stage " + std::to_string(i) + ": " + std::string(kernel::to_string(verdicts[i]));
      const kernel::ValidityReport& r = report.stages[i];
      if (!r.folds.empty()) where += " at " + point_text(r.folds.front().point) + ", det J = " + format_double(r.folds.front().det);
      else if (i < fits.size() && !fits[i].fits) where += ": " + solids::describe_misfit(fits[i]);
      break;
    }
    throw Failure(kExitInvalidResult, a.stack + ": the stack is not certified valid (" + where + ")");
  }
}

// ---------------------------------------------------------------------------------------------------------
// map, inverse

struct PointsArgs {
  std::string stack;
  std::string points;
};

void run_map(const PointsArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  kernel::PointsN3<double> pts = read_input_points(a.points);
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  stack.map(pts.data(), pts.data(), n);
  print_points(pts.data(), n);
}

void run_inverse(const PointsArgs& a) {
  const kernel::DeformationStack stack = io::read_stack(a.stack);
  const kernel::PointsN3<double> pts = read_input_points(a.points);
  const std::size_t n = static_cast<std::size_t>(pts.rows());
  kernel::PointsN3<double> out(pts.rows(), 3);
  std::vector<kernel::InverseStatus> status(n);
  stack.inverse(pts.data(), out.data(), status.data(), n);
  std::vector<bool> ok(n);
  std::size_t no_preimage = 0, failed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ok[i] = status[i] == kernel::InverseStatus::Converged || status[i] == kernel::InverseStatus::Identity;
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
    cmd->callback([args] { run_lattice_init(*args); });
  }
  {
    auto args = std::make_shared<CheckArgs>();
    CLI::App* cmd = app.add_subcommand("check", "Validity certificate of a stack (exit 0 valid, 3 otherwise)");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("--solid", args->solid, "Also check that this solid lies strictly inside each global stage's box");
    cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
    add_grid_option(cmd, args->grid);
    cmd->callback([args] { run_check(*args); });
  }
  {
    auto args = std::make_shared<PointsArgs>();
    CLI::App* cmd = app.add_subcommand("map", "Forward map: points (x y z per line) from POINTS or stdin to stdout");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("POINTS", args->points, "Points file (stdin when absent or -)");
    cmd->callback([args] { run_map(*args); });
  }
  {
    auto args = std::make_shared<PointsArgs>();
    CLI::App* cmd = app.add_subcommand("inverse", "Inverse map; a point without preimage prints nan nan nan");
    cmd->add_option("STACK", args->stack, "Stack file (JSON)")->required();
    cmd->add_option("POINTS", args->points, "Points file (stdin when absent or -)");
    cmd->callback([args] { run_inverse(*args); });
  }
}

const Registrar kRegistrar(10, add_commands);

}  // namespace
}  // namespace ffd::cli
