// The small pieces every report of the `ffd` program is written with (docs/cli.md "Reports").
#pragma once

#include "ffd/kernel/types.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace ffd::cli {

using Json = nlohmann::ordered_json;

/// JSON has no infinities or NaN: a bound that was not proven (-inf), a minimum never seen (+inf) or a value
/// that could not be computed prints as null.
inline Json number_json(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// [x, y, z], each as number_json.
inline Json vec_json(const kernel::Vec3& v) { return Json::array({number_json(v.x()), number_json(v.y()), number_json(v.z())}); }

/// "(x, y, z)" with full round-trip precision, for text reports.
std::string point_text(const kernel::Vec3& p);

}  // namespace ffd::cli
