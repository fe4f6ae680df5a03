// The edit report: one schema (docs/cli.md "Edit report") for `ffd lattice drag` and `ffd lattice preserve-volume`.
#pragma once

#include "ffd/report/json.hpp"

#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/solids/core/validity.hpp"

#include <optional>
#include <string>

namespace ffd::report {

/// What the command did with the edit: the fraction of the move written (nullopt: nothing written), and the
/// figures of what was written (or would have been).
struct EditOutcome {
  std::string command;  ///< "drag" or "preserve-volume"
  std::string stack_path, solid_path, output_path;
  std::size_t pairs = 0;
  double diameter = 1.0;  ///< the stage's diameter: the scale of residual_max_relative
  std::optional<double> t_written;
  double residual_max = 0.0;
  std::optional<double> volume_after;
  /// The final verdict: the path's when it did not allow a write, else the certificate of the written stack.
  kernel::Verdict verdict = kernel::Verdict::Undecided;
  /// The certificate of the stack as written (when one was certified).
  std::optional<solids::SolidValidity> validity;
};

/// {"stage", "residual_max", "change_norm", "volume_before", "volume_after", "t_star", "verdict", ...}.
Json edit_json(const kernel::EditResult& result, const EditOutcome& outcome, const kernel::DeformationStack& written);

/// The report of `lattice init` and `lattice fit --json`: the common head, `output`, and per stage its type, origin,
/// axes and degree.
Json lattice_report_json(const std::string& command, const std::string& input, const std::string& output,
                         const kernel::DeformationStack& stack);

/// The same for people.
std::string edit_text(const kernel::EditResult& result, const EditOutcome& outcome);

}  // namespace ffd::report
