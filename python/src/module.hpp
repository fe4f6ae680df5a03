// What the Python module's files share (python/CMakeLists.txt): the Stack object, the errors and their Python
// classes, reports as dicts, and the solid argument (a file path or (V, F) arrays).
//
// Errors carry the messages of the `ffd` program (docs/cli.md "Exit codes"; the stderr line without its "ffd: "):
// what the program exits 1 for raises ffd.InvalidInput (a ValueError), exit 3 ffd.InvalidResult; both are
// ffd.Error with `code`, `kind`, `file`, `line` and, where the program prints a report with the failure, `report`.
#pragma once

#include "arrays.hpp"

#include "ffd/kernel/stack.hpp"
#include "ffd/report/json.hpp"
#include "ffd/solids/core/solid.hpp"

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace ffd::python {

/// A stack as Python sees it: an immutable snapshot that every edit replaces (copy on write), so a map running with
/// the GIL released keeps its own reference while another thread edits.
struct PyStack {
  std::shared_ptr<const kernel::DeformationStack> stack = std::make_shared<kernel::DeformationStack>();
  /// The file it was loaded from or last saved to ("" when built in code): reports name it as the CLI does.
  std::string path;

  /// For messages: the path, or "stack".
  std::string label() const { return path.empty() ? std::string("stack") : path; }
};

/// A failure with the exit code the program would give (1 invalid input, 2 usage, 3 invalid result) and its
/// message; translated to ffd.InvalidInput / ffd.InvalidResult (module.cpp).
class Failure : public std::runtime_error {
 public:
  Failure(int code, const std::string& message, std::optional<report::Json> report = std::nullopt)
      : std::runtime_error(message), code_(code), report_(std::move(report)) {}
  int code() const { return code_; }
  const std::optional<report::Json>& report() const { return report_; }

 private:
  int code_;
  std::optional<report::Json> report_;
};

/// A report object as a Python dict (lists, floats, None for null): the very numbers `--json` prints.
py::object to_python(const report::Json& j);

/// A solid argument: a path (str or os.PathLike) read as the program reads SOLID, or a tuple (V, F) of an (N, 3)
/// float64 vertex array and an (M, 3) integer face array, repaired and checked as a mesh file is.
struct SolidArg {
  std::unique_ptr<solids::Solid> solid;
  std::string path;  ///< "" for arrays
  /// For messages: the path, or "solid (V, F)".
  std::string label() const { return path.empty() ? std::string("solid (V, F)") : path; }
};
SolidArg solid_arg(py::handle obj, const std::string& what);

/// The stack argument of a function: a Stack, or a path to a stack file; None gives an empty stack.
PyStack stack_arg(py::handle obj, const std::string& what);

/// `stage` (None: the stack's only lattice stage) as the index of a lattice stage; messages as `ffd lattice` gives
/// them (IndexError, ValueError).
std::size_t lattice_stage(const PyStack& s, py::object stage);

void register_stack(py::module_& m);
void register_solids(py::module_& m);

}  // namespace ffd::python
