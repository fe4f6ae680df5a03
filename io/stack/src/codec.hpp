// Stage codecs: how each stage type is read from and written to a stack file (docs/stack-format.md).
//
// A codec is the one home of a stage type's fields in the file. The reader (file.cpp) checks the file's frame
// (format, version, units, the stages array, each stage's "type") and hands each stage object to the codec
// registered under its type; the writer picks the codec by kernel::Stage::type(). The registry is codecs.cpp;
// adding a stage type is its codec file (src/<type>_codec.cpp) plus its line there.
#pragma once

#include "ffd/io/json/positioned.hpp"
#include "ffd/kernel/stage.hpp"
#include "ffd/kernel/types.hpp"

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace ffd::io::detail {

using json = nlohmann::ordered_json;

using io::child_path;  // ffd/io/json/positioned.hpp
using io::type_name;

/// What a codec's reader is given: the document's positions and the field checks, each refusing the file with a
/// ParseError naming the field path (as given) and the line of the offending value.
class StackFields {
 public:
  StackFields(const std::string& source, const PositionedJson& doc) : source_(source), doc_(doc) {}

  /// Refuses the file with `message` on the line of `at` (a value of the document).
  [[noreturn]] void fail(const json& at, const std::string& message) const;
  /// Refuses the file with `message` on the line of the key of the member whose value is `member`.
  [[noreturn]] void fail_key(const json& member, const std::string& message) const;

  /// object[key]; "missing field PATH.KEY" + hint (on the object's line) when absent.
  const json& require(const json& object, const std::string& path, const char* key, const std::string& hint) const;
  /// Refuses any key of `object` not in `keys` ("unknown field PATH.KEY (allowed here: ...)", on the key's line).
  void allow_only(const json& object, const std::string& path, std::initializer_list<const char*> keys) const;

  std::string string(const json& v, const std::string& path) const;
  /// A finite number.
  double number(const json& v, const std::string& path) const;
  /// An array of 3 finite numbers.
  kernel::Vec3 vec3(const json& v, const std::string& path) const;

 private:
  const std::string& source_;
  const PositionedJson& doc_;
};

/// One stage type's reader and writer.
struct StageCodec {
  /// The `type` string in the file, equal to kernel::Stage::type() of the stages it reads.
  const char* type;
  /// The stage described by the object `stage` found at `path` ("stages[1]"; its `type` already checked).
  /// Refuses through `fields`.
  std::unique_ptr<kernel::Stage> (*read)(const json& stage, const std::string& path, const StackFields& fields);
  /// The stage's object as it stands in the `stages` array of a written file: from "    {" to "    }", no
  /// separator around it. Called only with a stage whose type() is `type`.
  std::string (*write)(const kernel::Stage& stage);
};

/// The registered codecs, in the order the reader lists the known types.
const std::vector<StageCodec>& stage_codecs();

// Writer pieces every codec uses, so that all numbers and strings of a file are written alike.

/// Shortest round-trip decimal (nlohmann's dump: Grisu2 with exact fallback; parse(dump(x)) == x bit for bit).
void append_number(std::string& out, double v);
/// "[x, y, z]".
void append_vec3(std::string& out, const kernel::Vec3& v);
/// A JSON string literal; bytes that are not UTF-8 become U+FFFD rather than making dump throw.
std::string quoted(const std::string& s);

}  // namespace ffd::io::detail
