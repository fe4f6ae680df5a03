// The fields the procedural stages of a stack file share (docs/stack-format.md "Procedural stages"): `name`,
// `origin`, `axis`, `toward`, `range` and `profile`, read with messages naming the field and its line, and written
// alike by the twist, taper, bend and stretch codecs. Their own fields are theirs (src/<type>_codec.cpp).
#pragma once

#include "codec.hpp"

#include "ffd/kernel/axial.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace ffd::io::detail {

/// The shared fields of one procedural stage, checked.
struct AxialFields {
  std::string name;
  std::optional<kernel::AxialFrame> frame;
  std::optional<kernel::TrimProfile> profile;
};

/// Reads `name` (optional), `origin`, `axis`, `toward` (refused when zero or parallel to the axis), `range`
/// ([a, b], a < b) and `profile` ("linear", the default, or "smooth") of the stage object at `path`. The caller
/// refuses unknown fields first (allow_only). Refuses through `fields`.
AxialFields read_axial_fields(const json& stage, const std::string& path, const StackFields& fields);

/// A finite number > 0 (`what` says what it is, for the message).
double positive_number(const json& v, const std::string& path, const StackFields& fields, const char* what);

/// The start of a written stage object: "    {", then the type, the name (when not empty), origin, axis and toward as
/// given, range and profile, each line ending with ",\n"; the codec appends its own fields and the closing "    }".
std::string write_axial_fields(std::string_view type, const std::string& name, const kernel::AxialFrame& frame,
                               const kernel::TrimProfile& profile);

/// The stage as the type a codec writes; InvalidArgument (a programming error) otherwise.
template <class T>
const T& stage_as(const kernel::Stage& stage, const char* codec) {
  const auto* s = dynamic_cast<const T*>(&stage);
  if (s == nullptr) {
    throw kernel::InvalidArgument(std::string("the ") + codec + " stack codec was given a stage of type \"" +
                                  std::string(stage.type()) + "\" of another class");
  }
  return *s;
}

}  // namespace ffd::io::detail
