// Tests of points files (docs/cli.md): the accepted spellings, every refusal with its file:line, and the
// writer's bit-exact round trip over the whole double range.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/text/points.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using ffd::io::ParseError;

ffd::kernel::PointsN3<double> read_text(const std::string& text) {
  std::istringstream in(text);
  return ffd::io::read_points(in, "pts.txt");
}

/// The refusal of `text`; checks what() starts with "pts.txt:LINE: " and the message contains `expected`.
void check_refusal(const std::string& text, long line, const std::string& expected) {
  INFO("input: " << text);
  try {
    read_text(text);
    FAIL("read_points accepted it");
  } catch (const ParseError& e) {
    INFO("message: " << e.what());
    CHECK(e.line() == line);
    CHECK(std::string(e.what()).rfind("pts.txt:" + std::to_string(line) + ": ", 0) == 0);
    CHECK(e.message().find(expected) != std::string::npos);
  }
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("ffd_points_test-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

TEST_CASE("points_file: reads spaces, tabs, commas, comments, blank lines and CRLF", "[io][points_file]") {
  const auto p = read_text(
      "# header comment\n"
      "1 2 3\n"
      "\n"
      "   \t  \n"
      "4,5,6\n"
      "  7 , 8 ,\t9   # trailing comment, with commas 1,2,3\n"
      "-1.5e2\t+2.25E-1 .5\r\n"
      "1e-400 -0 5e-324\n");
  REQUIRE(p.rows() == 5);
  CHECK(p.row(0) == Eigen::RowVector3d(1, 2, 3));
  CHECK(p.row(1) == Eigen::RowVector3d(4, 5, 6));
  CHECK(p.row(2) == Eigen::RowVector3d(7, 8, 9));
  CHECK(p.row(3) == Eigen::RowVector3d(-150, 0.225, 0.5));
  // Underflow reads as 0 (as strtod would); the smallest subnormal survives.
  CHECK(p(4, 0) == 0.0);
  CHECK(std::signbit(p(4, 1)));
  CHECK(p(4, 2) == 5e-324);
}

TEST_CASE("points_file: an empty input, or one of comments only, has no points", "[io][points_file]") {
  CHECK(read_text("").rows() == 0);
  CHECK(read_text("# nothing\n\n   # here\n").rows() == 0);
  CHECK(read_text("1 2 3").rows() == 1);  // no final newline
}

TEST_CASE("points_file: refuses malformed lines, naming file and line", "[io][points_file]") {
  check_refusal("1 2 3\n# c\n\n1 2\n", 4, "expected 3 coordinates (x y z), found 2");
  check_refusal("1 2 3 4\n", 1, "more than 3 coordinates");
  check_refusal("0 0 0\n1,,2,3\n", 2, "an empty coordinate");
  check_refusal(",1 2 3\n", 1, "an empty coordinate");
  check_refusal("1 2 3,\n", 1, "a ',' at the end of the line");
  check_refusal("1 2 abc\n", 1, "coordinate 3 ('abc') is not a number");
  check_refusal("1 2.5.1 3\n", 1, "coordinate 2 ('2.5.1') is not a number");
  check_refusal("1 2 3x\n", 1, "coordinate 3 ('3x') is not a number");
  check_refusal("0x10 2 3\n", 1, "coordinate 1 ('0x10') is not a number");
  check_refusal("++1 2 3\n", 1, "coordinate 1 ('++1') is not a number");
  check_refusal("nan 2 3\n", 1, "coordinate 1 ('nan') is not a finite number");
  check_refusal("1 -inf 3\n", 1, "coordinate 2 ('-inf') is not a finite number");
  check_refusal("1 2 1e999\n", 1, "coordinate 3 ('1e999') is out of range for a double");
  check_refusal("1 2 3\n4 5 6\n7 8 9 # ok\n\n1;2;3\n", 5, "found 1");
}

TEST_CASE("points_file: write then read gives the same doubles bit for bit", "[io][points_file]") {
  std::mt19937_64 rng(3);
  std::vector<double> xyz = {0.0,
                             -0.0,
                             5e-324,
                             -2.2250738585072014e-308,
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             0.1,
                             1.0 / 3.0,
                             1e16,
                             9007199254740993.0,
                             123.456};
  while (xyz.size() < 3 * 100000) {
    const std::uint64_t b = rng();
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) xyz.push_back(v);
  }
  xyz.resize(xyz.size() / 3 * 3);
  const std::size_t n = xyz.size() / 3;
  std::ostringstream out;
  ffd::io::write_points(out, xyz.data(), n);
  REQUIRE(out);
  const std::string text = out.str();
  CHECK(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) == n);
  std::istringstream in(text);
  const auto back = ffd::io::read_points(in, "written");
  REQUIRE(static_cast<std::size_t>(back.rows()) == n);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) differing += bits(back(static_cast<Eigen::Index>(i), c)) != bits(xyz[3 * i + c]);
  CHECK(differing == 0);
}

TEST_CASE("points_file: the shortest round-trip form is the short one people expect", "[io][points_file]") {
  std::string s;
  const auto fmt = [&](double v) {
    s.clear();
    ffd::io::append_round_trip(s, v);
    return s;
  };
  CHECK(fmt(0.1) == "0.1");
  CHECK(fmt(2.0) == "2");
  CHECK(fmt(-0.0) == "-0");
  CHECK(fmt(1.0 / 3.0) == "0.3333333333333333");
  CHECK(fmt(std::numeric_limits<double>::quiet_NaN()) == "nan");
}

TEST_CASE("points_file: files on disk, and write errors leave no file", "[io][points_file]") {
  TempDir dir;
  const std::string path = (dir.path / "p.txt").string();
  const double xyz[] = {1, 2, 3, -4.5, 1e-300, 7};
  ffd::io::write_points(path, xyz, 2);
  const auto back = ffd::io::read_points(path);
  REQUIRE(back.rows() == 2);
  CHECK(back(1, 1) == 1e-300);

  const std::string missing = (dir.path / "none.txt").string();
  CHECK_THROWS_AS(ffd::io::read_points(missing), ffd::io::IoError);
  CHECK_THROWS_AS(ffd::io::read_points(dir.path.string()), ffd::io::IoError);

  const std::string bad_path = (dir.path / "no-such-dir" / "p.txt").string();
  CHECK_THROWS_AS(ffd::io::write_points(bad_path, xyz, 2), ffd::io::IoError);
  CHECK_FALSE(fs::exists(bad_path));

  // A malformed file names its path.
  const std::string bad = (dir.path / "bad.txt").string();
  std::ofstream(bad) << "1 2 3\n1 2\n";
  try {
    ffd::io::read_points(bad);
    FAIL("accepted");
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()) == bad + ":2: expected 3 coordinates (x y z), found 2");
  }
}
