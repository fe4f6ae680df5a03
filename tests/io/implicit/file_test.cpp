// Implicit-solid files: the documented example parses to the function it describes, write/read round trips are
// exact, every kind of bad input is refused with a message naming the field (and its line), deep nesting loads.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/io/solid/file.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

using ffd::io::ParseError;
using ffd::io::parse_implicit;
using ffd::kernel::Vec3;
using ffd::solids::CsgOperation;
using ffd::solids::ImplicitFunction;
using ffd::solids::ImplicitShape;
using ffd::solids::RigidTransform;

namespace {

std::string wrap(const std::string& solid) {
  return "{\n  \"format\": \"ffd-implicit\",\n  \"version\": 1,\n  \"solid\": " + solid + "\n}\n";
}

/// The message of the ParseError `text` raises (fails the test if it parses).
std::string error_of(const std::string& text, long* line = nullptr) {
  try {
    parse_implicit(text, "in.json");
  } catch (const ParseError& e) {
    if (line) *line = e.line();
    return e.what();
  }
  FAIL("expected a ParseError for: " << text);
  return "";
}

/// The first JSON example of a page of the repository (docs/implicit-format.md, README.md), extracted so the page
/// cannot drift from the code.
std::string documented_example(const std::string& page_path = "docs/implicit-format.md") {
  std::ifstream in(std::string(FFD_TEST_DATA_DIR) + "/../../" + page_path);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string page = ss.str();
  const auto a = page.find("```json\n");
  const auto b = page.find("```", a + 8);
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  return page.substr(a + 8, b - a - 8);
}

}  // namespace

TEST_CASE("implicit json: the README's example is the paper's bar with a hole", "[solids][implicit][io]") {
  const ImplicitFunction f(parse_implicit(documented_example("README.md"), "README.md"));
  const ImplicitShape bar = ImplicitShape::rounded_box(Vec3(90, 14, 9), 6);
  const ImplicitShape hole = ImplicitShape::cylinder(4, 20).placed(RigidTransform::translate(Vec3(60, 0, 0)) *
                                                                    RigidTransform::rotate(Vec3(1, 0, 0), 90));
  const ImplicitFunction expected(ImplicitShape::combine(CsgOperation::Difference, {bar, hole}));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), 0.2 * u(rng), 0.15 * u(rng));
    CHECK(f.value(p) == Approx(expected.value(p)).margin(1e-12));
  }
  CHECK(f.value(Vec3(60, 0, 0)) > 0);  // in the hole
  CHECK(f.value(Vec3(0, 0, 0)) < 0);   // in the bar
}

TEST_CASE("implicit json: the documented example describes the expected CSG function", "[solids][implicit][io]") {
  const ImplicitFunction f(parse_implicit(documented_example(), "implicit-format.md"));
  const ImplicitShape bar = ImplicitShape::rounded_box(Vec3(100, 15, 10), 6);
  const ImplicitShape hole = ImplicitShape::cylinder(4, 20).placed(RigidTransform::translate(Vec3(60, 0, 0)) *
                                                                    RigidTransform::rotate(Vec3(1, 0, 0), 90));
  const ImplicitShape bumps = ImplicitShape::combine(
      CsgOperation::Union, {ImplicitShape::sphere(5).placed(RigidTransform::translate(Vec3(-80, 0, 10))),
                            ImplicitShape::torus(8, 2).placed(RigidTransform::translate(Vec3(-80, 0, -10)))});
  const ImplicitFunction g(ImplicitShape::combine(CsgOperation::Difference, {bar, hole, bumps}));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-120, 120);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng) / 4, u(rng) / 4);
    REQUIRE(f.value(p) == Approx(g.value(p)).margin(1e-12));
  }
  CHECK(f.value(Vec3(60, 0, 0)) > 0.0);   // the hole
  CHECK(f.value(Vec3(0, 0, 0)) < 0.0);    // the bar
}

TEST_CASE("implicit json: write then read gives the same function", "[solids][implicit][io]") {
  const ImplicitShape s = ImplicitShape::combine(
      CsgOperation::Intersection,
      {ImplicitShape::superellipsoid(Vec3(1.1, 0.7, 0.3), 3.7).placed(RigidTransform::rotate(Vec3(0.3, -1, 2), 17.3)),
       ImplicitShape::capsule(0.3, 0.9).placed(RigidTransform::translate(Vec3(0.1, 1.0 / 3.0, -0.2))),
       ImplicitShape::combine(CsgOperation::Union, {ImplicitShape::box(Vec3(1, 2, 3)), ImplicitShape::sphere(0.1)})
           .placed(RigidTransform::translate(Vec3(1, 0, 0)))
           .placed(RigidTransform::rotate(Vec3(0, 0, 1), 30))});
  const std::string text = ffd::io::implicit_to_json(s);
  const ImplicitShape back = parse_implicit(text, "round.json");
  // Sizes and translations are shortest round-trip decimals: they come back bit for bit.
  CHECK(back.program().size() == s.program().size());
  const ImplicitFunction f(s), g(back);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2, 2);
  // Rotations pass through axis-angle form, so agreement is to rounding, not bits.
  constexpr double kAxisAngleRounding = 1e-13;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    REQUIRE(f.value(p) == Approx(g.value(p)).margin(kAxisAngleRounding));
  }
}

TEST_CASE("implicit json: unknown primitives, fields and bad values are refused naming the field and line",
          "[solids][implicit][io]") {
  long line = 0;
  std::string m = error_of(wrap("{\"type\": \"cone\", \"radius\": 1}"), &line);
  CHECK_THAT(m, Catch::Contains("solid.type \"cone\" is not a known primitive"));
  CHECK_THAT(m, Catch::Contains("rounded_box"));
  CHECK(line == 4);

  m = error_of(wrap("{\n \"type\": \"sphere\",\n \"radus\": 1\n}"), &line);
  CHECK_THAT(m, Catch::Contains("unknown field solid.radus"));
  CHECK(line == 6);

  m = error_of(wrap("{\"type\": \"union\", \"children\": [{\"type\": \"sphere\", \"radius\": 1},\n"
                    "{\"type\": \"sphere\", \"radius\": -2}]}"),
               &line);
  CHECK_THAT(m, Catch::Contains("solid.children[1]"));
  CHECK_THAT(m, Catch::Contains("radius"));
  CHECK(line == 5);

  CHECK_THAT(error_of(wrap("{\"type\": \"box\", \"half_extents\": [1, 2]}")),
             Catch::Contains("solid.half_extents must be an array of 3 numbers, it has 2"));
  CHECK_THAT(error_of(wrap("{\"type\": \"torus\", \"major_radius\": 1, \"minor_radius\": 2}")),
             Catch::Contains("minor radius"));
  CHECK_THAT(error_of(wrap("{\"type\": \"sphere\"}")), Catch::Contains("missing field solid.radius"));
  CHECK_THAT(error_of(wrap("{\"type\": \"sphere\", \"radius\": \"big\"}")), Catch::Contains("solid.radius must be a number"));
  CHECK_THAT(error_of(wrap("{\"type\": \"sphere\", \"radius\": 1e999}")), Catch::Contains("solid.radius is not a finite number (1e999 overflows a double)"));
  CHECK_THAT(error_of(wrap("{\"type\": \"sphere\", \"radius\": 1, \"radius\": 2}")), Catch::Contains("duplicate field solid.radius"));
  CHECK_THAT(error_of(wrap("{\"type\": \"union\", \"children\": []}")), Catch::Contains("non-empty array"));
  CHECK_THAT(error_of(wrap("{\"type\": \"sphere\", \"radius\": 1, \"rotate\": {\"axis\": [0,0,0], \"degrees\": 3}}")),
             Catch::Contains("zero vector"));
  CHECK_THAT(error_of("{\"format\": \"ffd-stack\", \"version\": 1, \"stages\": []}"), Catch::Contains("--stack"));
  CHECK_THAT(error_of("{\"format\": \"ffd-implicit\", \"version\": 2, \"solid\": {}}"), Catch::Contains("version 2 is not supported"));
  CHECK_THAT(error_of("{\"format\": \"ffd-implicit\", \"version\": 1, \"solid\": {\"type\": \"sphere\", \"radius\": 1}, \"extra\": 0}"),
             Catch::Contains("unknown field extra"));
  m = error_of("{\"format\": \"ffd-implicit\",\n \"version\": 1,\n \"solid\": {\"type\": \"sphere\" \"radius\": 1}}", &line);
  CHECK_THAT(m, Catch::Contains("invalid JSON"));
  CHECK(line == 3);
}

TEST_CASE("implicit json: deeply nested CSG loads without recursion", "[solids][implicit][io]") {
  constexpr int kDepth = 20000;  // a recursive reader would need far more than the default stack
  std::string text = "{\"format\": \"ffd-implicit\", \"version\": 1, \"solid\": ";
  for (int i = 0; i < kDepth; ++i) text += "{\"type\": \"union\", \"children\": [{\"type\": \"sphere\", \"radius\": 1}, ";
  text += "{\"type\": \"sphere\", \"radius\": 2}";
  for (int i = 0; i < kDepth; ++i) text += "]}";
  text += "}";
  const ImplicitShape s = parse_implicit(text, "deep.json");
  CHECK(s.depth() == kDepth + 1);
  CHECK(ImplicitFunction(s).value(Vec3(0, 0, 0)) == Approx(-2.0));
  // Too deep for the writer's nlohmann dump: refused before anything is written.
  CHECK_THROWS_AS(ffd::io::implicit_to_json(s), ffd::kernel::InvalidArgument);
}

TEST_CASE("implicit json: load_implicit_solid reads a file and a missing file is an IoError", "[solids][implicit][io]") {
  const std::string dir = std::string(FFD_BINARY_DIR) + "/test-volume-tmp";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/sphere.json";
  ffd::io::write_implicit(ImplicitShape::sphere(2.5), path);
  const auto solid = ffd::io::load_implicit_solid(path, {});
  CHECK(solid->kind() == "implicit");
  CHECK(solid->bounds().hi.x() == Approx(2.5));
  CHECK_THROWS_AS(ffd::io::read_implicit(dir + "/missing.json"), ffd::io::IoError);
}

TEST_CASE("implicit json: a rotation axis of extreme magnitude is a direction, not an error or a crash",
          "[solids][implicit][io][fuzz]") {
  // Found by fuzz_implicit_json: (6, 1, 1e308) overflowed the plain norm; the reader then let the kernel's
  // InvalidArgument escape instead of a ParseError. The axis is a direction: about z, within rounding.
  std::ifstream in(std::string(FFD_TEST_DATA_DIR) + "/fuzz-regressions/implicit_huge_axis.json", std::ios::binary);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const ImplicitShape shape = parse_implicit(ss.str(), "implicit_huge_axis.json");
  const RigidTransform about_z = RigidTransform::rotate(Vec3(0, 0, 1), 30);
  const auto& prog = shape.program();
  REQUIRE(prog.size() == 3);
  CHECK((prog[0].placement.rotation - about_z.rotation).cwiseAbs().maxCoeff() < 1e-15);

  const RigidTransform tiny = RigidTransform::rotate(Vec3(1e-200, 0, 0), 90);
  CHECK((tiny.rotation - RigidTransform::rotate(Vec3(1, 0, 0), 90).rotation).cwiseAbs().maxCoeff() < 1e-15);
  CHECK_THROWS_AS(RigidTransform::rotate(Vec3(0, 0, 0), 90), ffd::kernel::InvalidArgument);
  CHECK_THROWS_AS(RigidTransform::rotate(Vec3(1, 0, 0), std::nan("")), ffd::kernel::InvalidArgument);
}
