// Stack files (docs/stack-format.md, version 1): reader and writer.
//
// Reading is two steps. First io/json parses the text into a document that knows the line of every value and
// key (ffd/io/json/positioned.hpp), refusing duplicate keys, numbers that overflow a double and nesting deeper
// than kStackMaxNesting. Then the document is checked field by field against the format page, and every
// message names the field with its index path ("stages[1].displacements[5][2]") and the line of the value.
//
// Writing emits each number with nlohmann's dump, whose double formatting is shortest round-trip (Grisu2
// with exact fallback): parse(dump(x)) == x bit for bit. The layout (one control point per line) is written by
// hand so a file stays readable and diffable.
#include "ffd/io/stack/file.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"
#include "ffd/io/json/positioned.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace ffd::io {
namespace {

using json = nlohmann::ordered_json;
using kernel::Degree;
using kernel::Mat3;
using kernel::Vec3;

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}
std::string child_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

// ---------------------------------------------------------------------------------------------------------
// Field-by-field checks.

std::string degree_string(const Degree& d) {
  return "[" + std::to_string(d[0]) + "," + std::to_string(d[1]) + "," + std::to_string(d[2]) + "]";
}

std::string type_name(const json& v) {
  if (v.is_number_integer()) return "an integer";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  if (v.is_boolean()) return "a boolean";
  return "null";
}

class StackReader {
 public:
  StackReader(const std::string& source, const PositionedJson& doc) : source_(source), doc_(doc) {}

  kernel::DeformationStack read() {
    const json& root = doc_.root();
    if (!root.is_object()) fail(root, "the top level must be a JSON object (an ffd-stack file), not " + type_name(root));

    // format and version first: a newer file should say "unsupported version", not "unknown field".
    const json& format = require(root, "", "format", " (expected \"" + std::string(kStackFormatName) + "\")");
    if (!format.is_string() || format.get<std::string>() != kStackFormatName) {
      fail(format, "format is " + (format.is_string() ? "\"" + format.get<std::string>() + "\"" : type_name(format)) +
                         ", expected \"" + kStackFormatName + "\"");
    }
    const json& version = require(root, "", "version", " (expected " + std::to_string(kStackFormatVersion) + ")");
    if (!version.is_number_integer()) {
      fail(version, "version must be an integer (this reader knows version " + std::to_string(kStackFormatVersion) +
                          "), not " + type_name(version));
    }
    if (version.get<long long>() != kStackFormatVersion) {
      fail(version, "version " + std::to_string(version.get<long long>()) + " is not supported (this reader knows version " +
                          std::to_string(kStackFormatVersion) + ")");
    }
    allow_only(root, "", {"format", "version", "units", "stages"});

    kernel::DeformationStack stack;
    if (root.contains("units")) stack.set_units(string(root.at("units"), "units"));

    const json& stages = require(root, "", "stages", " (an array of stages)");
    if (!stages.is_array()) fail(stages, "stages must be an array, not " + type_name(stages));
    if (stages.size() > kStackMaxStages) {
      fail(stages, "stages has " + std::to_string(stages.size()) + " entries, more than the reader's limit of " +
                         std::to_string(kStackMaxStages));
    }
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const std::string path = child_path("stages", i);
      const json& stage = stages[i];
      if (!stage.is_object()) fail(stage, path + " must be an object, not " + type_name(stage));
      const json& type_json = require(stage, path, "type", " (the stage type, e.g. \"bernstein\")");
      const std::string type = string(type_json, child_path(path, "type"));
      if (type == "bernstein") {
        stack.push_back(read_bernstein(stage, path));
      } else {
        fail(type_json,
             path + ".type \"" + type + "\" is not a stage type this reader knows (it knows: bernstein)");
      }
    }
    return stack;
  }

 private:
  /// Refuses the file with `message` on the line of `at` (a value of the document).
  [[noreturn]] void fail(const json& at, const std::string& message) const {
    throw ParseError(source_, message, doc_.line(at));
  }
  /// Refuses the file with `message` on the line of the key of the member whose value is `member`.
  [[noreturn]] void fail_key(const json& member, const std::string& message) const {
    throw ParseError(source_, message, doc_.key_line(member));
  }

  const json& require(const json& object, const std::string& path, const char* key, const std::string& hint) const {
    const auto it = object.find(key);
    if (it == object.end()) fail(object, "missing field " + child_path(path, key) + hint);
    return *it;
  }

  void allow_only(const json& object, const std::string& path, std::initializer_list<const char*> keys) const {
    // Of several unknown fields, the first in key order is named (the order of nlohmann::json's std::map,
    // which this reader used before the document kept document order).
    auto unknown = object.end();
    for (auto it = object.begin(); it != object.end(); ++it) {
      if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) &&
          (unknown == object.end() || it.key() < unknown.key())) {
        unknown = it;
      }
    }
    if (unknown != object.end()) {
      std::string known;
      for (const char* k : keys) known += (known.empty() ? "" : ", ") + std::string(k);
      const std::string field = child_path(path, unknown.key());
      fail_key(unknown.value(), "unknown field " + field + " (allowed here: " + known + ")");
    }
  }

  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(v, path + " must be a string, not " + type_name(v));
    return v.get<std::string>();
  }

  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(v, path + " must be a number, not " + type_name(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(v, path + " is not a finite number");
    return x;
  }

  Vec3 vec3(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(v, path + " must be an array of 3 numbers [x, y, z], not " + type_name(v));
    if (v.size() != 3) fail(v, path + " has " + std::to_string(v.size()) + " entries, expected 3 ([x, y, z])");
    return Vec3(number(v[0], child_path(path, 0)), number(v[1], child_path(path, 1)), number(v[2], child_path(path, 2)));
  }

  int degree_entry(const json& v, const std::string& path) const {
    if (!v.is_number_integer()) fail(v, path + " must be an integer, not " + type_name(v));
    const long long d = v.get<long long>();
    if (d < 1 || d > kernel::kMaxDegree) {
      fail(v, path + " is " + std::to_string(d) + ", must be between 1 and " + std::to_string(kernel::kMaxDegree));
    }
    return static_cast<int>(d);
  }

  std::unique_ptr<kernel::Stage> read_bernstein(const json& stage, const std::string& path) const {
    allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "control_points", "displacements"});
    std::string name;
    if (stage.contains("name")) name = string(stage.at("name"), child_path(path, "name"));

    const std::string origin_path = child_path(path, "origin");
    const Vec3 origin = vec3(require(stage, path, "origin", " (the box corner X0)"), origin_path);

    const std::string axes_path = child_path(path, "axes");
    const json& axes_json = require(stage, path, "axes", " (the edge vectors [S, T, U])");
    if (!axes_json.is_array()) fail(axes_json, axes_path + " must be an array of 3 edge vectors [S, T, U], not " + type_name(axes_json));
    if (axes_json.size() != 3) {
      fail(axes_json, axes_path + " has " + std::to_string(axes_json.size()) + " entries, expected 3 ([S, T, U])");
    }
    Mat3 axes;
    for (int c = 0; c < 3; ++c) axes.col(c) = vec3(axes_json[c], child_path(axes_path, c));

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
      fail(axes_json, msg.str());
    }

    const std::string degree_path = child_path(path, "degree");
    const json& degree_json = require(stage, path, "degree", " ([l, m, n])");
    if (!degree_json.is_array()) fail(degree_json, degree_path + " must be an array of 3 integers [l, m, n], not " + type_name(degree_json));
    if (degree_json.size() != 3) {
      fail(degree_json, degree_path + " has " + std::to_string(degree_json.size()) + " entries, expected 3 ([l, m, n])");
    }
    Degree degree{};
    for (int c = 0; c < 3; ++c) degree[c] = degree_entry(degree_json[c], child_path(degree_path, c));

    const bool has_points = stage.contains("control_points");
    const bool has_displacements = stage.contains("displacements");
    if (has_points == has_displacements) {
      fail(stage, path + (has_points ? " has both control_points and displacements" : " has neither control_points nor displacements") +
                     "; give exactly one");
    }
    const char* key = has_points ? "control_points" : "displacements";
    const std::string points_path = child_path(path, key);
    const json& points_json = stage.at(key);
    const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
    if (!points_json.is_array()) fail(points_json, points_path + " must be an array of [x, y, z] triples, not " + type_name(points_json));
    if (points_json.size() != expected) {
      fail(points_json, points_path + " has " + std::to_string(points_json.size()) + " entries, expected " +
                            std::to_string(expected) + " for degree " + degree_string(degree));
    }

    try {
      kernel::BernsteinLattice rest(*frame, degree);
      std::vector<Vec3> points(expected);
      for (int i = 0; i <= degree[0]; ++i) {
        for (int j = 0; j <= degree[1]; ++j) {
          for (int k = 0; k <= degree[2]; ++k) {
            const int idx = rest.index(i, j, k);
            const Vec3 v = vec3(points_json[idx], child_path(points_path, static_cast<std::size_t>(idx)));
            points[idx] = has_points ? v : Vec3(rest.rest_position(i, j, k) + v);
          }
        }
      }
      kernel::BernsteinLattice lattice(*frame, degree, std::move(points));
      return std::make_unique<kernel::BernsteinStage>(std::move(lattice), std::move(name));
    } catch (const kernel::InvalidArgument& e) {
      // What the kernel still refuses after the checks above (e.g. a displacement that overflows on adding
      // the rest position): its message names the control point.
      fail(points_json, path + ": " + e.what());
    }
  }

  const std::string& source_;
  const PositionedJson& doc_;
};

// ---------------------------------------------------------------------------------------------------------
// Writer.

void append_number(std::string& out, double v) { out += json(v).dump(); }

/// A JSON string literal; bytes that are not UTF-8 become U+FFFD rather than making dump throw.
std::string quoted(const std::string& s) { return json(s).dump(-1, ' ', false, json::error_handler_t::replace); }

void append_vec3(std::string& out, const Vec3& v) {
  out += '[';
  append_number(out, v.x());
  out += ", ";
  append_number(out, v.y());
  out += ", ";
  append_number(out, v.z());
  out += ']';
}

}  // namespace

kernel::DeformationStack parse_stack(const std::string& text, const std::string& source_name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ParseError(source_name, "empty file (expected an ffd-stack JSON object)", 1);
  const PositionedJson doc(text, source_name, static_cast<std::size_t>(kStackMaxNesting),
                           "the JSON nests deeper than " + std::to_string(kStackMaxNesting) +
                               " levels (the reader's limit; an ffd-stack file needs 4)");
  return StackReader(source_name, doc).read();
}

kernel::DeformationStack read_stack(const std::string& path) { return parse_stack(read_text_file(path), path); }

std::string stack_to_json(const kernel::DeformationStack& stack) {
  std::string out;
  out += "{\n  \"format\": " + quoted(kStackFormatName) + ",\n";
  out += "  \"version\": " + std::to_string(kStackFormatVersion) + ",\n";
  out += "  \"units\": " + quoted(stack.units()) + ",\n";
  out += "  \"stages\": [";
  for (std::size_t s = 0; s < stack.size(); ++s) {
    const kernel::Stage& stage = stack.stage(s);
    const auto* bernstein = dynamic_cast<const kernel::BernsteinStage*>(&stage);
    if (bernstein == nullptr) {
      throw kernel::InvalidArgument("stage " + std::to_string(s) + " has type \"" + std::string(stage.type()) +
                                    "\", which the stack writer does not know");
    }
    const kernel::BernsteinLattice& lattice = bernstein->lattice();
    const kernel::Frame& frame = lattice.frame();
    const Degree& d = lattice.degree();
    out += s == 0 ? "\n" : ",\n";
    out += "    {\n      \"type\": \"bernstein\",\n";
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
  }
  out += stack.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

void write_stack(const kernel::DeformationStack& stack, const std::string& path) {
  const std::string text = stack_to_json(stack);
  write_file_atomically(path, [&](std::ostream& out) { out << text; }, false);
}

}  // namespace ffd::io
