// The "skin" stage of a stack file (docs/stack-format.md "skin"): `method` ("linear" or "dual_quaternion"), two
// `bones` (each a rotation about an axis through a pivot, then a translation) and the `weights` field. The "axis"
// weight field shares the procedural stages' origin/axis/range/profile meaning (axial_fields.hpp); its frame's second
// direction is not in the file (the weight depends on z alone), so a direction across the axis is derived. The
// "lattice" weight field (any number of bones) has the bernstein lattices' `origin`, `axes` and `degree` and one
// array of bone weights per control point in `values`, each refused with its control point when it is not
// non-negative or its row does not sum to 1 (within kernel::SkinWeightLattice::kSumTolerance; the kernel then divides
// the row by its sum). The given values are written back unchanged, so a round trip is bit-exact.
#include "axial_fields.hpp"
#include "lattice_fields.hpp"

#include "ffd/kernel/stages/skin/skin.hpp"
#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <vector>

namespace ffd::io::detail {
namespace {

std::string number_text(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

kernel::Bone read_bone(const json& bone, const std::string& path, const StackFields& fields) {
  if (!bone.is_object()) fields.fail(bone, path + " must be an object (a bone), not " + type_name(bone));
  fields.allow_only(bone, path, {"name", "rotation_degrees", "axis", "pivot", "translation"});
  kernel::Bone b;
  if (bone.contains("name")) b.name = fields.string(bone.at("name"), child_path(path, "name"));
  const std::string angle_path = child_path(path, "rotation_degrees");
  const json& angle = fields.require(bone, path, "rotation_degrees", " (the bone's rotation about its axis, degrees)");
  b.rotation_degrees = fields.number(angle, angle_path);
  if (!(std::abs(b.rotation_degrees) <= kernel::SkinStage::kMaxDegrees)) {
    fields.fail(angle, angle_path + " is " + number_text(b.rotation_degrees) +
                           ", beyond the reader's limit of ±36000 degrees (100 turns)");
  }
  const std::string axis_path = child_path(path, "axis");
  const json& axis = fields.require(bone, path, "axis", " (the direction of the bone's rotation axis)");
  b.axis = fields.vec3(axis, axis_path);
  if (!(b.axis.stableNorm() > 0.0)) fields.fail(axis, axis_path + " is the zero vector (it must give the rotation axis' direction)");
  if (!std::isfinite(b.axis.stableNorm())) fields.fail(axis, axis_path + " is too long (its length is not a finite double)");
  if (bone.contains("pivot")) b.pivot = fields.vec3(bone.at("pivot"), child_path(path, "pivot"));
  if (bone.contains("translation")) b.translation = fields.vec3(bone.at("translation"), child_path(path, "translation"));
  return b;
}

std::string degree_string(const kernel::Degree& d) {
  return "[" + std::to_string(d[0]) + "," + std::to_string(d[1]) + "," + std::to_string(d[2]) + "]";
}

// The weight lattice's frame, with the bernstein codec's messages (bernstein_codec.cpp).
std::string control_point_name(const kernel::Degree& d, std::size_t p) {
  const std::size_t n1 = d[2] + 1, n2 = (d[1] + 1) * n1;
  return "control point (i, j, k) = (" + std::to_string(p / n2) + ", " + std::to_string((p / n1) % (d[1] + 1)) + ", " +
         std::to_string(p % n1) + ")";
}

// The "lattice" weight field for `bones` bones.
kernel::SkinWeightLattice read_weight_lattice(const json& w, const std::string& path, std::size_t bones,
                                              const std::string& bones_path, const StackFields& fields) {
  fields.allow_only(w, path, {"type", "origin", "axes", "degree", "values"});
  const kernel::Frame frame = read_frame(w, path, fields, "weight box");
  const kernel::Degree degree =
      read_degree(w, path, fields, kernel::kMaxDegree - 1, " (a skin's LBS map inside the weight box has one degree more)");
  const std::string values_path = child_path(path, "values");
  const json& values = fields.require(w, path, "values", " (one array of bone weights per control point)");
  const std::size_t expected = static_cast<std::size_t>(degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1);
  if (!values.is_array()) {
    fields.fail(values, values_path + " must be an array of per-bone weight arrays, not " + type_name(values));
  }
  if (values.size() != expected) {
    fields.fail(values, values_path + " has " + std::to_string(values.size()) + " entries, expected " +
                            std::to_string(expected) + " (one per control point) for degree " + degree_string(degree));
  }
  std::vector<double> flat;
  flat.reserve(expected * bones);
  for (std::size_t p = 0; p < expected; ++p) {
    const json& row = values[p];
    const std::string row_path = child_path(values_path, p);
    if (!row.is_array()) {
      fields.fail(row, row_path + " (" + control_point_name(degree, p) + ") must be an array of " +
                           std::to_string(bones) + " bone weights, not " + type_name(row));
    }
    if (row.size() != bones) {
      fields.fail(row, row_path + " (" + control_point_name(degree, p) + ") has " + std::to_string(row.size()) +
                           " weights, expected " + std::to_string(bones) + " (one per bone of " + bones_path + ")");
    }
    double sum = 0.0;
    for (std::size_t j = 0; j < bones; ++j) {
      const std::string v_path = child_path(row_path, j);
      const double v = fields.number(row[j], v_path);
      if (v < 0.0) {
        fields.fail(row[j], v_path + " is " + number_text(v) + ": bone " + std::to_string(j) + "'s weight at " +
                                control_point_name(degree, p) + " is negative (weights are in [0, 1])");
      }
      sum += v;
      flat.push_back(v);
    }
    if (!(std::abs(sum - 1.0) <= kernel::SkinWeightLattice::kSumTolerance)) {
      fields.fail(row, row_path + " sums to " + number_text(sum) + ": the weights at " + control_point_name(degree, p) +
                           " must sum to 1 (within " + number_text(kernel::SkinWeightLattice::kSumTolerance) + ")");
    }
  }
  try {
    return kernel::SkinWeightLattice(frame, degree, static_cast<int>(bones), std::move(flat));
  } catch (const kernel::InvalidArgument& e) {
    fields.fail(w, path + ": " + e.what());
  }
}

std::unique_ptr<kernel::Stage> read(const json& stage, const std::string& path, const StackFields& fields) {
  fields.allow_only(stage, path, {"type", "name", "method", "bones", "weights"});
  std::string name;
  if (stage.contains("name")) name = fields.string(stage.at("name"), child_path(path, "name"));

  const std::string method_path = child_path(path, "method");
  const json& method_json = fields.require(stage, path, "method", " (\"linear\" or \"dual_quaternion\")");
  const std::string m = fields.string(method_json, method_path);
  kernel::SkinMethod method = kernel::SkinMethod::Linear;
  if (m == "dual_quaternion") {
    method = kernel::SkinMethod::DualQuaternion;
  } else if (m != "linear") {
    fields.fail(method_json, method_path + " " + quoted(m) +
                                 " is not a skinning method (expected \"linear\" or \"dual_quaternion\")");
  }

  const std::string weights_path = child_path(path, "weights");
  const json& weights = fields.require(stage, path, "weights", " (the bones' weight field: {\"type\": \"axis\", ...})");
  if (!weights.is_object()) fields.fail(weights, weights_path + " must be an object (a weight field), not " + type_name(weights));
  const std::string wtype_path = child_path(weights_path, "type");
  const json& wtype_json = fields.require(weights, weights_path, "type", " (\"axis\" or \"lattice\")");
  const std::string wtype = fields.string(wtype_json, wtype_path);
  if (wtype != "axis" && wtype != "lattice") {
    fields.fail(wtype_json, wtype_path + " " + quoted(wtype) + " is not a weight field (expected \"axis\" or \"lattice\")");
  }

  const std::string bones_path = child_path(path, "bones");
  const json& bones = fields.require(stage, path, "bones",
                                     wtype == "axis" ? " (the bones, an array of 2 for \"axis\" weights)" : " (the bones)");
  if (!bones.is_array()) fields.fail(bones, bones_path + " must be an array of bones, not " + type_name(bones));
  if (wtype == "lattice") {
    const std::size_t nb = bones.size();
    if (nb < 1 || nb > static_cast<std::size_t>(kernel::SkinWeightLattice::kMaxBones)) {
      fields.fail(bones, bones_path + " has " + std::to_string(nb) + " bones; \"lattice\" weights blend 1 to " +
                             std::to_string(kernel::SkinWeightLattice::kMaxBones));
    }
    std::vector<kernel::Bone> lb;
    for (std::size_t j = 0; j < nb; ++j) lb.push_back(read_bone(bones[j], child_path(bones_path, j), fields));
    kernel::SkinWeightLattice field = read_weight_lattice(weights, weights_path, nb, bones_path, fields);
    try {
      return std::make_unique<kernel::SkinLatticeStage>(method, std::move(lb), std::move(field), std::move(name));
    } catch (const kernel::InvalidArgument& e) {
      fields.fail(stage, path + ": " + e.what());
    }
  }
  if (bones.size() != 2) {
    fields.fail(bones, bones_path + " has " + std::to_string(bones.size()) +
                           " bones; \"axis\" weights blend exactly 2 (the first below the range, the second above)");
  }
  std::array<kernel::Bone, 2> b{read_bone(bones[0], child_path(bones_path, 0), fields),
                                read_bone(bones[1], child_path(bones_path, 1), fields)};

  // The axis weight field: the procedural stages' fields without `toward` (read with a derived one).
  fields.allow_only(weights, weights_path, {"type", "origin", "axis", "range", "profile"});
  const std::string axis_path = child_path(weights_path, "axis");
  const json& axis_json = fields.require(weights, weights_path, "axis", " (the direction along which the weight grows)");
  const kernel::Vec3 axis = fields.vec3(axis_json, axis_path);
  if (!(axis.stableNorm() > 0.0)) fields.fail(axis_json, axis_path + " is the zero vector (it must give the weight's direction)");
  if (!std::isfinite(axis.stableNorm())) fields.fail(axis_json, axis_path + " is too long (its length is not a finite double)");
  const kernel::Vec3 origin =
      fields.vec3(fields.require(weights, weights_path, "origin", " (a point where z = 0 along the weight's axis)"),
                  child_path(weights_path, "origin"));
  // Any direction across the axis: the weight depends on z alone (the coordinate axis least aligned with it).
  int least = 0;
  axis.cwiseAbs().minCoeff(&least);
  const kernel::Vec3 toward = kernel::Vec3::Unit(least);

  const std::string range_path = child_path(weights_path, "range");
  const json& range = fields.require(weights, weights_path, "range", " ([a, b]: bone 1's weight grows from 0 at a to 1 at b)");
  if (!range.is_array()) fields.fail(range, range_path + " must be an array of 2 numbers [a, b], not " + type_name(range));
  if (range.size() != 2) {
    fields.fail(range, range_path + " has " + std::to_string(range.size()) + " entries, expected 2 ([a, b])");
  }
  const double a = fields.number(range[0], child_path(range_path, 0)), bb = fields.number(range[1], child_path(range_path, 1));
  if (!(a < bb)) {
    fields.fail(range, range_path + " is [" + number_text(a) + ", " + number_text(bb) +
                           "]: it needs a < b (the weight grows from 0 at a to 1 at b along the axis)");
  }
  if (!(std::abs(a) <= kernel::TrimProfile::kMaxCoordinate && std::abs(bb) <= kernel::TrimProfile::kMaxCoordinate)) {
    fields.fail(range, range_path + " is [" + number_text(a) + ", " + number_text(bb) + "]: beyond ±" +
                           number_text(kernel::TrimProfile::kMaxCoordinate) + ", the reader's limit");
  }
  kernel::ProfileKind kind = kernel::ProfileKind::Linear;
  if (weights.contains("profile")) {
    const std::string profile_path = child_path(weights_path, "profile");
    const json& profile = weights.at("profile");
    const std::string p = fields.string(profile, profile_path);
    if (p == "smooth") {
      kind = kernel::ProfileKind::Smooth;
    } else if (p != "linear") {
      fields.fail(profile, profile_path + " " + quoted(p) + " is not a profile (expected \"linear\" or \"smooth\")");
    }
  }
  try {
    return std::make_unique<kernel::SkinStage>(method, std::move(b), kernel::AxialFrame(origin, axis, toward),
                                               kernel::TrimProfile(a, bb, kind), std::move(name));
  } catch (const kernel::InvalidArgument& e) {
    // What the kernel still refuses after the checks above: its message.
    fields.fail(stage, path + ": " + e.what());
  }
}

void append_bone(std::string& out, const kernel::Bone& b) {
  out += "        {";
  if (!b.name.empty()) out += "\"name\": " + quoted(b.name) + ", ";
  out += "\"rotation_degrees\": ";
  append_number(out, b.rotation_degrees);
  out += ", \"axis\": ";
  append_vec3(out, b.axis);
  out += ", \"pivot\": ";
  append_vec3(out, b.pivot);
  out += ", \"translation\": ";
  append_vec3(out, b.translation);
  out += "}";
}

std::string write_lattice(const kernel::SkinLatticeStage& skin) {
  std::string out = "    {\n      \"type\": \"skin\",\n";
  if (!skin.name().empty()) out += "      \"name\": " + quoted(skin.name()) + ",\n";
  out += "      \"method\": " + quoted(std::string(kernel::to_string(skin.method()))) + ",\n      \"bones\": [\n";
  for (std::size_t j = 0; j < skin.bones().size(); ++j) {
    if (j) out += ",\n";
    append_bone(out, skin.bones()[j]);
  }
  const kernel::SkinWeightLattice& w = skin.weights();
  out += "\n      ],\n      \"weights\": {\"type\": \"lattice\", \"origin\": ";
  append_vec3(out, w.frame().origin());
  out += ", \"axes\": [";
  for (int c = 0; c < 3; ++c) {
    if (c) out += ", ";
    append_vec3(out, w.frame().axes().col(c));
  }
  out += "], \"degree\": " + degree_string(w.degree()) + ",\n        \"values\": [";
  const std::vector<double>& v = w.given_values();
  const int nb = w.bones();
  for (int p = 0; p < w.num_control_points(); ++p) {
    out += p ? ",\n          [" : "\n          [";
    for (int j = 0; j < nb; ++j) {
      if (j) out += ", ";
      append_number(out, v[static_cast<std::size_t>(p) * nb + j]);
    }
    out += "]";
  }
  out += "]}\n    }";
  return out;
}

std::string write(const kernel::Stage& stage) {
  if (const auto* lattice = dynamic_cast<const kernel::SkinLatticeStage*>(&stage)) return write_lattice(*lattice);
  const auto& skin = stage_as<kernel::SkinStage>(stage, "skin");
  std::string out = "    {\n      \"type\": \"skin\",\n";
  if (!skin.name().empty()) out += "      \"name\": " + quoted(skin.name()) + ",\n";
  out += "      \"method\": " + quoted(std::string(kernel::to_string(skin.method()))) + ",\n      \"bones\": [\n";
  append_bone(out, skin.bones()[0]);
  out += ",\n";
  append_bone(out, skin.bones()[1]);
  out += "\n      ],\n      \"weights\": {\"type\": \"axis\", \"origin\": ";
  append_vec3(out, skin.frame().origin());
  out += ", \"axis\": ";
  append_vec3(out, skin.frame().given_axis());
  out += ", \"range\": [";
  append_number(out, skin.profile().a());
  out += ", ";
  append_number(out, skin.profile().b());
  out += "], \"profile\": " + quoted(std::string(kernel::to_string(skin.profile().kind()))) + "}\n    }";
  return out;
}

}  // namespace

StageCodec skin_codec() { return {"skin", read, write}; }

}  // namespace ffd::io::detail
