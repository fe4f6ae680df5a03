// The "stretch" stage of a stack file (docs/stack-format.md "stretch"): the shared axial fields (axial_fields.hpp),
// `factor` (the slab's new length over its old one, > 0; > 1/3 with preserve_volume and the smooth profile) and
// `preserve_volume` (false by default).
#include "axial_fields.hpp"

#include "ffd/kernel/stages/stretch/stretch.hpp"

namespace ffd::io::detail {
namespace {

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path,
                    {"type", "name", "origin", "axis", "toward", "range", "profile", "factor", "preserve_volume"});
  AxialFields axial = read_axial_fields(stage, path, fields);
  const std::string factor_path = child_path(path, "factor");
  const json& factor_json = fields.require(stage, path, "factor", " (the slab's new length over its old one)");
  const double factor = positive_number(factor_json, factor_path, fields, "the slab's new length over its old one");
  bool preserve_volume = false;
  if (stage.contains("preserve_volume")) {
    const json& pv = stage.at("preserve_volume");
    if (!pv.is_boolean())
      fields.fail(pv, child_path(path, "preserve_volume") + " must be true or false, not " + type_name(pv));
    preserve_volume = pv.get<bool>();
  }
  if (preserve_volume && axial.profile->kind() == kernel::ProfileKind::Smooth && !(1.0 + 1.5 * (factor - 1.0) > 0.0)) {
    std::string f;
    append_number(f, factor);
    fields.fail(factor_json, factor_path + " is " + f +
                                 ": with preserve_volume and the smooth profile it must be > 1/3 (dz'/dz = 1 + 1.5 "
                                 "(factor - 1) at the slab's middle must stay positive)");
  }
  try {
    return std::make_unique<kernel::StretchStage>(*axial.frame, *axial.profile, factor, preserve_volume,
                                                  std::move(axial.name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above: its message.
    fields.fail(stage, path + ": " + e.what());
  }
}

std::string write(const kernel::Stage& stage) {
  const auto& stretch = stage_as<kernel::StretchStage>(stage, "stretch");
  std::string out = write_axial_fields("stretch", stretch.name(), stretch.frame(), stretch.profile());
  out += "      \"factor\": ";
  append_number(out, stretch.factor());
  out += std::string(",\n      \"preserve_volume\": ") + (stretch.preserve_volume() ? "true" : "false") + "\n    }";
  return out;
}

}  // namespace

StageCodec stretch_codec() { return {"stretch", read, write}; }

}  // namespace ffd::io::detail
