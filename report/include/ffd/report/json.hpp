// The small pieces every report of the `ffd` program is written with (docs/cli.md "Reports"). The reports are a
// library (ffd_report) that the program and the Python module share, so both print the same objects.
#pragma once

#include "ffd/kernel/types.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace ffd::report {

using Json = nlohmann::ordered_json;

/// JSON has no infinities or NaN: a bound that was not proven (-inf), a minimum never seen (+inf) or a value
/// that could not be computed prints as null.
inline Json number_json(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// [x, y, z], each as number_json.
inline Json vec_json(const kernel::Vec3& v) { return Json::array({number_json(v.x()), number_json(v.y()), number_json(v.z())}); }

/// "(x, y, z)" with full round-trip precision, for text reports.
std::string point_text(const kernel::Vec3& p);

/// The fields every --json report starts with, the same everywhere (docs/cli.md "Reports"): `command` (as typed,
/// e.g. "lattice drag"), `input` (the first file the command reads: SOLID, IN, STACK or POINTS; null for stdin),
/// `stack` (STACK, null without one) and `units` (the stack's, else the implicit file's, else "mm").
Json report_head(const std::string& command, const std::string& input, const std::string& stack, const std::string& units);

/// A string, or null when empty.
inline Json path_json(const std::string& path) { return path.empty() || path == "-" ? Json(nullptr) : Json(path); }

/// The error object printed on stdout when a command run with --json fails (docs/cli.md "Reports"):
/// {"error": {"code", "kind", "file", "line", "message"}}, `file` and `line` null when unknown.
Json error_json(int code, const std::string& message, const std::string& file, long line);

/// Formats a double with full round-trip precision (17 significant digits, shortest form that round-trips).
std::string format_double(double v);

}  // namespace ffd::report
