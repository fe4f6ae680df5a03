// The "blend" stage of a stack file (docs/stack-format.md "blend"): lattice blend shapes. The base lattice is read
// from `origin`, `axes`, `degree` and `control_points` or `displacements` as for "bernstein"; then `shapes` (each a
// `displacements` net of the same size), `weights` (one per shape) and the optional `weight_box` (one [lo, hi] per
// shape) that `ffd check` certifies as a whole. Written with the base's `control_points`.
#include "lattice_fields.hpp"

#include "ffd/kernel/stages/blend/blend.hpp"

#include <cmath>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace ffd::io::detail {
namespace {

using kernel::Degree;
using kernel::Vec3;

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "control_points", "displacements",
                                  "shapes", "weights", "weight_box"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));
  const kernel::Frame frame = read_frame(stage, path, fields);
  const Degree degree = read_degree(stage, path, fields);

  std::vector<Vec3> points = read_control_net(stage, path, frame, degree, fields, " (the base lattice)");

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

  std::vector<double> weights = read_numbers(fields.require(stage, path, "weights", " (one weight per shape)"),
                                             child_path(path, "weights"), shapes.size(), "shape", fields);

  std::optional<std::vector<kernel::WeightInterval>> box;
  if (stage.contains("weight_box")) {
    box = read_intervals(stage.at("weight_box"), child_path(path, "weight_box"), shapes.size(), "shape", fields);
  }

  try {
    kernel::BernsteinLattice base(frame, degree, std::move(points));
    return std::make_unique<kernel::BlendStage>(std::move(base), std::move(shapes), std::move(weights), std::move(box),
                                                std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above (a displacement that overflows on adding the rest
    // position, a pose that does): its message names the control point or shape.
    fields.fail(stage, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto* blend = dynamic_cast<const kernel::BlendStage*>(&stage);
  if (blend == nullptr) {
    throw kernel::InvalidArgument("the blend stack codec was given a stage of type \"" + std::string(stage.type()) +
                                  "\" that is not a kernel::BlendStage");
  }
  const kernel::BernsteinLattice& base = blend->base();
  std::string out = "    {\n      \"type\": \"blend\",\n";
  if (!stage.name().empty()) out += "      \"name\": " + quoted(stage.name()) + ",\n";
  append_frame_and_degree(out, base.frame(), base.degree());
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
  out += ",\n      \"weights\": ";
  append_numbers(out, blend->weights());
  if (blend->weight_box()) {
    out += ",\n      \"weight_box\": ";
    append_intervals(out, *blend->weight_box());
  }
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec blend_codec() { return {"blend", read, write}; }

}  // namespace ffd::io::detail
