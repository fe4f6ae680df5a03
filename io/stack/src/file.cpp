// Stack files (docs/stack-format.md, version 1): reader and writer.
//
// Reading is two steps. First io/json parses the text into a document that knows the line of every value and
// key (ffd/io/json/positioned.hpp), refusing duplicate keys, numbers that overflow a double and nesting deeper
// than kStackMaxNesting. Then the document is checked field by field against the format page, and every
// message names the field with its index path ("stages[1].displacements[5][2]") and the line of the value.
// This file checks the frame of the file (format, version, units, stages, each stage's type); the fields of
// each stage are its codec's (codec.hpp, registered in codecs.cpp).
//
// Writing emits each number with nlohmann's dump, whose double formatting is shortest round-trip (Grisu2
// with exact fallback): parse(dump(x)) == x bit for bit. The layout (one control point per line) is written by
// hand so a file stays readable and diffable.
#include "ffd/io/stack/file.hpp"

#include "codec.hpp"
#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"
#include "ffd/io/core/text.hpp"
#include "ffd/io/json/positioned.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>
#include <vector>

namespace ffd::io {
namespace detail {

void StackFields::fail(const json& at, const std::string& message) const {
  throw ParseError(source_, message + doc_.column_note(at), doc_.line(at));
}

void StackFields::fail_key(const json& member, const std::string& message) const {
  throw ParseError(source_, message + doc_.column_note(member, true), doc_.key_line(member));
}

const json& StackFields::require(const json& object, const std::string& path, const char* key,
                                 const std::string& hint) const {
  const auto it = object.find(key);
  if (it == object.end()) fail(object, "missing field " + child_path(path, key) + hint);
  return *it;
}

void StackFields::allow_only(const json& object, const std::string& path, std::initializer_list<const char*> keys) const {
  // Of several unknown fields, the first in key order is named (the order of nlohmann::json's std::map,
  // which this reader used before the document kept document order).
  auto unknown = object.end();
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return it.key() == k; }) &&
        (unknown == object.end() || it.key() < unknown.key())) {
      unknown = it;
    }
  }
  if (unknown != object.end()) {
    std::string known;
    for (const char* k : keys) known += (known.empty() ? "" : ", ") + std::string(k);
    const std::string field = child_path(path, unknown.key());
    fail_key(unknown.value(), "unknown field " + field + " (allowed here: " + known + ")" +
                                  did_you_mean(unknown.key(), std::vector<std::string>(keys.begin(), keys.end())));
  }
}

std::string StackFields::string(const json& v, const std::string& path) const {
  if (!v.is_string()) fail(v, path + " must be a string, not " + type_name(v));
  return v.get<std::string>();
}

double StackFields::number(const json& v, const std::string& path) const {
  if (!v.is_number()) fail(v, path + " must be a number, not " + type_name(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(v, path + " is not a finite number");
  return x;
}

kernel::Vec3 StackFields::vec3(const json& v, const std::string& path) const {
  if (!v.is_array()) fail(v, path + " must be an array of 3 numbers [x, y, z], not " + type_name(v));
  if (v.size() != 3) fail(v, path + " has " + std::to_string(v.size()) + " entries, expected 3 ([x, y, z])");
  return kernel::Vec3(number(v[0], child_path(path, 0)), number(v[1], child_path(path, 1)),
                      number(v[2], child_path(path, 2)));
}

void append_number(std::string& out, double v) { out += json(v).dump(); }

void append_vec3(std::string& out, const kernel::Vec3& v) {
  out += '[';
  append_number(out, v.x());
  out += ", ";
  append_number(out, v.y());
  out += ", ";
  append_number(out, v.z());
  out += ']';
}

std::string quoted(const std::string& s) { return json(s).dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace detail

namespace {

using detail::child_path;
using detail::json;
using detail::type_name;

const detail::StageCodec* codec_for(std::string_view type) {
  const auto& codecs = detail::stage_codecs();
  const auto it = std::find_if(codecs.begin(), codecs.end(), [&](const detail::StageCodec& c) { return type == c.type; });
  return it == codecs.end() ? nullptr : &*it;
}

kernel::DeformationStack read_document(const detail::StackFields& fields, const json& root) {
  if (!root.is_object()) fields.fail(root, "the top level must be a JSON object (an ffd-stack file), not " + type_name(root));

  // format and version first: a newer file should say "unsupported version", not "unknown field".
  const json& format = fields.require(root, "", "format", " (expected \"" + std::string(kStackFormatName) + "\")");
  if (!format.is_string() || format.get<std::string>() != kStackFormatName) {
    fields.fail(format, "format is " + (format.is_string() ? "\"" + format.get<std::string>() + "\"" : type_name(format)) +
                            ", expected \"" + kStackFormatName + "\"");
  }
  const json& version = fields.require(root, "", "version", " (expected " + std::to_string(kStackFormatVersion) + ")");
  if (!version.is_number_integer()) {
    fields.fail(version, "version must be an integer (this reader knows version " +
                             std::to_string(kStackFormatVersion) + "), not " + type_name(version));
  }
  if (version.get<long long>() != kStackFormatVersion) {
    fields.fail(version, "version " + std::to_string(version.get<long long>()) +
                             " is not supported (this reader knows version " + std::to_string(kStackFormatVersion) + ")");
  }
  fields.allow_only(root, "", {"format", "version", "units", "stages"});

  kernel::DeformationStack stack;
  if (root.contains("units")) stack.set_units(fields.string(root.at("units"), "units"));

  const json& stages = fields.require(root, "", "stages", " (an array of stages)");
  if (!stages.is_array()) fields.fail(stages, "stages must be an array, not " + type_name(stages));
  if (stages.size() > kStackMaxStages) {
    fields.fail(stages, "stages has " + std::to_string(stages.size()) + " entries, more than the reader's limit of " +
                            std::to_string(kStackMaxStages));
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string path = child_path("stages", i);
    const json& stage = stages[i];
    if (!stage.is_object()) fields.fail(stage, path + " must be an object, not " + type_name(stage));
    const json& type_json = fields.require(stage, path, "type", " (the stage type, e.g. \"bernstein\")");
    const std::string type = fields.string(type_json, child_path(path, "type"));
    const detail::StageCodec* codec = codec_for(type);
    if (codec == nullptr) {
      std::string known;
      for (const auto& c : detail::stage_codecs()) known += (known.empty() ? "" : ", ") + std::string(c.type);
      fields.fail(type_json, path + ".type \"" + type + "\" is not a stage type this reader knows (it knows: " + known + ")");
    }
    stack.push_back(codec->read(stage, path, fields));
  }
  return stack;
}

}  // namespace

kernel::DeformationStack parse_stack(const std::string& text, const std::string& source_name) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw ParseError(source_name, "empty file (expected an ffd-stack JSON object)", 1);
  const PositionedJson doc(text, source_name, static_cast<std::size_t>(kStackMaxNesting),
                           "the JSON nests deeper than " + std::to_string(kStackMaxNesting) +
                               " levels (the reader's limit; an ffd-stack file needs 4)");
  return read_document(detail::StackFields(source_name, doc), doc.root());
}

kernel::DeformationStack read_stack(const std::string& path) { return parse_stack(read_text_file(path), path); }

std::string stack_to_json(const kernel::DeformationStack& stack) {
  // Every stage's codec first, so that a stage type the writer does not know throws before any text is made.
  std::vector<const detail::StageCodec*> codecs;
  for (std::size_t s = 0; s < stack.size(); ++s) {
    const kernel::Stage& stage = stack.stage(s);
    const detail::StageCodec* codec = codec_for(stage.type());
    if (codec == nullptr) {
      throw kernel::InvalidArgument("stage " + std::to_string(s) + " has type \"" + std::string(stage.type()) +
                                    "\", which the stack writer does not know");
    }
    codecs.push_back(codec);
  }
  std::string out;
  out += "{\n  \"format\": " + detail::quoted(kStackFormatName) + ",\n";
  out += "  \"version\": " + std::to_string(kStackFormatVersion) + ",\n";
  out += "  \"units\": " + detail::quoted(stack.units()) + ",\n";
  out += "  \"stages\": [";
  for (std::size_t s = 0; s < stack.size(); ++s) {
    out += s == 0 ? "\n" : ",\n";
    out += codecs[s]->write(stack.stage(s));
  }
  out += stack.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

void write_stack(const kernel::DeformationStack& stack, const std::string& path) {
  const std::string text = stack_to_json(stack);
  write_file_atomically(path, [&](std::ostream& out) { out << text; }, false);
}

}  // namespace ffd::io
