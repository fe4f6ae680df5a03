// The "bend" stage of a stack file (docs/stack-format.md "bend"): the shared axial fields (axial_fields.hpp) and
// `angle_degrees`, the total bend of the axis toward `toward` over the slab (at most ±36000, a resource guard).
#include "axial_fields.hpp"

#include "ffd/kernel/stages/bend/bend.hpp"

#include <cmath>

namespace ffd::io::detail {
namespace {

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "origin", "axis", "toward", "range", "profile", "angle_degrees"});
  AxialFields axial = read_axial_fields(stage, path, fields);
  const std::string angle_path = child_path(path, "angle_degrees");
  const json& angle_json =
      fields.require(stage, path, "angle_degrees", " (the total bend of the axis toward `toward`, degrees)");
  const double angle = fields.number(angle_json, angle_path);
  if (!(std::abs(angle) <= kernel::BendStage::kMaxDegrees)) {
    std::string a;
    append_number(a, angle);
    fields.fail(angle_json, angle_path + " is " + a + ", beyond the reader's limit of ±36000 degrees (100 turns)");
  }
  try {
    return std::make_unique<kernel::BendStage>(*axial.frame, *axial.profile, angle, std::move(axial.name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above: its message.
    fields.fail(stage, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto& bend = stage_as<kernel::BendStage>(stage, "bend");
  std::string out = write_axial_fields("bend", bend.name(), bend.frame(), bend.profile());
  out += "      \"angle_degrees\": ";
  append_number(out, bend.angle_degrees());
  out += "\n    }";
  return out;
}

}  // namespace

StageCodec bend_codec() { return {"bend", read, write}; }

}  // namespace ffd::io::detail
