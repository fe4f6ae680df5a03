// JSON with positions: the one parser of the JSON file formats (docs/stack-format.md, docs/implicit-format.md).
//
// nlohmann's DOM keeps no positions, so a reader could not say on which line a field it refuses stands. This
// parser builds an nlohmann::ordered_json DOM (document order kept) and records the byte offset of every value
// and of every object key, indexed by the value's address once the DOM is complete. On the way it refuses what
// nlohmann alone would accept or report badly, each with a ParseError naming the line:
//   - nesting deeper than the caller's limit (refused while parsing, before the document is built),
//     with the caller's message;
//   - duplicate keys ("duplicate field stages[0].degree"; nlohmann would keep the last silently);
//   - number literals that overflow a double ("stages[0].origin[1] is not a finite number (1e999 overflows a
//     double)");
//   - syntax errors ("invalid JSON at column 16: syntax error while parsing ...").
// Paths in these messages are built only on error, from the open containers; no path is stored per value, so a
// document thousands of levels deep (the implicit reader's CSG trees) costs one offset per value. Paths longer
// than kMaxPathParts components keep their two ends.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>

namespace ffd::io {

/// A parsed JSON document and where each of its values was read. Movable; the values' addresses (and so the
/// positions) stay valid for its lifetime. It refers to the text it was parsed from, which must outlive it.
class PositionedJson {
 public:
  using Value = nlohmann::ordered_json;

  /// Parses `text` (the whole document, strict: nothing but white space after it). `source` names the file in
  /// messages; `max_depth` is the deepest nesting of arrays and objects accepted, deeper input is refused with
  /// `too_deep_message` (at the first bracket too deep). Throws ParseError.
  PositionedJson(const std::string& text, const std::string& source, std::size_t max_depth,
                 const std::string& too_deep_message);

  const Value& root() const { return *root_; }
  const std::string& text() const { return *text_; }

  /// 1-based line of `value` (a value of this document): where its opening bracket stands for an array or
  /// object, its last character (or the one after it) for a scalar. 0 for a value not of this document.
  long line(const Value& value) const;
  /// 1-based line of the key of the object member whose value is `member_value`; the value's line when it is
  /// not an object member.
  long key_line(const Value& member_value) const;
  /// For a document on one line (a line number says nothing there): " (column N)" of `value`, or of the key of the
  /// member whose value it is when `key`; empty for a document of several lines or a value not of it.
  std::string column_note(const Value& value, bool key = false) const;

 private:
  struct Position {
    std::size_t value;
    std::size_t key;
    bool has_key;
  };
  const std::string* text_;
  std::unique_ptr<Value> root_;
  std::unordered_map<const Value*, Position> positions_;
};

/// 1-based line and column of byte `offset` of `text` (clamped to its end).
std::pair<long, long> line_and_column(const std::string& text, std::size_t offset);

/// Field paths for messages: "stages[1]" + "degree" -> "stages[1].degree"; "" + "format" -> "format".
std::string child_path(const std::string& parent, const std::string& key);
/// "stages[1].degree" + 2 -> "stages[1].degree[2]".
std::string child_path(const std::string& parent, std::size_t index);
/// What a value is, for messages: "an integer", "a number", "a string", "an array", "an object", "a boolean",
/// "null".
std::string type_name(const PositionedJson::Value& v);

/// The whole file as bytes. Throws IoError "PATH: cannot read: REASON" when it is missing, unreadable or a
/// directory ("is a directory").
std::string read_text_file(const std::string& path);

}  // namespace ffd::io
