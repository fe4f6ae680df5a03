// The certificate report: one schema (docs/cli.md "Certificate report"), written by one function for `ffd check`
// and the demo's certificate.json, from the one verdict of solids::certify_for.
#pragma once

#include "ffd/report/json.hpp"

#include "ffd/kernel/stack.hpp"
#include "ffd/solids/core/validity.hpp"

#include <string>

namespace ffd::report {

/// {"verdict", "stack", "solid"?, "stages": [...]}: `stack_path` and `solid_path` are the files named (empty:
/// left out; the demo's stack is built in code).
Json certificate_json(const kernel::DeformationStack& stack, const solids::SolidValidity& validity,
                      const std::string& stack_path, const std::string& solid_path);

/// The same for people: a headline, then a few lines per stage.
std::string certificate_text(const kernel::DeformationStack& stack, const solids::SolidValidity& validity,
                             const std::string& stack_path, const std::string& solid_path);

}  // namespace ffd::report
