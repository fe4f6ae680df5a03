// The "taper" stage of a stack file (docs/stack-format.md "taper"): the shared axial fields (axial_fields.hpp),
// `scale` (the cross-section scale at the end plane, > 0) and `directions` ("both", the default, or "toward").
#include "axial_fields.hpp"

#include "ffd/kernel/stages/taper/taper.hpp"

namespace ffd::io::detail {
namespace {

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path,
                    {"type", "name", "origin", "axis", "toward", "range", "profile", "scale", "directions"});
  AxialFields axial = read_axial_fields(stage, path, fields);
  const double scale =
      positive_number(fields.require(stage, path, "scale", " (the cross-section scale at the end plane)"),
                      child_path(path, "scale"), fields, "the cross-section scale at the end plane");
  kernel::TaperDirections directions = kernel::TaperDirections::Both;
  if (stage.contains("directions")) {
    const std::string dir_path = child_path(path, "directions");
    const std::string d = fields.string(stage.at("directions"), dir_path);
    if (d == "toward") {
      directions = kernel::TaperDirections::Toward;
    } else if (d != "both") {
      fields.fail(stage.at("directions"),
                  dir_path + " " + quoted(d) + " is not a taper direction (expected \"both\" or \"toward\")");
    }
  }
  try {
    return std::make_unique<kernel::TaperStage>(*axial.frame, *axial.profile, scale, directions, std::move(axial.name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above: its message.
    fields.fail(stage, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto& taper = stage_as<kernel::TaperStage>(stage, "taper");
  std::string out = write_axial_fields("taper", taper.name(), taper.frame(), taper.profile());
  out += "      \"scale\": ";
  append_number(out, taper.scale());
  out += ",\n      \"directions\": " + quoted(std::string(kernel::to_string(taper.directions()))) + "\n    }";
  return out;
}

}  // namespace

StageCodec taper_codec() { return {"taper", read, write}; }

}  // namespace ffd::io::detail
