#include "ffd/report/json.hpp"

#include <cstdio>
#include <cstdlib>

namespace ffd::report {

std::string point_text(const kernel::Vec3& p) {
  return "(" + format_double(p.x()) + ", " + format_double(p.y()) + ", " + format_double(p.z()) + ")";
}

Json report_head(const std::string& command, const std::string& input, const std::string& stack, const std::string& units) {
  Json j;
  j["command"] = command;
  j["input"] = path_json(input);
  j["stack"] = path_json(stack);
  j["units"] = units.empty() ? "mm" : units;
  return j;
}

Json error_json(int code, const std::string& message, const std::string& file, long line) {
  static const char* const kKinds[] = {"ok", "invalid_input", "usage", "invalid_result"};
  Json e;
  e["code"] = code;
  e["kind"] = code >= 0 && code <= 3 ? kKinds[code] : "error";
  e["file"] = path_json(file);
  e["line"] = line > 0 ? Json(line) : Json(nullptr);
  e["message"] = message;
  Json j;
  j["error"] = std::move(e);
  return j;
}

std::string format_double(double v) {
  char buf[64];
  // Shortest of %.15g/%.16g/%.17g that round-trips.
  for (int p = 15; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace ffd::report
