// The shared pieces of the mesh grammars (../syntax.hpp; one file per grammar in this folder): the line reader,
// the tokenizer, the number parsers and the message helpers. Each grammar is small, read line by line (binary
// data in blocks), with no allocation proportional to a declared count: counts are compared with the bytes left
// first. Defined inline here so that each grammar's hot loop (a token per value) inlines them as it did when
// the grammars shared one file.
// Element numbers in messages are 0-based, as in the other mesh messages ("face 3", "triangle 0").
#pragma once

#include "../syntax.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace ffd::io::detail::mesh_syntax {

using Tokens = std::vector<std::string_view>;

// The shortest text a vertex or face can take, used to bound declared counts by the bytes that follow them:
// an OFF/PLY vertex "0 0 0\n" is 6 bytes, a triangle "3 0 1 2\n" 8 bytes.
constexpr long long kMinTextVertexBytes = 6;
constexpr long long kMinTextFaceBytes = 8;

/// A value read from the file, for a message: exact when it is an integer a long long holds, else %.6g (casting
/// 1e70 to an integer is undefined behaviour).
inline std::string number_text(double v) {
  if (std::abs(v) < 9e15 && v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline std::string quote(std::string_view s) {
  constexpr std::size_t kShown = 40;  // keep a garbage token from making the one-line message huge
  std::string t(s.substr(0, kShown));
  for (char& c : t)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) == 0x7f) c = '?';
  return "'" + t + (s.size() > kShown ? "...'" : "'");
}

inline std::string lower(std::string_view s) {
  std::string t(s);
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t;
}

inline std::string count_text(long long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

inline Tokens split(std::string_view line) {
  Tokens out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

enum class Number { Ok, NotNumber, NonFinite };

inline Number parse_double(std::string_view tok, double& v) {
  std::string_view d = tok;
  if (d.size() > 1 && d[0] == '+' && d[1] != '-' && d[1] != '+') d.remove_prefix(1);
  const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), v, std::chars_format::general);
  if (end != d.data() + d.size() || d.empty()) return Number::NotNumber;
  if (ec == std::errc::result_out_of_range) {
    // Underflow reads as 0 (as strtod would); overflow is not a finite coordinate.
    std::string e = lower(d);
    const std::size_t x = e.find('e');
    const bool negative_exponent = x != std::string::npos && x + 1 < e.size() && e[x + 1] == '-';
    if (!negative_exponent) return Number::NonFinite;
    v = 0.0;
    return Number::Ok;
  }
  if (ec != std::errc()) return Number::NotNumber;
  return std::isfinite(v) ? Number::Ok : Number::NonFinite;
}

inline bool parse_integer(std::string_view tok, long long& v) {
  std::string_view d = tok;
  if (d.size() > 1 && d[0] == '+') d.remove_prefix(1);
  const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), v);
  return ec == std::errc() && end == d.data() + d.size() && !d.empty();
}

/// Reads lines with their 1-based numbers; strips '\r' and, when `comment` is non-zero, everything from it.
class LineReader {
 public:
  LineReader(const std::string& path, char comment) : in_(path, std::ios::binary), comment_(comment) {}
  bool next(std::string_view& line) {
    if (!std::getline(in_, text_)) return false;
    ++number_;
    consumed_ += static_cast<long long>(text_.size()) + 1;
    if (comment_ != 0) {
      const auto c = text_.find(comment_);
      if (c != std::string::npos) text_.resize(c);
    }
    if (!text_.empty() && text_.back() == '\r') text_.pop_back();
    line = text_;
    return true;
  }
  /// The next line holding a token (comments and blank lines skipped).
  bool next_tokens(Tokens& t) {
    std::string_view line;
    while (next(line)) {
      t = split(line);
      if (!t.empty()) return true;
    }
    return false;
  }
  long number() const { return number_; }
  long long consumed() const { return consumed_; }

 private:
  std::ifstream in_;
  std::string text_;
  char comment_;
  long number_ = 0;
  long long consumed_ = 0;
};

// The grammars, one file each; every one throws ParseError on the first problem (../syntax.hpp).
MeshSyntax check_stl(const std::string& path, long long size);  // stl.cpp
void check_off(const std::string& path, long long size);        // off.cpp
void check_obj(const std::string& path);                        // obj.cpp
void check_ply(const std::string& path, long long size);        // ply.cpp

}  // namespace ffd::io::detail::mesh_syntax
