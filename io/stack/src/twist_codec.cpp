// The "twist" stage of a stack file (docs/stack-format.md "twist"): the shared axial fields (axial_fields.hpp) and
// `angle_degrees`, the total rotation about the axis over the slab.
#include "axial_fields.hpp"

#include "ffd/kernel/stages/twist/twist.hpp"

namespace ffd::io::detail {
namespace {

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axis", "toward", "range", "profile", "angle_degrees"});
  AxialFields axial = read_axial_fields(stage, path, fields);
  const double angle = fields.number(
      fields.require(stage, path, "angle_degrees", " (the total rotation about the axis over the slab, degrees)"),
      child_path(path, "angle_degrees"));
  try {
    return std::make_unique<kernel::TwistStage>(*axial.frame, *axial.profile, angle, std::move(axial.name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above: its message.
    fields.fail(stage, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto& twist = stage_as<kernel::TwistStage>(stage, "twist");
  std::string out = write_axial_fields("twist", twist.name(), twist.frame(), twist.profile());
  out += "      \"angle_degrees\": ";
  append_number(out, twist.angle_degrees());
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec twist_codec() { return {"twist", read, write}; }

}  // namespace ffd::io::detail
