// Implicit-solid files (docs/implicit-format.md, version 1): reader and writer.
//
// The reader parses with io/json (ffd/io/json/positioned.hpp: the line of every value, duplicate keys and
// overflowing numbers refused, a depth limit); then an explicit-stack walk of the document checks every node and
// emits the shape's post-order program directly (no recursion, however deep the CSG nesting). Numbers are
// written with nlohmann's shortest round-trip formatting.
#include "ffd/io/implicit/file.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"
#include "ffd/io/core/text.hpp"
#include "ffd/io/json/positioned.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

namespace ffd::io {
namespace {

using json = nlohmann::ordered_json;
using kernel::Mat3;
using kernel::Vec3;
using solids::CsgOperation;
using solids::ImplicitInstruction;
using solids::ImplicitPrimitive;
using solids::RigidTransform;

constexpr double kPi = 3.14159265358979323846;

std::string child(const std::string& parent, const std::string& key) { return child_path(parent, key); }
std::string child(const std::string& parent, std::size_t i) { return child_path(parent, i); }

struct PrimitiveSpec {
  const char* name;
  ImplicitPrimitive primitive;
  std::vector<const char*> fields;  // numeric fields in parameter order; "*3" suffix = a 3-vector
};

const std::vector<PrimitiveSpec>& primitive_specs() {
  static const std::vector<PrimitiveSpec> specs = {
      {"sphere", ImplicitPrimitive::Sphere, {"radius"}},
      {"box", ImplicitPrimitive::Box, {"half_extents*3"}},
      {"rounded_box", ImplicitPrimitive::RoundedBox, {"half_extents*3", "radius"}},
      {"superellipsoid", ImplicitPrimitive::Superellipsoid, {"radii*3", "exponent"}},
      {"cylinder", ImplicitPrimitive::Cylinder, {"radius", "half_height"}},
      {"capsule", ImplicitPrimitive::Capsule, {"radius", "half_length"}},
      {"torus", ImplicitPrimitive::Torus, {"major_radius", "minor_radius"}},
  };
  return specs;
}

std::string field_name(const char* f) {
  std::string s = f;
  const auto star = s.find('*');
  return star == std::string::npos ? s : s.substr(0, star);
}

/// A node's path, built only when a message needs it: each visited node records its parent and its place.
struct PathRecord {
  long parent;      // -1 for the root
  std::string key;  // "solid", "children[2]", ...
};

class Reader {
 public:
  Reader(const std::string& source, const PositionedJson& doc) : source_(source), doc_(doc) {}

  solids::ImplicitShape read() {
    const json& root = doc_.root();
    if (!root.is_object()) fail(root, "the top level must be a JSON object (an ffd-implicit file), not " + type_name(root));
    const auto fmt = root.find("format");
    if (fmt == root.end()) fail(root, std::string("missing field format (expected \"") + kImplicitFormatName + "\")");
    if (!fmt->is_string() || fmt->get<std::string>() != kImplicitFormatName) {
      std::string hint;
      if (fmt->is_string() && fmt->get<std::string>() == "ffd-stack")
        hint = ": this is a deformation stack, not a solid (pass it with --stack)";
      fail(*fmt, "format is " + (fmt->is_string() ? "\"" + fmt->get<std::string>() + "\"" : type_name(*fmt)) +
                     ", expected \"" + kImplicitFormatName + "\"" + hint);
    }
    const auto ver = root.find("version");
    if (ver == root.end()) fail(root, "missing field version (expected " + std::to_string(kImplicitFormatVersion) + ")");
    if (!ver->is_number_integer() || ver->get<long long>() != kImplicitFormatVersion)
      fail(*ver, "version " + ver->dump() + " is not supported (this reader knows version " +
                     std::to_string(kImplicitFormatVersion) + ")");
    allow_only(root, "", {"format", "version", "units", "solid"});
    if (root.contains("units") && !root.at("units").is_string()) fail(root.at("units"), "units must be a string");
    const auto solid = root.find("solid");
    if (solid == root.end()) fail(root, "missing field solid (the solid's description)");
    return convert(*solid);
  }

 private:
  [[noreturn]] void fail(const json& at, const std::string& message) const {
    throw ParseError(source_, message + doc_.column_note(at), doc_.line(at));
  }
  /// "solid.children[3].children[0]"; very deep paths keep their two ends.
  std::string path(long id) const {
    std::vector<const std::string*> parts;
    for (long i = id; i >= 0; i = records_[static_cast<std::size_t>(i)].parent) parts.push_back(&records_[static_cast<std::size_t>(i)].key);
    constexpr std::size_t kKeep = 6;
    std::string out;
    for (std::size_t k = parts.size(); k-- > 0;) {
      const std::size_t from_root = parts.size() - 1 - k;
      if (parts.size() > 2 * kKeep && from_root == kKeep) {
        out += ".(" + std::to_string(parts.size() - 2 * kKeep) + " levels)";
        k = kKeep;
      }
      const std::string& p = *parts[k];
      out += (out.empty() || p[0] == '[') ? p : "." + p;
    }
    return out;
  }
  void allow_only(const json& o, const std::string& where, const std::vector<std::string>& keys) const {
    for (auto it = o.begin(); it != o.end(); ++it) {
      if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
        std::string known;
        for (const auto& k : keys) known += (known.empty() ? "" : ", ") + k;
        fail(it.value(), "unknown field " + child(where, it.key()) + " (allowed here: " + known + ")" +
                             did_you_mean(it.key(), keys));
      }
    }
  }
  double number(const json& o, const std::string& where, const std::string& key) const {
    const auto it = o.find(key);
    if (it == o.end()) fail(o, "missing field " + child(where, key));
    if (!it->is_number()) fail(*it, child(where, key) + " must be a number, not " + type_name(*it));
    const double v = it->get<double>();
    if (!std::isfinite(v)) fail(*it, child(where, key) + " is not finite");
    return v;
  }
  Vec3 vec3(const json& v, const std::string& where) const {
    if (!v.is_array() || v.size() != 3)
      fail(v, where + " must be an array of 3 numbers" + (v.is_array() ? ", it has " + std::to_string(v.size()) : ""));
    Vec3 out;
    for (std::size_t i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail(v[i], child(where, i) + " must be a number, not " + type_name(v[i]));
      out[static_cast<int>(i)] = v[i].get<double>();
      if (!std::isfinite(out[static_cast<int>(i)])) fail(v[i], child(where, i) + " is not finite");
    }
    return out;
  }

  /// The node's placement (rotate about the origin, then translate); identity when neither is given.
  RigidTransform placement(const json& node, const std::string& where) const {
    RigidTransform t;
    if (const auto r = node.find("rotate"); r != node.end()) {
      const std::string rp = child(where, "rotate");
      if (!r->is_object()) fail(*r, rp + " must be an object {\"axis\": [x,y,z], \"degrees\": a}");
      allow_only(*r, rp, {"axis", "degrees"});
      if (!r->contains("axis")) fail(*r, "missing field " + child(rp, "axis"));
      const Vec3 axis = vec3(r->at("axis"), child(rp, "axis"));
      const double deg = number(*r, rp, "degrees");
      if (axis == Vec3::Zero()) fail(r->at("axis"), child(rp, "axis") + " must not be the zero vector");
      try {
        t = RigidTransform::rotate(axis, deg);
      } catch (const kernel::InvalidArgument& e) {
        fail(*r, rp + ": " + e.what());
      }
    }
    if (const auto tr = node.find("translate"); tr != node.end())
      t = RigidTransform::translate(vec3(*tr, child(where, "translate"))) * t;
    return t;
  }

  solids::ImplicitShape convert(const json& top) {
    // Explicit-stack post-order walk. Entering a CSG node pushes its exit marker and then its children in
    // reverse; exiting emits the operation (and closes its placement).
    struct Frame {
      const json* node;
      long record;
      bool exit;
      std::uint32_t arity;
      CsgOperation op;
      bool placed;
    };
    std::vector<ImplicitInstruction> program;
    records_.push_back({-1, "solid"});
    std::vector<Frame> work{{&top, 0, false, 0, CsgOperation::Union, false}};
    while (!work.empty()) {
      const Frame f = work.back();
      work.pop_back();
      if (f.exit) {
        ImplicitInstruction op;
        op.code = ImplicitInstruction::Code::Operation;
        op.operation = f.op;
        op.arity = f.arity;
        if (f.arity > 1) program.push_back(op);
        if (f.placed) program.push_back(pop_placement());
        continue;
      }
      const json& node = *f.node;
      const std::string where = path(f.record);
      if (!node.is_object()) fail(node, where + " must be an object (a primitive or a CSG operation), not " + type_name(node));
      const auto type_it = node.find("type");
      if (type_it == node.end()) fail(node, "missing field " + child(where, "type"));
      if (!type_it->is_string()) fail(*type_it, child(where, "type") + " must be a string");
      const std::string type = type_it->get<std::string>();
      const RigidTransform T = placement(node, where);
      const bool placed = !T.is_identity();

      if (type == "union" || type == "intersection" || type == "difference") {
        allow_only(node, where, {"type", "name", "children", "translate", "rotate"});
        const auto ch = node.find("children");
        const std::string cp = child(where, "children");
        if (ch == node.end()) fail(node, "missing field " + cp + " (the operands of the " + type + ")");
        if (!ch->is_array() || ch->empty()) fail(*ch, cp + " must be a non-empty array of solids");
        if (placed) program.push_back(push_placement(T));
        const CsgOperation op = type == "union" ? CsgOperation::Union
                                : type == "intersection" ? CsgOperation::Intersection
                                                         : CsgOperation::Difference;
        work.push_back({nullptr, f.record, true, static_cast<std::uint32_t>(ch->size()), op, placed});
        const long first = static_cast<long>(records_.size());
        for (std::size_t i = 0; i < ch->size(); ++i) records_.push_back({f.record, "children[" + std::to_string(i) + "]"});
        for (std::size_t i = ch->size(); i-- > 0;)
          work.push_back({&(*ch)[i], first + static_cast<long>(i), false, 0, op, false});
        continue;
      }
      const auto& specs = primitive_specs();
      const auto spec = std::find_if(specs.begin(), specs.end(), [&](const PrimitiveSpec& s) { return type == s.name; });
      if (spec == specs.end()) {
        std::string known;
        for (const auto& s : specs) known += std::string(known.empty() ? "" : ", ") + s.name;
        fail(*type_it, child(where, "type") + " \"" + type + "\" is not a known primitive or operation (known: " + known +
                           ", union, intersection, difference)");
      }
      std::vector<std::string> allowed{"type", "name", "translate", "rotate"};
      for (const char* fld : spec->fields) allowed.push_back(field_name(fld));
      allow_only(node, where, allowed);
      ImplicitInstruction in;
      in.code = ImplicitInstruction::Code::Primitive;
      in.primitive = spec->primitive;
      std::size_t p = 0;
      for (const char* fld : spec->fields) {
        const std::string name = field_name(fld);
        if (std::strchr(fld, '*')) {
          if (!node.contains(name)) fail(node, "missing field " + child(where, name));
          const Vec3 v = vec3(node.at(name), child(where, name));
          for (int i = 0; i < 3; ++i) in.params[p++] = v[i];
        } else {
          in.params[p++] = number(node, where, name);
        }
      }
      try {
        solids::ImplicitShape::from_program({in});
      } catch (const kernel::InvalidArgument& e) {
        std::string why = e.what();
        const std::string prefix = "implicit shape: ";
        if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
        fail(node, where + " (" + type + "): " + why);
      }
      if (placed) program.push_back(push_placement(T));
      program.push_back(in);
      if (placed) program.push_back(pop_placement());
    }
    return solids::ImplicitShape::from_program(std::move(program));
  }

  static ImplicitInstruction push_placement(const RigidTransform& t) {
    ImplicitInstruction in;
    in.code = ImplicitInstruction::Code::PushPlacement;
    in.placement = t;
    return in;
  }
  static ImplicitInstruction pop_placement() {
    ImplicitInstruction in;
    in.code = ImplicitInstruction::Code::PopPlacement;
    return in;
  }

  const std::string& source_;
  const PositionedJson& doc_;
  std::vector<PathRecord> records_;
};

/// Placement as JSON fields on `node` (rotation as axis + degrees).
void put_placement(nlohmann::ordered_json& node, const RigidTransform& t) {
  const Eigen::AngleAxisd aa(t.rotation);
  constexpr double kNoRotation = 1e-15;  // rad; an exactly identity rotation comes back as 0
  if (std::abs(aa.angle()) > kNoRotation) {
    nlohmann::ordered_json r;
    r["axis"] = {aa.axis().x(), aa.axis().y(), aa.axis().z()};
    r["degrees"] = aa.angle() * 180.0 / kPi;
    node["rotate"] = std::move(r);
  }
  if (t.translation != Vec3::Zero()) node["translate"] = {t.translation.x(), t.translation.y(), t.translation.z()};
}

}  // namespace

solids::ImplicitShape parse_implicit(const std::string& text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ParseError(source, "empty file (expected an ffd-implicit JSON object)", 1);
  const PositionedJson doc(text, source, kImplicitMaxReadDepth,
                           "the JSON nests deeper than " + std::to_string(kImplicitMaxReadDepth) +
                               " levels (the reader's limit, about " + std::to_string(kImplicitMaxReadDepth / 2) +
                               " CSG operations deep)");
  return Reader(source, doc).read();
}

solids::ImplicitShape read_implicit(const std::string& path) { return parse_implicit(read_text_file(path), path); }

std::string implicit_to_json(const solids::ImplicitShape& shape, const std::string& units) {
  if (shape.depth() > kImplicitMaxWriteDepth)
    throw kernel::InvalidArgument("implicit_to_json: the expression is nested " + std::to_string(shape.depth()) +
                                  " deep (the writer stops at " + std::to_string(kImplicitMaxWriteDepth) + ")");
  // Post-order program -> JSON tree with a value stack; a placement pending on the point stack is composed
  // into the node it encloses when it is popped.
  std::vector<nlohmann::ordered_json> values;
  std::vector<RigidTransform> frames;
  std::vector<RigidTransform> placements;  // per value in `values`
  for (const auto& in : shape.program()) {
    switch (in.code) {
      case ImplicitInstruction::Code::Primitive: {
        nlohmann::ordered_json node;
        node["type"] = std::string(solids::to_string(in.primitive));
        const auto& spec = *std::find_if(primitive_specs().begin(), primitive_specs().end(),
                                         [&](const PrimitiveSpec& s) { return s.primitive == in.primitive; });
        std::size_t p = 0;
        for (const char* fld : spec.fields) {
          if (std::strchr(fld, '*')) {
            node[field_name(fld)] = {in.params[p], in.params[p + 1], in.params[p + 2]};
            p += 3;
          } else {
            node[field_name(fld)] = in.params[p++];
          }
        }
        values.push_back(std::move(node));
        placements.emplace_back();
        break;
      }
      case ImplicitInstruction::Code::Operation: {
        nlohmann::ordered_json node;
        node["type"] = std::string(solids::to_string(in.operation));
        nlohmann::ordered_json children = nlohmann::ordered_json::array();
        const std::size_t first = values.size() - in.arity;
        for (std::size_t i = first; i < values.size(); ++i) {
          put_placement(values[i], placements[i]);
          children.push_back(std::move(values[i]));
        }
        values.resize(first);
        placements.resize(first);
        node["children"] = std::move(children);
        values.push_back(std::move(node));
        placements.emplace_back();
        break;
      }
      case ImplicitInstruction::Code::PushPlacement:
        frames.push_back(in.placement);
        break;
      case ImplicitInstruction::Code::PopPlacement:
        placements.back() = frames.back() * placements.back();
        frames.pop_back();
        break;
    }
  }
  put_placement(values.back(), placements.back());
  nlohmann::ordered_json root;
  root["format"] = kImplicitFormatName;
  root["version"] = kImplicitFormatVersion;
  root["units"] = units;
  root["solid"] = std::move(values.back());
  return root.dump(2) + "\n";
}

void write_implicit(const solids::ImplicitShape& shape, const std::string& path, const std::string& units) {
  const std::string text = implicit_to_json(shape, units);
  write_file_atomically(path, [&](std::ostream& out) { out << text; }, false);
}

std::unique_ptr<solids::Solid> load_implicit_solid(const std::string& path, const SolidLoadOptions&) {
  return std::make_unique<solids::ImplicitSolid>(read_implicit(path));
}

}  // namespace ffd::io
