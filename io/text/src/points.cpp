// Points files: a line reader that is strict about what a coordinate is (three finite numbers, separated by
// blanks and at most one comma between two numbers) and a writer of io's round-trip decimals
// (ffd/io/core/text.hpp: std::to_chars' shortest form, guaranteed to read back as the same double).
#include "ffd/io/text/points.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <string_view>
#include <system_error>
#include <vector>

namespace ffd::io {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Parses one whole token as a finite double, or throws ParseError naming the line.
double parse_coordinate(std::string_view token, int which, const std::string& source, long line) {
  const auto bad = [&](const std::string& why) -> ParseError {
    return ParseError(source, "coordinate " + std::to_string(which) + " ('" + std::string(token) + "') " + why, line);
  };
  std::string_view digits = token;
  // from_chars takes no leading '+'; people write it.
  if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-' && digits[1] != '+') digits.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    // from_chars refuses underflow as well as overflow; a value below the smallest subnormal is 0 to a
    // double, as strtod (and any other program) would read it. Overflow stays an error.
    const std::string copy(digits);
    errno = 0;
    v = std::strtod(copy.c_str(), nullptr);
    if (std::isinf(v)) throw bad("is out of range for a double");
  } else if (ec != std::errc() || end != digits.data() + digits.size()) {
    throw bad("is not a number");
  }
  if (!std::isfinite(v)) throw bad("is not a finite number");
  return v;
}

/// Appends the `columns` numbers of `text` (one line, comment already cut; 3 for a point, 6 for a pair) to xyz; blank
/// lines add nothing.
void parse_line(std::string_view text, const std::string& source, long line, std::vector<double>& xyz,
                int columns = 3) {
  const char* const what = columns == 3 ? "x y z" : "x y z x' y' z'";
  std::array<std::string_view, 6> tokens;
  int count = 0;
  bool after_comma = false;
  std::size_t i = 0;
  for (;;) {
    while (i < text.size() && is_blank(text[i])) ++i;
    if (i == text.size()) {
      if (after_comma) throw ParseError(source, "a ',' at the end of the line (expected another coordinate)", line);
      break;
    }
    if (text[i] == ',') {
      if (count == 0 || after_comma) {
        throw ParseError(source, "an empty coordinate (unexpected ',' at column " + std::to_string(i + 1) + ")", line);
      }
      after_comma = true;
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < text.size() && !is_blank(text[i]) && text[i] != ',') ++i;
    if (count == columns) {
      throw ParseError(source, "more than " + std::to_string(columns) + " coordinates (expected \"" + what +
                                   "\" per line)", line);
    }
    tokens[count++] = text.substr(start, i - start);
    after_comma = false;
  }
  if (count == 0) return;
  if (count != columns) {
    throw ParseError(source, "expected " + std::to_string(columns) + " coordinates (" + what + "), found " +
                                 std::to_string(count), line);
  }
  for (int c = 0; c < columns; ++c) xyz.push_back(parse_coordinate(tokens[c], c + 1, source, line));
}

std::vector<double> read_columns(std::istream& in, const std::string& source_name, int columns,
                                 std::vector<long>* lines = nullptr) {
  std::vector<double> xyz;
  std::string text;
  long line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::string_view view(text);
    const std::size_t hash = view.find('#');
    if (hash != std::string_view::npos) view = view.substr(0, hash);
    const std::size_t before = xyz.size();
    parse_line(view, source_name, line, xyz, columns);
    if (lines && xyz.size() != before) lines->push_back(line);
  }
  if (in.bad()) throw IoError(source_name, source_name + ": cannot read: read error");
  return xyz;
}

std::ifstream open_text(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path, path + ": cannot read: is a directory");
  std::ifstream in(path);
  if (!in) throw IoError(path, path + ": cannot read: " + std::strerror(errno));
  return in;
}

}  // namespace

kernel::PointsN3<double> read_points(std::istream& in, const std::string& source_name) {
  const std::vector<double> xyz = read_columns(in, source_name, 3);
  const auto n = static_cast<Eigen::Index>(xyz.size() / 3);
  return Eigen::Map<const kernel::PointsN3<double>>(xyz.data(), n, 3);
}

kernel::PointsN3<double> read_points(const std::string& path) {
  std::ifstream in = open_text(path);
  return read_points(in, path);
}

PointPairs read_point_pairs(std::istream& in, const std::string& source_name, std::vector<long>* lines) {
  if (lines) lines->clear();
  const std::vector<double> v = read_columns(in, source_name, 6, lines);
  const auto n = static_cast<Eigen::Index>(v.size() / 6);
  return Eigen::Map<const PointPairs>(v.data(), n, 6);
}

PointPairs read_point_pairs(const std::string& path, std::vector<long>* lines) {
  std::ifstream in = open_text(path);
  return read_point_pairs(in, path, lines);
}

void write_points(std::ostream& out, const double* xyz, std::size_t n) {
  // Formatted in blocks so a million points cost one buffer, not a million stream insertions.
  constexpr std::size_t kBlock = 4096;
  std::string buf;
  buf.reserve(kBlock * 3 * 25);
  for (std::size_t begin = 0; begin < n && out; begin += kBlock) {
    buf.clear();
    const std::size_t end = std::min(n, begin + kBlock);
    for (std::size_t i = begin; i < end; ++i) {
      append_round_trip(buf, xyz[3 * i]);
      buf += ' ';
      append_round_trip(buf, xyz[3 * i + 1]);
      buf += ' ';
      append_round_trip(buf, xyz[3 * i + 2]);
      buf += '\n';
    }
    out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  }
}

void write_points(const std::string& path, const double* xyz, std::size_t n) {
  write_file_atomically(path, [&](std::ostream& out) { write_points(out, xyz, n); }, false);
}

}  // namespace ffd::io
