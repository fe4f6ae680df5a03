// The "bernstein" stage of a stack file (docs/stack-format.md): a Sederberg-Parry lattice, read from `origin`,
// `axes`, `degree` and `control_points` or `displacements`, written with `control_points`.
#include "lattice_fields.hpp"

#include <utility>
#include <vector>

namespace ffd::io::detail {
namespace {

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axes", "degree", "control_points", "displacements"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));
  const kernel::Frame frame = read_frame(stage, path, fields);
  const kernel::Degree degree = read_degree(stage, path, fields);
  const json* net_json = nullptr;
  std::vector<kernel::Vec3> points = read_control_net(stage, path, frame, degree, fields, "", &net_json);
  try {
    kernel::BernsteinLattice lattice(frame, degree, std::move(points));
    return std::make_unique<kernel::BernsteinStage>(std::move(lattice), std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above (e.g. a displacement that overflows on adding
    // the rest position): its message names the control point.
    fields.fail(*net_json, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto* bernstein = dynamic_cast<const kernel::BernsteinStage*>(&stage);
  if (bernstein == nullptr) {
    throw kernel::InvalidArgument("the bernstein stack codec was given a stage of type \"" + std::string(stage.type()) +
                                  "\" that is not a kernel::BernsteinStage");
  }
  const kernel::BernsteinLattice& lattice = bernstein->lattice();
  std::string out = "    {\n      \"type\": \"bernstein\",\n";
  if (!stage.name().empty()) out += "      \"name\": " + quoted(stage.name()) + ",\n";
  append_frame_and_degree(out, lattice.frame(), lattice.degree());
  out += "      \"control_points\": ";
  append_net(out, lattice.control_points(), "        ");
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec bernstein_codec() { return {"bernstein", read, write}; }

}  // namespace ffd::io::detail
