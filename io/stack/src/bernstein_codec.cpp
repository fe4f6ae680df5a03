// The "bernstein" stage of a stack file (docs/stack-format.md): a Sederberg-Parry lattice, read from `origin`,
// `axes`, `degree` and `control_points` or `displacements`, written with `control_points`.
#include "codec.hpp"

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace ffd::io::detail {
namespace {

using kernel::Degree;
using kernel::Mat3;
using kernel::Vec3;

std::string degree_string(const Degree& d) {
  return "[" + std::to_string(d[0]) + "," + std::to_string(d[1]) + "," + std::to_string(d[2]) + "]";
}

int degree_entry(const json& v, const std::string& path, const StackFields& fields) {
  if (!v.is_number_integer()) fields.fail(v, path + " must be an integer, not " + type_name(v));
  const long long d = v.get<long long>();
  if (d < 1 || d > kernel::kMaxDegree) {
    fields.fail(v, path + " is " + std::to_string(d) + ", must be between 1 and " + std::to_string(kernel::kMaxDegree));
  }
  return static_cast<int>(d);
}

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "control_points", "displacements"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));

  const std::string origin_path = child_path(path, "origin");
  const Vec3 origin = fields.vec3(fields.require(stage, path, "origin", " (the box corner X0)"), origin_path);

  const std::string axes_path = child_path(path, "axes");
  const json& axes_json = fields.require(stage, path, "axes", " (the edge vectors [S, T, U])");
  if (!axes_json.is_array()) {
    fields.fail(axes_json, axes_path + " must be an array of 3 edge vectors [S, T, U], not " + type_name(axes_json));
  }
  if (axes_json.size() != 3) {
    fields.fail(axes_json, axes_path + " has " + std::to_string(axes_json.size()) + " entries, expected 3 ([S, T, U])");
  }
  Mat3 axes;
  for (int c = 0; c < 3; ++c) axes.col(c) = fields.vec3(axes_json[c], child_path(axes_path, c));

  std::optional<kernel::Frame> frame;
  try {
    frame.emplace(origin, axes);
  } catch (const kernel::InvalidArgument&) {
    // The decision is kernel::Frame's; the message gives the two quantities it compares.
    const double volume = std::abs(axes.determinant());
    const double scale = axes.col(0).norm() * axes.col(1).norm() * axes.col(2).norm();
    std::ostringstream msg;
    msg.precision(3);
    msg << path << " has a degenerate frame: |det [S T U]| = " << volume << " is tiny relative to |S||T||U| = " << scale
        << " (the axes must span a parallelepiped of non-zero volume)";
    fields.fail(axes_json, msg.str());
  }

  const std::string degree_path = child_path(path, "degree");
  const json& degree_json = fields.require(stage, path, "degree", " ([l, m, n])");
  if (!degree_json.is_array()) {
    fields.fail(degree_json, degree_path + " must be an array of 3 integers [l, m, n], not " + type_name(degree_json));
  }
  if (degree_json.size() != 3) {
    fields.fail(degree_json,
                degree_path + " has " + std::to_string(degree_json.size()) + " entries, expected 3 ([l, m, n])");
  }
  Degree degree{};
  for (int c = 0; c < 3; ++c) degree[c] = degree_entry(degree_json[c], child_path(degree_path, c), fields);

  const bool has_points = stage.contains("control_points");
  const bool has_displacements = stage.contains("displacements");
  if (has_points == has_displacements) {
    fields.fail(stage, path + (has_points ? " has both control_points and displacements"
                                          : " has neither control_points nor displacements") +
                           "; give exactly one");
  }
  const char* key = has_points ? "control_points" : "displacements";
  const std::string points_path = child_path(path, key);
  const json& points_json = stage.at(key);
  const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  if (!points_json.is_array()) {
    fields.fail(points_json, points_path + " must be an array of [x, y, z] triples, not " + type_name(points_json));
  }
  if (points_json.size() != expected) {
    fields.fail(points_json, points_path + " has " + std::to_string(points_json.size()) + " entries, expected " +
                                 std::to_string(expected) + " for degree " + degree_string(degree));
  }

  try {
    kernel::BernsteinLattice rest(*frame, degree);
    std::vector<Vec3> points(expected);
    for (int i = 0; i <= degree[0]; ++i) {
      for (int j = 0; j <= degree[1]; ++j) {
        for (int k = 0; k <= degree[2]; ++k) {
          const int idx = rest.index(i, j, k);
          const Vec3 v = fields.vec3(points_json[idx], child_path(points_path, static_cast<std::size_t>(idx)));
          points[idx] = has_points ? v : Vec3(rest.rest_position(i, j, k) + v);
        }
      }
    }
    kernel::BernsteinLattice lattice(*frame, degree, std::move(points));
    return std::make_unique<kernel::BernsteinStage>(std::move(lattice), std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above (e.g. a displacement that overflows on adding
    // the rest position): its message names the control point.
    fields.fail(points_json, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto* bernstein = dynamic_cast<const kernel::BernsteinStage*>(&stage);
  if (bernstein == nullptr) {
    throw kernel::InvalidArgument("the bernstein stack codec was given a stage of type \"" + std::string(stage.type()) +
                                  "\" that is not a kernel::BernsteinStage");
  }
  const kernel::BernsteinLattice& lattice = bernstein->lattice();
  const kernel::Frame& frame = lattice.frame();
  const Degree& d = lattice.degree();
  std::string out = "    {\n      \"type\": \"bernstein\",\n";
  if (!stage.name().empty()) out += "      \"name\": " + quoted(stage.name()) + ",\n";
  out += "      \"origin\": ";
  append_vec3(out, frame.origin());
  out += ",\n      \"axes\": [";
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ", ";
    append_vec3(out, frame.axes().col(c));
  }
  out += "],\n      \"degree\": [" + std::to_string(d[0]) + ", " + std::to_string(d[1]) + ", " + std::to_string(d[2]) + "],\n";
  out += "      \"control_points\": [";
  const std::vector<Vec3>& points = lattice.control_points();
  for (std::size_t p = 0; p < points.size(); ++p) {
    out += p == 0 ? "\n        " : ",\n        ";
    append_vec3(out, points[p]);
  }
  out += "\n      ]\n    }";
  return out;
}

}  // namespace

StageCodec bernstein_codec() { return {"bernstein", read, write}; }

}  // namespace ffd::io::detail
