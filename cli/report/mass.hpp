// The mass report: one schema (docs/cli.md "Mass report"), written by one function for `ffd mass` and the demo's
// mass.json.
#pragma once

#include "report/json.hpp"

#include "ffd/solids/core/solid.hpp"

#include <string>

namespace ffd::cli {

/// {"volume", "mass", "centroid", "inertia", "principal_moments", "principal_axes", "error_estimate", "method",
/// "density"}: callers add what they know of the input (file, kind, stack, units).
Json mass_json(const solids::MassProperties& p);

/// The same for people, one quantity per line, indented under the caller's headline.
std::string mass_text(const solids::MassProperties& p);

}  // namespace ffd::cli
