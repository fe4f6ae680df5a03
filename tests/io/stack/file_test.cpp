// Tests of the stack file reader and writer (docs/stack-format.md): the format page's example, displacements
// against control points, bit-exact round trips (and the double formatting they rely on), atomic writes, and
// one test per refusal the format page asks for, each checking the message names the field, index and line.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "support/random_lattice.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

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

using ffd::io::ParseError;
using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Vec3;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

const BernsteinLattice& lattice_of(const DeformationStack& stack, std::size_t i) {
  const auto* stage = dynamic_cast<const BernsteinStage*>(&stack.stage(i));
  REQUIRE(stage != nullptr);
  return stage->lattice();
}

/// One bernstein stage of degree d on the box origin + [0,1]^3 scaled by `scale`, zero displacements.
json stage_json(const std::array<int, 3>& d, double scale = 1.0, const std::string& name = "") {
  json s;
  s["type"] = "bernstein";
  if (!name.empty()) s["name"] = name;
  s["origin"] = {0.0, 0.0, 0.0};
  s["axes"] = {{scale, 0.0, 0.0}, {0.0, scale, 0.0}, {0.0, 0.0, scale}};
  s["degree"] = {d[0], d[1], d[2]};
  json disp = json::array();
  for (int p = 0; p < (d[0] + 1) * (d[1] + 1) * (d[2] + 1); ++p) disp.push_back({0.0, 0.0, 0.0});
  s["displacements"] = disp;
  return s;
}

/// A valid two-stage document: stage 0 degree [2,1,1], stage 1 degree [3,3,3].
json two_stage_doc() {
  json doc;
  doc["format"] = "ffd-stack";
  doc["version"] = 1;
  doc["units"] = "mm";
  doc["stages"] = {stage_json({2, 1, 1}, 4.0, "first"), stage_json({3, 3, 3}, 2.0, "second")};
  return doc;
}

/// 1-based line of the n-th (0-based) occurrence of `needle` in text.
long line_of(const std::string& text, const std::string& needle, int occurrence = 0) {
  std::size_t pos = std::string::npos;
  std::size_t from = 0;
  for (int i = 0; i <= occurrence; ++i) {
    pos = text.find(needle, from);
    REQUIRE(pos != std::string::npos);
    from = pos + 1;
  }
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

/// Parses text that must be refused; returns the error.
ParseError refusal(const std::string& text, const std::string& source = "test.json") {
  try {
    ffd::io::parse_stack(text, source);
  } catch (const ParseError& e) {
    return e;
  }
  FAIL("parse_stack accepted a file it must refuse:\n" << text);
  throw std::logic_error("unreachable");
}

/// Checks the refusal's message contains `expected` and what() is "SOURCE:LINE: message".
void check_refusal(const std::string& text, const std::string& expected, long expected_line) {
  const ParseError e = refusal(text);
  INFO("message: " << e.what());
  CHECK(e.message().find(expected) != std::string::npos);
  CHECK(e.line() == expected_line);
  CHECK(std::string(e.what()).rfind("test.json:" + std::to_string(expected_line) + ": ", 0) == 0);
}

/// A temporary directory removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("ffd_io_test-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(std::random_device{}()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// A lattice whose control points exercise the whole double format: random mantissas, exponents over a wide
// range, negative zero, subnormal-sized offsets. The frame stays a general well-conditioned one.
BernsteinLattice adversarial_lattice(ffd::test::Rng& rng) {
  const Frame frame = ffd::test::random_frame(rng);
  const auto degree = ffd::test::random_degree(rng, 1, 4);
  BernsteinLattice lattice(frame, degree);
  std::uniform_int_distribution<std::uint64_t> mantissa(0, (std::uint64_t{1} << 52) - 1);
  std::uniform_int_distribution<int> exponent(1023 - 60, 1023 + 60);  // |x| in about [1e-18, 1e18]
  std::vector<Vec3> points = lattice.control_points();
  for (Vec3& p : points) {
    for (int c = 0; c < 3; ++c) {
      const int kind = static_cast<int>(rng() % 8);
      if (kind == 0) {
        p[c] = -0.0;
      } else if (kind == 1) {
        p[c] = 5e-324 * static_cast<double>(rng() % 1000);  // a subnormal
      } else if (kind >= 3) {  // kind 2 keeps the rest position
        const std::uint64_t b = (rng() % 2) << 63 | static_cast<std::uint64_t>(exponent(rng)) << 52 | mantissa(rng);
        std::memcpy(&p[c], &b, sizeof b);
      }
    }
  }
  return BernsteinLattice(frame, degree, points);
}

}  // namespace

TEST_CASE("stack_json: reads the example of docs/stack-format.md", "[io][stack_json]") {
  // The example of the format page, with its 64 zero displacements written out.
  std::string text = R"({
  "format": "ffd-stack",
  "version": 1,
  "units": "mm",
  "stages": [
    {
      "type": "bernstein",
      "name": "mouthpiece",
      "origin": [0, 0, 0],
      "axes": [[10, 0, 0], [0, 4, 0], [0, 0, 2]],
      "degree": [3, 3, 3],
      "displacements": [)";
  for (int p = 0; p < 64; ++p) text += (p == 0 ? "[0, 0, 0]" : ", [0, 0, 0]");
  text += "]\n    }\n  ]\n}\n";

  const DeformationStack stack = ffd::io::parse_stack(text, "example.json");
  REQUIRE(stack.size() == 1);
  CHECK(stack.units() == "mm");
  CHECK(stack.stage(0).type() == "bernstein");
  CHECK(stack.stage(0).name() == "mouthpiece");
  const BernsteinLattice& lat = lattice_of(stack, 0);
  CHECK(lat.degree() == ffd::kernel::Degree{3, 3, 3});
  CHECK(lat.frame().origin() == Vec3::Zero());
  CHECK(lat.frame().axes().col(0) == Vec3(10, 0, 0));  // axes are S, T, U: columns of M
  CHECK(lat.frame().axes().col(1) == Vec3(0, 4, 0));
  CHECK(lat.frame().axes().col(2) == Vec3(0, 0, 2));
  // Zero displacements are the rest positions X0 + (i/l) S + (j/m) T + (k/n) U, k fastest.
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; j <= 3; ++j)
      for (int k = 0; k <= 3; ++k) {
        const Vec3 expected(10.0 * i / 3.0, 4.0 * j / 3.0, 2.0 * k / 3.0);
        const Vec3 got = lat.control_points()[static_cast<std::size_t>((i * 4 + j) * 4 + k)];
        // Rest positions are computed, not read: allow the rounding of one product and sum per coordinate.
        constexpr double kRestRounding = 4 * std::numeric_limits<double>::epsilon() * 10.0;
        CHECK((got - expected).norm() <= kRestRounding);
      }
}

TEST_CASE("stack_json: units default to mm, name is optional, an empty stages list is the identity",
          "[io][stack_json]") {
  json doc = two_stage_doc();
  doc.erase("units");
  doc["stages"][1].erase("name");
  const DeformationStack stack = ffd::io::parse_stack(doc.dump(2), "t.json");
  CHECK(stack.units() == "mm");
  CHECK(stack.stage(0).name() == "first");
  CHECK(stack.stage(1).name().empty());

  doc["units"] = "inch";
  CHECK(ffd::io::parse_stack(doc.dump(), "t.json").units() == "inch");

  json empty = two_stage_doc();
  empty["stages"] = json::array();
  const DeformationStack none = ffd::io::parse_stack(empty.dump(), "t.json");
  CHECK(none.empty());
  const Vec3 x(0.3, -7.0, 2.5);
  CHECK(none.map(x) == x);
}

TEST_CASE("stack_json: displacements and control_points describe the same lattice", "[io][stack_json]") {
  ffd::test::Rng rng(20240601);
  for (int trial = 0; trial < 20; ++trial) {
    const Frame frame = ffd::test::random_frame(rng);
    const auto degree = ffd::test::random_degree(rng, 1, 4);
    const BernsteinLattice lattice = ffd::test::random_global_lattice(rng, frame, degree, 0.3);
    INFO("trial " << trial);

    json stage;
    stage["type"] = "bernstein";
    stage["origin"] = {frame.origin().x(), frame.origin().y(), frame.origin().z()};
    stage["axes"] = json::array();
    for (int c = 0; c < 3; ++c) stage["axes"].push_back({frame.axes()(0, c), frame.axes()(1, c), frame.axes()(2, c)});
    stage["degree"] = {degree[0], degree[1], degree[2]};
    json points = json::array();
    json displacements = json::array();
    for (int i = 0; i <= degree[0]; ++i)
      for (int j = 0; j <= degree[1]; ++j)
        for (int k = 0; k <= degree[2]; ++k) {
          const Vec3 p = lattice.control_point(i, j, k);
          // The oracle's rest position, written from the format page (not the kernel's rest_position).
          const Vec3 rest = frame.origin() + (double(i) / degree[0]) * frame.axes().col(0) +
                            (double(j) / degree[1]) * frame.axes().col(1) + (double(k) / degree[2]) * frame.axes().col(2);
          const Vec3 d = p - rest;
          points.push_back({p.x(), p.y(), p.z()});
          displacements.push_back({d.x(), d.y(), d.z()});
        }
    json doc_points = {{"format", "ffd-stack"}, {"version", 1}, {"stages", {stage}}};
    doc_points["stages"][0]["control_points"] = points;
    json doc_disp = {{"format", "ffd-stack"}, {"version", 1}, {"stages", {stage}}};
    doc_disp["stages"][0]["displacements"] = displacements;

    const DeformationStack a = ffd::io::parse_stack(doc_points.dump(), "points.json");
    const DeformationStack b = ffd::io::parse_stack(doc_disp.dump(), "disp.json");
    const auto& pa = lattice_of(a, 0).control_points();
    const auto& pb = lattice_of(b, 0).control_points();
    REQUIRE(pa.size() == pb.size());
    const double scale = frame.diameter() + frame.origin().norm();
    // d = p - rest then rest' + d: two roundings of size eps * scale, plus the two ways of computing rest.
    const double kTolerance = 16 * std::numeric_limits<double>::epsilon() * scale;
    for (std::size_t p = 0; p < pa.size(); ++p) {
      CHECK(pa[p] == lattice.control_points()[p]);  // control_points are taken verbatim
      CHECK((pa[p] - pb[p]).norm() <= kTolerance);
    }
  }
}

TEST_CASE("stack_json: nlohmann's dump of a double reads back bit for bit", "[io][stack_json]") {
  // The writer relies on this; check it on random bit patterns over the whole finite range and on the edges.
  std::mt19937_64 rng(7);
  std::vector<double> values = {0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 2.2250738585072009e-308,
                                std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                                0.1, 1.0 / 3.0, 1e16, 123456789012345678.0, 9007199254740993.0};
  while (values.size() < 200000) {
    const std::uint64_t b = rng();
    double v;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  std::size_t mismatches = 0;
  for (double v : values) {
    const std::string text = nlohmann::json(v).dump();
    const double back = nlohmann::json::parse(text).get<double>();
    if (bits(back) != bits(v)) {
      if (mismatches++ < 5) UNSCOPED_INFO(text << " read back as " << nlohmann::json(back).dump());
    }
  }
  CHECK(mismatches == 0);
}

TEST_CASE("stack_json: write then read gives the same stack bit for bit", "[io][stack_json]") {
  ffd::test::Rng rng(99);
  for (int trial = 0; trial < 50; ++trial) {
    DeformationStack stack;
    const int n_stages = 1 + static_cast<int>(rng() % 3);
    for (int s = 0; s < n_stages; ++s) {
      const std::string name = s == 0 ? std::string() : "stage \"" + std::to_string(s) + "\" \xC3\xA9\\\n\ttab";
      stack.push_back(std::make_unique<BernsteinStage>(adversarial_lattice(rng), name));
    }
    stack.set_units(trial % 2 ? "mm" : "µm");

    const std::string text = ffd::io::stack_to_json(stack);
    const DeformationStack back = ffd::io::parse_stack(text, "roundtrip.json");
    INFO("trial " << trial);
    REQUIRE(back.size() == stack.size());
    CHECK(back.units() == stack.units());
    for (std::size_t s = 0; s < stack.size(); ++s) {
      CHECK(back.stage(s).name() == stack.stage(s).name());
      const BernsteinLattice& a = lattice_of(stack, s);
      const BernsteinLattice& b = lattice_of(back, s);
      CHECK(b.degree() == a.degree());
      for (int r = 0; r < 3; ++r) {
        CHECK(bits(b.frame().origin()[r]) == bits(a.frame().origin()[r]));
        for (int c = 0; c < 3; ++c) CHECK(bits(b.frame().axes()(r, c)) == bits(a.frame().axes()(r, c)));
      }
      REQUIRE(b.control_points().size() == a.control_points().size());
      std::size_t differing = 0;
      for (std::size_t p = 0; p < a.control_points().size(); ++p)
        for (int c = 0; c < 3; ++c) differing += bits(b.control_points()[p][c]) != bits(a.control_points()[p][c]);
      CHECK(differing == 0);
    }
    // The writer is a fixed point: writing what was read gives the same text.
    CHECK(ffd::io::stack_to_json(back) == text);
  }
}

TEST_CASE("stack_json: the writer emits control_points, one per line, and the documented fields", "[io][stack_json]") {
  DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(
      BernsteinLattice(Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 2, 3)), {1, 2, 3}), "body"));
  const std::string text = ffd::io::stack_to_json(stack);
  const json doc = json::parse(text);
  CHECK(doc["format"] == "ffd-stack");
  CHECK(doc["version"] == 1);
  CHECK(doc["units"] == "mm");
  REQUIRE(doc["stages"].size() == 1);
  const json& s = doc["stages"][0];
  CHECK(s["type"] == "bernstein");
  CHECK(s["name"] == "body");
  CHECK(s["degree"] == json::array({1, 2, 3}));
  CHECK_FALSE(s.contains("displacements"));
  REQUIRE(s["control_points"].size() == 2 * 3 * 4);
  // One control point per line: the array has as many lines as points, plus its brackets.
  CHECK(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) >= 2 * 3 * 4);
}

TEST_CASE("stack_json: write_stack replaces the file atomically and fails without leaving a file",
          "[io][stack_json]") {
  TempDir dir;
  DeformationStack stack;
  stack.push_back(std::make_unique<BernsteinStage>(
      BernsteinLattice(Frame::axis_aligned(Vec3(-1, -1, -1), Vec3(1, 1, 1)), {2, 2, 2})));
  const std::string path = (dir.path / "stack.json").string();
  {
    std::ofstream old(path);
    old << std::string(100000, 'x');  // longer than the new content: a non-truncating write would leave a tail
  }
  ffd::io::write_stack(stack, path);
  const DeformationStack back = ffd::io::read_stack(path);
  CHECK(lattice_of(back, 0).control_points() == lattice_of(stack, 0).control_points());
  // Only the target remains in the directory (no temporary left beside it).
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);

  const std::string bad = (dir.path / "missing-dir" / "stack.json").string();
  CHECK_THROWS_AS(ffd::io::write_stack(stack, bad), ffd::io::IoError);
  CHECK_FALSE(fs::exists(bad));
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);
}

TEST_CASE("stack_json: read_stack names the file it cannot read", "[io][stack_json]") {
  TempDir dir;
  const std::string missing = (dir.path / "nope.json").string();
  try {
    ffd::io::read_stack(missing);
    FAIL("read_stack accepted a missing file");
  } catch (const ParseError&) {
    FAIL("a missing file is an IoError, not a ParseError");
  } catch (const ffd::io::IoError& e) {
    CHECK(e.path() == missing);
    CHECK(std::string(e.what()).find(missing + ": cannot read") == 0);
  }
  CHECK_THROWS_AS(ffd::io::read_stack(dir.path.string()), ffd::io::IoError);

  // A malformed file read from disk reports the path given.
  const std::string bad = (dir.path / "bad.json").string();
  std::ofstream(bad) << "{\"format\": \"ffd-stack\",\n \"version\": 7, \"stages\": []}";
  try {
    ffd::io::read_stack(bad);
    FAIL("read_stack accepted version 7");
  } catch (const ParseError& e) {
    CHECK(e.path() == bad);
    CHECK(e.line() == 2);
    CHECK(std::string(e.what()) == bad + ":2: version 7 is not supported (this reader knows version 1)");
  }
}

TEST_CASE("stack_json: refuses an unknown or missing format", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["format"] = "ffd-lattice";
  std::string text = doc.dump(2);
  check_refusal(text, "format is \"ffd-lattice\", expected \"ffd-stack\"", line_of(text, "\"format\""));

  doc["format"] = 1;
  text = doc.dump(2);
  check_refusal(text, "format is an integer, expected \"ffd-stack\"", line_of(text, "\"format\""));

  doc.erase("format");
  check_refusal(doc.dump(2), "missing field format", 1);
}

TEST_CASE("stack_json: refuses a version it does not know", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["version"] = 2;
  // A newer file may carry new fields: the version is reported, not the unknown field.
  doc["stages"][0]["twist_angle"] = 3;
  std::string text = doc.dump(2);
  check_refusal(text, "version 2 is not supported (this reader knows version 1)", line_of(text, "\"version\""));

  doc["version"] = "1";
  text = doc.dump(2);
  check_refusal(text, "version must be an integer", line_of(text, "\"version\""));
  doc["version"] = 1.0;
  text = doc.dump(2);
  check_refusal(text, "version must be an integer", line_of(text, "\"version\""));
  doc.erase("version");
  check_refusal(doc.dump(2), "missing field version", 1);
}

TEST_CASE("stack_json: refuses wrong array lengths, naming the field, index and expected count",
          "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["stages"][1]["displacements"].erase(63);
  std::string text = doc.dump(2);
  check_refusal(text, "stages[1].displacements has 63 entries, expected 64 for degree [3,3,3]",
                line_of(text, "\"displacements\"", 1));

  doc = two_stage_doc();
  doc["stages"][0]["control_points"] = doc["stages"][0]["displacements"];
  doc["stages"][0].erase("displacements");
  doc["stages"][0]["control_points"].push_back({0, 0, 0});
  text = doc.dump(2);
  check_refusal(text, "stages[0].control_points has 13 entries, expected 12 for degree [2,1,1]",
                line_of(text, "\"control_points\""));

  doc = two_stage_doc();
  doc["stages"][1]["displacements"][17] = {0.0, 1.0};
  text = doc.dump(2);
  // dump(2) puts every number on its own line: entry 17 of stage 1 opens 18 entries after the array.
  {
    const ParseError e = refusal(text);
    CHECK(e.message() == "stages[1].displacements[17] has 2 entries, expected 3 ([x, y, z])");
  }

  doc = two_stage_doc();
  doc["stages"][0]["origin"] = {1.0, 2.0};
  text = doc.dump(2);
  check_refusal(text, "stages[0].origin has 2 entries, expected 3", line_of(text, "\"origin\""));

  doc = two_stage_doc();
  doc["stages"][0]["axes"].erase(2);
  text = doc.dump(2);
  check_refusal(text, "stages[0].axes has 2 entries, expected 3 ([S, T, U])", line_of(text, "\"axes\""));

  doc = two_stage_doc();
  doc["stages"][1]["axes"][1].push_back(0.0);
  text = doc.dump(2);
  check_refusal(text, "stages[1].axes[1] has 4 entries, expected 3", line_of(text, "\"axes\"", 1) + 6);

  doc = two_stage_doc();
  doc["stages"][0]["degree"] = {2, 1};
  text = doc.dump(2);
  check_refusal(text, "stages[0].degree has 2 entries, expected 3 ([l, m, n])", line_of(text, "\"degree\""));
}

TEST_CASE("stack_json: refuses numbers a double cannot hold and values that are not numbers", "[io][stack_json]") {
  const json doc = two_stage_doc();
  std::string text = doc.dump(2);
  // Stage 0's origin is [0.0, 0.0, 0.0] on four lines; make its second coordinate overflow.
  const std::size_t at = text.find("0.0", text.find("\"origin\""));
  std::string overflow = text;
  overflow.replace(text.find("0.0", at + 1), 3, "1e999");
  check_refusal(overflow, "stages[0].origin[1] is not a finite number (1e999 overflows a double)",
                line_of(text, "\"origin\"") + 2);
  std::string negative = text;
  negative.replace(at, 3, "-2e400");
  check_refusal(negative, "stages[0].origin[0] is not a finite number (-2e400 overflows a double)",
                line_of(text, "\"origin\"") + 1);
  // JSON has no NaN or Infinity literals: those are syntax errors, still located.
  std::string nan = text;
  nan.replace(at, 3, "NaN");
  check_refusal(nan, "invalid JSON", line_of(text, "\"origin\"") + 1);

  json d = two_stage_doc();
  d["stages"][1]["displacements"][5][2] = "0.5";
  check_refusal(d.dump(), "stages[1].displacements[5][2] must be a number, not a string", 1);
  d = two_stage_doc();
  d["stages"][0]["axes"][0][0] = nullptr;
  check_refusal(d.dump(), "stages[0].axes[0][0] must be a number, not null", 1);
  d = two_stage_doc();
  d["units"] = 5;
  check_refusal(d.dump(), "units must be a string, not an integer", 1);
  d = two_stage_doc();
  d["stages"][1]["name"] = json::array();
  check_refusal(d.dump(), "stages[1].name must be a string, not an array", 1);
}

TEST_CASE("stack_json: refuses a degenerate frame and says which stage", "[io][stack_json]") {
  json doc = two_stage_doc();
  // U = S + T: the axes span a plane.
  doc["stages"][1]["axes"] = {{2.0, 0.0, 0.0}, {0.0, 2.0, 0.0}, {2.0, 2.0, 0.0}};
  std::string text = doc.dump(2);
  check_refusal(text, "stages[1] has a degenerate frame", line_of(text, "\"axes\"", 1));

  // Nearly degenerate: |det| / (|S||T||U|) = 1e-12, below the kernel's threshold (Frame::kDegenerate = 1e-9).
  doc = two_stage_doc();
  doc["stages"][0]["axes"] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {1.0, 1.0, 1e-12}};
  text = doc.dump(2);
  check_refusal(text, "stages[0] has a degenerate frame", line_of(text, "\"axes\""));

  // A zero axis.
  doc = two_stage_doc();
  doc["stages"][0]["axes"][2] = {0.0, 0.0, 0.0};
  check_refusal(doc.dump(), "stages[0] has a degenerate frame", 1);

  // A sheared but well-conditioned frame is accepted.
  doc = two_stage_doc();
  doc["stages"][0]["axes"] = {{1.0, 0.0, 0.0}, {0.9, 0.5, 0.0}, {0.3, 0.2, 0.1}};
  CHECK_NOTHROW(ffd::io::parse_stack(doc.dump(), "t.json"));
}

TEST_CASE("stack_json: refuses a degree below 1 or above kMaxDegree, or not an integer", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["stages"][0]["degree"][1] = 0;
  check_refusal(doc.dump(), "stages[0].degree[1] is 0, must be between 1 and 12", 1);
  doc["stages"][0]["degree"][1] = -3;
  check_refusal(doc.dump(), "stages[0].degree[1] is -3, must be between 1 and 12", 1);
  doc["stages"][0]["degree"][1] = ffd::kernel::kMaxDegree + 1;
  check_refusal(doc.dump(), "stages[0].degree[1] is 13, must be between 1 and 12", 1);
  doc["stages"][0]["degree"][1] = 1.5;
  check_refusal(doc.dump(), "stages[0].degree[1] must be an integer, not a number", 1);
  // The degree is checked before the array length, so the message is about the degree.
  doc["stages"][0]["degree"][1] = 0;
  std::string text = doc.dump(2);
  check_refusal(text, "stages[0].degree[1] is 0", line_of(text, "\"degree\"") + 2);
  // The last entry of a multi-line array: the parser has read the newline after it, the line is still its own.
  doc = two_stage_doc();
  doc["stages"][0]["degree"][2] = 0;
  text = doc.dump(2);
  check_refusal(text, "stages[0].degree[2] is 0", line_of(text, "\"degree\"") + 3);
}

TEST_CASE("stack_json: refuses both or neither of control_points and displacements", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["stages"][1]["control_points"] = doc["stages"][1]["displacements"];
  std::string text = doc.dump(2);
  check_refusal(text, "stages[1] has both control_points and displacements; give exactly one",
                line_of(text, "\"type\"", 1) - 1);
  doc = two_stage_doc();
  doc["stages"][0].erase("displacements");
  check_refusal(doc.dump(), "stages[0] has neither control_points nor displacements; give exactly one", 1);
}

TEST_CASE("stack_json: refuses a stage type it does not know, naming it", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["stages"][1]["type"] = "wibble";
  std::string text = doc.dump(2);
  check_refusal(text, "stages[1].type \"wibble\" is not a stage type this reader knows (it knows: bernstein, twist, taper, "
                "bend, stretch, blend, skin, shape_by_example)", line_of(text, "\"wibble\""));
  doc["stages"][1].erase("type");
  check_refusal(doc.dump(), "missing field stages[1].type", 1);
  doc = two_stage_doc();
  doc["stages"][0] = "bernstein";
  check_refusal(doc.dump(), "stages[0] must be an object, not a string", 1);
}

TEST_CASE("stack_json: refuses unknown and duplicate fields", "[io][stack_json]") {
  json doc = two_stage_doc();
  doc["stages"][0]["orgin"] = {0, 0, 0};  // a typo must not be silently ignored
  std::string text = doc.dump(2);
  check_refusal(text, "unknown field stages[0].orgin", line_of(text, "\"orgin\""));
  doc = two_stage_doc();
  doc["comment"] = "hello";
  text = doc.dump(2);
  check_refusal(text, "unknown field comment", line_of(text, "\"comment\""));

  // nlohmann alone keeps the last of duplicate keys; the reader refuses them.
  text = two_stage_doc().dump(2);
  const std::size_t deg = text.find("\"degree\"");
  text.insert(deg, "\"degree\": [1, 1, 1],\n");
  check_refusal(text, "duplicate field stages[0].degree", line_of(text, "\"degree\"") + 1);
}

TEST_CASE("stack_json: refuses JSON syntax errors with line and column", "[io][stack_json]") {
  check_refusal("{\n  \"format\": \"ffd-stack\",\n  \"version\": 1,,\n  \"stages\": []\n}",
                "invalid JSON at column 16", 3);
  check_refusal("", "empty file", 1);
  check_refusal(" \n\t\n", "empty file", 1);
  check_refusal("{\"format\": \"ffd-stack\",\n\"version\": 1,\n\"stages\": [\n", "unexpected end of input", 4);
  check_refusal("{\"format\": \"ffd-stack\", \"version\": 1, \"stages\": []}\ntrailing", "invalid JSON", 2);
  check_refusal("{\"format\": 'ffd-stack'}", "invalid JSON at column 12", 1);
  check_refusal("[1, 2, 3]", "the top level must be a JSON object", 1);
  json doc = two_stage_doc();
  doc["stages"] = {{"type", "bernstein"}};
  check_refusal(doc.dump(), "stages must be an array, not an object", 1);
}
