// The "blend" stage of a stack file (docs/stack-format.md "blend"): lattice blend shapes. The base lattice is read
// from `origin`, `axes`, `degree` and `control_points` or `displacements` as for "bernstein"; then `shapes` (each a
// `displacements` net of the same size), `weights` (one per shape) and the optional `weight_box` (one [lo, hi] per
// shape) that `ffd check` certifies as a whole. Written with the base's `control_points`.
#include "codec.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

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

// The frame and degree, with the bernstein codec's messages (bernstein_codec.cpp).
kernel::Frame read_frame(const json& stage, const std::string& path, const StackFields& fields) {
  const Vec3 origin = fields.vec3(fields.require(stage, path, "origin", " (the box corner X0)"), child_path(path, "origin"));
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
  try {
    return kernel::Frame(origin, axes);
  } catch (const kernel::InvalidArgument&) {
    const double volume = std::abs(axes.determinant());
    const double scale = axes.col(0).norm() * axes.col(1).norm() * axes.col(2).norm();
    std::ostringstream msg;
    msg.precision(3);
    msg << path << " has a degenerate frame: |det [S T U]| = " << volume << " is tiny relative to |S||T||U| = " << scale
        << " (the axes must span a parallelepiped of non-zero volume)";
    fields.fail(axes_json, msg.str());
  }
}

Degree read_degree(const json& stage, const std::string& path, const StackFields& fields) {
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
  return degree;
}

// An array of (l+1)(m+1)(n+1) [x, y, z] triples at `path`.
std::vector<Vec3> read_net(const json& v, const std::string& path, const Degree& degree, const StackFields& fields) {
  const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  if (!v.is_array()) fields.fail(v, path + " must be an array of [x, y, z] triples, not " + type_name(v));
  if (v.size() != expected) {
    fields.fail(v, path + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(expected) +
                       " for degree " + degree_string(degree));
  }
  std::vector<Vec3> net(expected);
  for (std::size_t p = 0; p < expected; ++p) net[p] = fields.vec3(v[p], child_path(path, p));
  return net;
}

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "control_points", "displacements",
                                  "shapes", "weights", "weight_box"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));
  const kernel::Frame frame = read_frame(stage, path, fields);
  const Degree degree = read_degree(stage, path, fields);

  const bool has_points = stage.contains("control_points");
  if (has_points == stage.contains("displacements")) {
    fields.fail(stage, path + (has_points ? " has both control_points and displacements"
                                          : " has neither control_points nor displacements") +
                           "; give exactly one (the base lattice)");
  }
  const char* key = has_points ? "control_points" : "displacements";
  const json& base_json = stage.at(key);
  std::vector<Vec3> points = read_net(base_json, child_path(path, key), degree, fields);

  const std::string shapes_path = child_path(path, "shapes");
  const json& shapes_json =
      fields.require(stage, path, "shapes", " (the blend shapes: [{\"name\": ..., \"displacements\": [...]}, ...])");
  if (!shapes_json.is_array()) {
    fields.fail(shapes_json, shapes_path + " must be an array of shape objects, not " + type_name(shapes_json));
  }
  std::vector<kernel::BlendShape> shapes;
  for (std::size_t s = 0; s < shapes_json.size(); ++s) {
    const json& shape = shapes_json[s];
    const std::string shape_path = child_path(shapes_path, s);
    if (!shape.is_object()) {
      fields.fail(shape, shape_path + " must be an object {\"name\": ..., \"displacements\": [...]}, not " +
                             type_name(shape));
    }
    fields.allow_only(shape, shape_path, {"name", "displacements"});
    kernel::BlendShape bs;
    if (shape.contains("name")) bs.name = fields.string(shape.at("name"), child_path(shape_path, "name"));
    bs.displacements = read_net(fields.require(shape, shape_path, "displacements", " (one [dx, dy, dz] per control point)"),
                                child_path(shape_path, "displacements"), degree, fields);
    shapes.push_back(std::move(bs));
  }

  const std::string weights_path = child_path(path, "weights");
  const json& weights_json = fields.require(stage, path, "weights", " (one weight per shape)");
  if (!weights_json.is_array()) {
    fields.fail(weights_json, weights_path + " must be an array of numbers, not " + type_name(weights_json));
  }
  if (weights_json.size() != shapes.size()) {
    fields.fail(weights_json, weights_path + " has " + std::to_string(weights_json.size()) + " entries, expected " +
                                  std::to_string(shapes.size()) + " (one per shape)");
  }
  std::vector<double> weights(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) weights[k] = fields.number(weights_json[k], child_path(weights_path, k));

  std::optional<std::vector<kernel::WeightInterval>> box;
  if (stage.contains("weight_box")) {
    const std::string box_path = child_path(path, "weight_box");
    const json& box_json = stage.at("weight_box");
    if (!box_json.is_array()) {
      fields.fail(box_json, box_path + " must be an array of [lo, hi] intervals, not " + type_name(box_json));
    }
    if (box_json.size() != shapes.size()) {
      fields.fail(box_json, box_path + " has " + std::to_string(box_json.size()) + " entries, expected " +
                                std::to_string(shapes.size()) + " (one [lo, hi] per shape)");
    }
    box.emplace(shapes.size());
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const json& iv = box_json[k];
      const std::string iv_path = child_path(box_path, k);
      if (!iv.is_array() || iv.size() != 2) {
        fields.fail(iv, iv_path + " must be an interval [lo, hi] of 2 numbers, not " +
                            (iv.is_array() ? "an array of " + std::to_string(iv.size()) : type_name(iv)));
      }
      const double lo = fields.number(iv[0], child_path(iv_path, 0));
      const double hi = fields.number(iv[1], child_path(iv_path, 1));
      if (lo > hi) {
        std::ostringstream msg;
        msg << iv_path << " has lo " << lo << " > hi " << hi << " (an interval [lo, hi] needs lo <= hi)";
        fields.fail(iv, msg.str());
      }
      (*box)[k] = {lo, hi};
    }
  }

  try {
    kernel::BernsteinLattice rest(frame, degree);
    if (!has_points)
      for (std::size_t p = 0; p < points.size(); ++p) points[p] += rest.control_points()[p];
    kernel::BernsteinLattice base(frame, degree, std::move(points));
    return std::make_unique<kernel::BlendStage>(std::move(base), std::move(shapes), std::move(weights), std::move(box),
                                                std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above (a displacement that overflows on adding the rest
    // position, a pose that does): its message names the control point or shape.
    fields.fail(stage, path + ": " + e.what());
  }
}

void append_net(std::string& out, const std::vector<Vec3>& net, const char* indent) {
  out += "[";
  for (std::size_t p = 0; p < net.size(); ++p) {
    out += p == 0 ? "\n" : ",\n";
    out += indent;
    append_vec3(out, net[p]);
  }
  out += "\n";
  out += std::string(std::string(indent).size() - 2, ' ') + "]";
}

std::string write(const kernel::Stage& stage) {
  const auto* blend = dynamic_cast<const kernel::BlendStage*>(&stage);
  if (blend == nullptr) {
    throw kernel::InvalidArgument("the blend stack codec was given a stage of type \"" + std::string(stage.type()) +
                                  "\" that is not a kernel::BlendStage");
  }
  const kernel::BernsteinLattice& base = blend->base();
  const kernel::Frame& frame = base.frame();
  const Degree& d = base.degree();
  std::string out = "    {\n      \"type\": \"blend\",\n";
  if (!stage.name().empty()) out += "      \"name\": " + quoted(stage.name()) + ",\n";
  out += "      \"origin\": ";
  append_vec3(out, frame.origin());
  out += ",\n      \"axes\": [";
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ", ";
    append_vec3(out, frame.axes().col(c));
  }
  out += "],\n      \"degree\": [" + std::to_string(d[0]) + ", " + std::to_string(d[1]) + ", " + std::to_string(d[2]) + "],\n";
  out += "      \"control_points\": ";
  append_net(out, base.control_points(), "        ");
  out += ",\n      \"shapes\": [";
  const std::vector<kernel::BlendShape>& shapes = blend->shapes();
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    out += s == 0 ? "\n        {" : ",\n        {";
    if (!shapes[s].name.empty()) out += "\"name\": " + quoted(shapes[s].name) + ", ";
    out += "\"displacements\": ";
    append_net(out, shapes[s].displacements, "            ");
    out += "}";
  }
  out += shapes.empty() ? "]" : "\n      ]";
  out += ",\n      \"weights\": [";
  for (std::size_t k = 0; k < blend->weights().size(); ++k) {
    if (k > 0) out += ", ";
    append_number(out, blend->weights()[k]);
  }
  out += "]";
  if (blend->weight_box()) {
    out += ",\n      \"weight_box\": [";
    for (std::size_t k = 0; k < blend->weight_box()->size(); ++k) {
      if (k > 0) out += ", ";
      out += "[";
      append_number(out, (*blend->weight_box())[k].lo);
      out += ", ";
      append_number(out, (*blend->weight_box())[k].hi);
      out += "]";
    }
    out += "]";
  }
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec blend_codec() { return {"blend", read, write}; }

}  // namespace ffd::io::detail
