// The shared fields of the procedural stages in a stack file (axial_fields.hpp, docs/stack-format.md "Procedural
// stages"). The decisions (zero or parallel directions, an empty range) are the kernel's (kernel/src/axial.cpp); the
// checks here come first so that each message names the field and its line.
#include "axial_fields.hpp"

#include <cmath>
#include <sstream>

namespace ffd::io::detail {

namespace {

std::string number_text(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

std::string vec_text(const kernel::Vec3& v) {
  std::string s;
  append_vec3(s, v);
  return s;
}

}  // namespace

double positive_number(const json& v, const std::string& path, const StackFields& fields, const char* what) {
  const double x = fields.number(v, path);
  if (!(x > 0.0)) fields.fail(v, path + " is " + number_text(x) + ", must be > 0 (" + what + ")");
  return x;
}

AxialFields read_axial_fields(const json& stage, const std::string& path, const StackFields& fields) {
  AxialFields out;
  if (stage.contains("name")) out.name = fields.string(stage.at("name"), child_path(path, "name"));

  const std::string origin_path = child_path(path, "origin"), axis_path = child_path(path, "axis"),
                    toward_path = child_path(path, "toward");
  const kernel::Vec3 origin =
      fields.vec3(fields.require(stage, path, "origin", " (a point on the deformation axis)"), origin_path);
  const json& axis_json = fields.require(stage, path, "axis", " (the direction of the deformation axis)");
  const kernel::Vec3 axis = fields.vec3(axis_json, axis_path);
  const json& toward_json = fields.require(stage, path, "toward", " (a direction across the axis: d, and the bend's side)");
  const kernel::Vec3 toward = fields.vec3(toward_json, toward_path);
  const double na = axis.stableNorm(), nt = toward.stableNorm();
  if (!(na > 0.0)) fields.fail(axis_json, axis_path + " is the zero vector (it must give the axis' direction)");
  if (!(nt > 0.0)) fields.fail(toward_json, toward_path + " is the zero vector (it must give a direction across the axis)");
  if (std::isfinite(na) && std::isfinite(nt)) {
    const double sine = (axis / na).cross(toward / nt).norm();
    if (!(sine >= kernel::AxialFrame::kParallel)) {
      std::ostringstream msg;
      msg.precision(3);
      msg << toward_path << " " << vec_text(toward) << " is parallel to " << axis_path << " " << vec_text(axis)
          << " (|sin| of their angle is " << sine << ", below " << kernel::AxialFrame::kParallel
          << "); toward must give a direction across the axis";
      fields.fail(toward_json, msg.str());
    }
  }
  try {
    out.frame.emplace(origin, axis, toward);
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above (a length beyond a double): its message.
    fields.fail(axis_json, path + ": " + e.what());
  }

  const std::string range_path = child_path(path, "range");
  const json& range = fields.require(stage, path, "range", " ([a, b], the trim planes along the axis)");
  if (!range.is_array()) fields.fail(range, range_path + " must be an array of 2 numbers [a, b], not " + type_name(range));
  if (range.size() != 2) {
    fields.fail(range, range_path + " has " + std::to_string(range.size()) + " entries, expected 2 ([a, b])");
  }
  const double a = fields.number(range[0], child_path(range_path, 0)), b = fields.number(range[1], child_path(range_path, 1));
  if (!(a < b)) {
    fields.fail(range, range_path + " is [" + number_text(a) + ", " + number_text(b) +
                           "]: it needs a < b (the trim planes a <= z <= b along the axis)");
  }
  if (!(std::abs(a) <= kernel::TrimProfile::kMaxCoordinate && std::abs(b) <= kernel::TrimProfile::kMaxCoordinate)) {
    fields.fail(range, range_path + " is [" + number_text(a) + ", " + number_text(b) + "]: beyond ±" +
                           number_text(kernel::TrimProfile::kMaxCoordinate) + ", the reader's limit");
  }

  kernel::ProfileKind kind = kernel::ProfileKind::Linear;
  if (stage.contains("profile")) {
    const std::string profile_path = child_path(path, "profile");
    const json& profile = stage.at("profile");
    const std::string p = fields.string(profile, profile_path);
    if (p == "smooth") {
      kind = kernel::ProfileKind::Smooth;
    } else if (p != "linear") {
      fields.fail(profile, profile_path + " " + quoted(p) + " is not a profile (expected \"linear\" or \"smooth\")");
    }
  }
  try {
    out.profile.emplace(a, b, kind);
  } catch (const kernel::InvalidArgument& e) {
    fields.fail(range, range_path + ": " + e.what());
  }
  return out;
}

std::string write_axial_fields(std::string_view type, const std::string& name, const kernel::AxialFrame& frame,
                               const kernel::TrimProfile& profile) {
  std::string out = "    {\n      \"type\": " + quoted(std::string(type)) + ",\n";
  if (!name.empty()) out += "      \"name\": " + quoted(name) + ",\n";
  out += "      \"origin\": ";
  append_vec3(out, frame.origin());
  out += ",\n      \"axis\": ";
  append_vec3(out, frame.given_axis());
  out += ",\n      \"toward\": ";
  append_vec3(out, frame.given_toward());
  out += ",\n      \"range\": [";
  append_number(out, profile.a());
  out += ", ";
  append_number(out, profile.b());
  out += "],\n      \"profile\": " + quoted(std::string(kernel::to_string(profile.kind()))) + ",\n";
  return out;
}

}  // namespace ffd::io::detail
