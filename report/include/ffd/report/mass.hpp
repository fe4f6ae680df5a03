// The mass report: one schema (docs/cli.md "Mass report"), written by one function for `ffd mass` and the demo's
// mass.json.
#pragma once

#include "ffd/report/json.hpp"

#include "ffd/solids/core/solid.hpp"

#include <string>

namespace ffd::report {

/// {"volume", "mass", "centroid", "inertia", "principal_moments", "principal_axes", "error_estimate", "method",
/// "density"}: callers add what they know of the input (file, kind, stack, units).
Json mass_json(const solids::MassProperties& p);

/// The same for people, one quantity per line with its unit (`units`: the model unit, "mm" by default), indented under
/// the caller's headline; the inertia convention stated, and for an exact method on a mesh that it is exact for the
/// tessellation (the true deformed image of these triangles).
std::string mass_text(const solids::MassProperties& p, const std::string& units = "mm");

}  // namespace ffd::report
