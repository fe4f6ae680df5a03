// Helpers of the stack codec tests (tests/io/stack/*_test.cpp): bit patterns for exact round trips, the line of a
// needle in a document, the refusal check (message and line), and a one-stage document.
#pragma once

#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

namespace ffd::test {

/// The bits of a double, for checks that a round trip is exact.
inline std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

/// The line (from 1) of the `occurrence`-th (from 0) `needle` in `text`.
inline long line_of(const std::string& text, const std::string& needle, int occurrence = 0) {
  std::size_t pos = std::string::npos, from = 0;
  for (int i = 0; i <= occurrence; ++i) {
    pos = text.find(needle, from);
    REQUIRE(pos != std::string::npos);
    from = pos + 1;
  }
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

/// parse_stack must refuse `text` with a message containing `expected` on line `expected_line`, and its what()
/// starts "test.json:LINE: ".
inline void check_refusal(const std::string& text, const std::string& expected, long expected_line) {
  try {
    ffd::io::parse_stack(text, "test.json");
  } catch (const ffd::io::ParseError& e) {
    INFO("message: " << e.what());
    CHECK(e.message().find(expected) != std::string::npos);
    CHECK(e.line() == expected_line);
    CHECK(std::string(e.what()).rfind("test.json:" + std::to_string(expected_line) + ": ", 0) == 0);
    return;
  }
  FAIL("parse_stack accepted a file it must refuse:\n" << text);
}

/// A stack document of one stage, units mm.
inline nlohmann::ordered_json doc_of(const nlohmann::ordered_json& stage) {
  nlohmann::ordered_json d;
  d["format"] = "ffd-stack";
  d["version"] = 1;
  d["units"] = "mm";
  d["stages"] = nlohmann::ordered_json::array({stage});
  return d;
}

}  // namespace ffd::test
