// io/json: the positioned JSON parser both JSON readers use (ffd/io/json/positioned.hpp).
#include "ffd/io/core/errors.hpp"
#include "ffd/io/json/positioned.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

namespace {

using ffd::io::ParseError;
using ffd::io::PositionedJson;

/// The ParseError of parsing `text`, its line in `line`.
std::string refusal(const std::string& text, long* line = nullptr, std::size_t depth = 16) {
  try {
    PositionedJson doc(text, "t.json", depth, "too deep here");
  } catch (const ParseError& e) {
    if (line != nullptr) *line = e.line();
    return e.message();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("positioned json: lines of values and keys", "[io][json]") {
  const std::string text = "{\n  \"a\": [1,\n    2],\n  \"b\":\n    {\"c\": null}\n}\n";
  const PositionedJson doc(text, "t.json", 16, "too deep");
  const auto& root = doc.root();
  CHECK(doc.line(root) == 1);
  CHECK(doc.line(root.at("a")) == 2);
  CHECK(doc.line(root.at("a")[1]) == 3);
  CHECK(doc.key_line(root.at("b")) == 4);
  CHECK(doc.line(root.at("b")) == 5);
  CHECK(doc.key_line(root.at("b").at("c")) == 5);
  CHECK(doc.key_line(root) == 1);  // not a member: its own line
  const nlohmann::ordered_json other = 1;
  CHECK(doc.line(other) == 0);
  // Document order is kept.
  CHECK(root.begin().key() == "a");
}

TEST_CASE("positioned json: refusals name the path and the line", "[io][json]") {
  long line = 0;
  CHECK(refusal("{\"a\": {\"b\": 1,\n \"b\": 2}}", &line) == "duplicate field a.b");
  CHECK(line == 2);
  CHECK(refusal("[0, {\"x\": [1, 1e999]}]", &line) == "[1].x[1] is not a finite number (1e999 overflows a double)");
  CHECK(refusal("-1e400") == "the number is not a finite number (-1e400 overflows a double)");
  CHECK(refusal("[[[1]]]", &line, 2) == "too deep here");
  CHECK(refusal("[[1]]", nullptr, 2) == "(accepted)");
  CHECK_THAT(refusal("{\"a\": 1,\n  \"b\" 2}", &line), Catch::StartsWith("invalid JSON at column 7: syntax error"));
  CHECK(line == 2);
  CHECK_THAT(refusal("{} x"), Catch::StartsWith("invalid JSON at column 4"));
}

TEST_CASE("positioned json: wide objects and deep documents", "[io][json]") {
  // Many keys: duplicates are found through the hash set past the first few.
  std::string wide = "{";
  for (int i = 0; i < 1000; ++i) wide += (i ? ",\"k" : "\"k") + std::to_string(i) + "\": " + std::to_string(i);
  const PositionedJson doc(wide + "}", "t.json", 16, "too deep");
  CHECK(doc.root().size() == 1000);
  CHECK(doc.root().at("k999") == 999);
  CHECK(refusal(wide + ", \"k500\": 0}") == "duplicate field k500");

  // Deep nesting: no recursion, one offset per value; a long path in a message keeps its two ends.
  constexpr int kDepth = 20000;
  std::string deep;
  for (int i = 0; i < kDepth; ++i) deep += "{\"c\": ";
  deep += "{\"x\": 1, \"x\": 2}";
  for (int i = 0; i < kDepth; ++i) deep += "}";
  const std::string m = refusal(deep, nullptr, 100000);
  CHECK_THAT(m, Catch::StartsWith("duplicate field c.c.c."));
  CHECK_THAT(m, Catch::Contains("(" + std::to_string(kDepth + 1 - 32) + " levels)"));
  CHECK_THAT(m, Catch::EndsWith("c.c.x"));
  CHECK(m.size() < 200);
}

TEST_CASE("positioned json: read_text_file says why it cannot read", "[io][json]") {
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    ffd::io::read_text_file(dir);
    FAIL("a directory was read");
  } catch (const ffd::io::IoError& e) {
    CHECK(std::string(e.what()) == dir + ": cannot read: is a directory");
  }
  const std::string missing = dir + "/ffd-no-such-file.json";
  try {
    ffd::io::read_text_file(missing);
    FAIL("a missing file was read");
  } catch (const ffd::io::IoError& e) {
    CHECK(std::string(e.what()) == missing + ": cannot read: No such file or directory");
  }
}
