// Tests of the shape_by_example codec (io/stack/src/shape_by_example_codec.cpp, docs/stack-format.md
// "shape_by_example"): the format page's example read with displacements and a pseudo-example, a bit-exact round
// trip with an idempotent writer, and the refusals that only the codec can name (an example's own frame that differs,
// a parameter box of the wrong length), each checked for the field's path and line. The corpus
// (tests/data/bad/make_bad.py) has the rest.
#include "support/stack_json.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/shape_by_example/shape_by_example.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

namespace {

using ffd::io::ParseError;
using ffd::test::bits;
using ffd::test::check_refusal;
using ffd::test::doc_of;
using ffd::test::line_of;
using ffd::kernel::ShapeByExampleStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Vec3;
using json = nlohmann::ordered_json;

// Degree (1,1,1) on a 2 x 1 x 1 box; examples at bend 0 (rest), 45 and 90 (the top face sheared along x).
json sbe_json() {
  json s;
  s["type"] = "shape_by_example";
  s["name"] = "elbow_fix";
  s["origin"] = {0, 0, 0};
  s["axes"] = {{2, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  s["degree"] = {1, 1, 1};
  s["parameters"] = {"bend"};
  json rest = json::array(), half = json::array(), full = json::array();
  for (int p = 0; p < 8; ++p) {
    rest.push_back({0.0, 0.0, 0.0});
    half.push_back({p % 2 ? 0.1 : 0.0, 0.0, 0.0});
    full.push_back({p % 2 ? 0.25 : 0.0, 0.0, 0.0});
  }
  s["examples"] = {{{"at", {0.0}}, {"displacements", rest}},
                   {{"name", "half"}, {"at", {45.0}}, {"displacements", half}},
                   {{"at", {90.0}}, {"displacements", full}}};
  s["pseudo_examples"] = {{{"at", {20.0}}, {"weights", {0.6, 0.3, 0.1}}}};
  s["at"] = {45.0};
  s["parameter_box"] = {{0.0, 90.0}};
  return s;
}

}  // namespace

TEST_CASE("stack_json: reads a shape_by_example stage", "[io][stack_json][sbe]") {
  const DeformationStack stack = ffd::io::parse_stack(doc_of(sbe_json()).dump(2), "sbe.json");
  REQUIRE(stack.size() == 1);
  const auto* sbe = dynamic_cast<const ShapeByExampleStage*>(&stack.stage(0));
  REQUIRE(sbe != nullptr);
  CHECK(sbe->name() == "elbow_fix");
  CHECK(sbe->parameters() == std::vector<std::string>{"bend"});
  REQUIRE(sbe->examples().size() == 3);
  CHECK(sbe->examples()[1].name == "half");
  REQUIRE(sbe->pseudo_examples().size() == 1);
  // At the example at 45 the lattice is that example's: control point 1 at (0.1, 0, 1).
  CHECK((sbe->posed().lattice().control_points()[1] - Vec3(0.1, 0, 1)).norm() < 1e-12);
  CHECK(sbe->weights()[1] == Approx(1.0).margin(1e-12));
  // At the pseudo-example the bases take the prescribed values.
  const std::vector<double> w = sbe->bases().weights({20.0});
  CHECK(w[0] == Approx(0.6).margin(1e-12));
  CHECK(w[2] == Approx(0.1).margin(1e-12));
  REQUIRE(sbe->parameter_box());
  CHECK((*sbe->parameter_box())[0].hi == 90.0);
  // Every example keeps the bottom face at rest but shears the top one: not local for every p, so with a box the
  // stage counts as global.
  CHECK(sbe->is_global());
}

TEST_CASE("stack_json: a shape_by_example stage round-trips bit for bit and the writer is idempotent",
          "[io][stack_json][sbe]") {
  json s = sbe_json();
  s["origin"] = {0.1, -1.0 / 3.0, 1e-7};
  s["examples"][2]["displacements"][5] = {1.0 / 7.0, -2.0 / 3.0, 1e-300};
  s["at"] = {1.0 / 3.0};
  const DeformationStack stack = ffd::io::parse_stack(doc_of(s).dump(), "sbe.json");
  const std::string written = ffd::io::stack_to_json(stack);
  const DeformationStack back = ffd::io::parse_stack(written, "round trip");
  const auto& a = dynamic_cast<const ShapeByExampleStage&>(stack.stage(0));
  const auto& b = dynamic_cast<const ShapeByExampleStage&>(back.stage(0));
  for (std::size_t e = 0; e < 3; ++e)
    for (int p = 0; p < 8; ++p)
      for (int c = 0; c < 3; ++c)
        CHECK(bits(a.examples()[e].control_points[p][c]) == bits(b.examples()[e].control_points[p][c]));
  CHECK(bits(a.at()[0]) == bits(b.at()[0]));
  CHECK(b.pseudo_examples()[0].weights == a.pseudo_examples()[0].weights);
  CHECK(b.examples()[1].name == "half");
  CHECK(ffd::io::stack_to_json(back) == written);
  s.erase("parameter_box");
  s.erase("pseudo_examples");
  const std::string plain = ffd::io::stack_to_json(ffd::io::parse_stack(doc_of(s).dump(), "sbe.json"));
  CHECK(plain.find("parameter_box") == std::string::npos);
  CHECK(plain.find("pseudo_examples") == std::string::npos);
}

TEST_CASE("stack_json: refuses malformed shape_by_example fields, naming the field and its line",
          "[io][stack_json][sbe]") {
  // An example's own frame that is not the stage's.
  json s = sbe_json();
  s["examples"][2]["origin"] = {0, 0, 0};
  s["examples"][2]["axes"] = {{2, 0, 0}, {0, 1.5, 0}, {0, 0, 1}};
  s["examples"][2]["degree"] = {1, 1, 1};
  std::string text = doc_of(s).dump(2);
  const long axes_line =
      1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(text.rfind("\"axes\"")), '\n'));
  check_refusal(text, "stages[0].examples[2].axes differ from the stage's axes", axes_line);
  // Part of a frame only.
  s = sbe_json();
  s["examples"][0]["degree"] = {1, 1, 1};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].examples[0] gives only part of a frame", line_of(text, "\"examples\"") + 1);
  // A parameter box of the wrong length.
  s = sbe_json();
  s["parameter_box"] = {{0.0, 1.0}, {0.0, 1.0}};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].parameter_box has 2 entries, expected 1 (one [lo, hi] per parameter)",
                line_of(text, "\"parameter_box\""));
  // No examples.
  s = sbe_json();
  s["examples"] = json::array();
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].examples must be a non-empty array", line_of(text, "\"examples\""));
}
