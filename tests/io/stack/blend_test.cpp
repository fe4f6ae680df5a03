// Tests of the blend stage's codec (io/stack/src/blend_codec.cpp, docs/stack-format.md "blend"): the format page's
// example read with base displacements, a bit-exact round trip and an idempotent writer, and one refusal per
// malformed field (shapes of the wrong size, weights and weight_box of the wrong length, a non-finite weight, an
// interval with lo > hi), each checked for the field's path and line.
#include "support/stack_json.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/blend/blend.hpp"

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
using ffd::kernel::BlendStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Vec3;
using json = nlohmann::ordered_json;

// A degree (2,2,2) blend: the base at rest, two shapes moving the middle control point (index 13).
json blend_json() {
  json s;
  s["type"] = "blend";
  s["name"] = "bulge";
  s["origin"] = {0, 0, 0};
  s["axes"] = {{10, 0, 0}, {0, 4, 0}, {0, 0, 2}};
  s["degree"] = {2, 2, 2};
  json zero = json::array();
  for (int p = 0; p < 27; ++p) zero.push_back({0.0, 0.0, 0.0});
  s["displacements"] = zero;
  json mouth = zero, brow = zero;
  mouth[13] = {0.0, 0.0, 0.3};
  brow[13] = {0.1, 0.25, 0.0};
  s["shapes"] = {{{"name", "mouth"}, {"displacements", mouth}}, {{"name", "brow"}, {"displacements", brow}}};
  s["weights"] = {0.5, 0.25};
  s["weight_box"] = {{0.0, 1.0}, {-0.5, 1.0}};
  return s;
}

}  // namespace

TEST_CASE("stack_json: reads a blend stage with base displacements, shapes, weights and a weight box",
          "[io][stack_json][blend]") {
  const DeformationStack stack = ffd::io::parse_stack(doc_of(blend_json()).dump(2), "blend.json");
  REQUIRE(stack.size() == 1);
  const auto* blend = dynamic_cast<const BlendStage*>(&stack.stage(0));
  REQUIRE(blend != nullptr);
  CHECK(blend->name() == "bulge");
  REQUIRE(blend->shapes().size() == 2);
  CHECK(blend->shapes()[0].name == "mouth");
  CHECK(blend->weights() == std::vector<double>{0.5, 0.25});
  REQUIRE(blend->weight_box());
  CHECK((*blend->weight_box())[1].lo == -0.5);
  // The middle control point of P(w) = rest + 0.5 mouth + 0.25 brow.
  CHECK((blend->posed().lattice().control_points()[13] - Vec3(5.025, 2.0625, 1.15)).norm() < 1e-15);
  // Local for every pose: the shapes move the interior only.
  CHECK_FALSE(blend->is_global());
}

TEST_CASE("stack_json: a blend stage round-trips bit for bit and the writer is idempotent", "[io][stack_json][blend]") {
  json s = blend_json();
  s["origin"] = {0.1, -1.0 / 3.0, 1e-7};
  s["shapes"][1]["displacements"][5] = {1.0 / 7.0, -2.0 / 3.0, 1e-300};
  s["weights"] = {0.1, 1.0 / 3.0};
  s.erase("name");
  const DeformationStack stack = ffd::io::parse_stack(doc_of(s).dump(), "blend.json");
  const std::string written = ffd::io::stack_to_json(stack);
  const DeformationStack back = ffd::io::parse_stack(written, "round trip");
  const auto& a = dynamic_cast<const BlendStage&>(stack.stage(0));
  const auto& b = dynamic_cast<const BlendStage&>(back.stage(0));
  CHECK(b.name().empty());
  for (int p = 0; p < 27; ++p) {
    for (int c = 0; c < 3; ++c) {
      CHECK(bits(a.base().control_points()[p][c]) == bits(b.base().control_points()[p][c]));
      for (int k = 0; k < 2; ++k) CHECK(bits(a.shapes()[k].displacements[p][c]) == bits(b.shapes()[k].displacements[p][c]));
    }
  }
  CHECK(bits(a.weights()[1]) == bits(b.weights()[1]));
  CHECK(b.shapes()[1].name == "brow");
  REQUIRE(b.weight_box());
  CHECK((*b.weight_box())[1].lo == -0.5);
  CHECK(ffd::io::stack_to_json(back) == written);
  // Without a weight box none is written.
  s.erase("weight_box");
  const std::string plain = ffd::io::stack_to_json(ffd::io::parse_stack(doc_of(s).dump(), "blend.json"));
  CHECK(plain.find("weight_box") == std::string::npos);
}

TEST_CASE("stack_json: refuses malformed blend fields, naming the field and its line", "[io][stack_json][blend]") {
  // A shape with the wrong number of displacements.
  json s = blend_json();
  s["shapes"][1]["displacements"].erase(3);
  std::string text = doc_of(s).dump();
  check_refusal(text, "stages[0].shapes[1].displacements has 26 entries, expected 27 for degree [2,2,2]", 1);
  // weights count != shapes count.
  s = blend_json();
  s["weights"] = {0.5};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].weights has 1 entries, expected 2 (one per shape)", line_of(text, "\"weights\""));
  // A non-finite weight (1e999 overflows to infinity).
  s = blend_json();
  text = doc_of(s).dump(2);
  const std::size_t at = text.find("0.25", text.find("\"weights\""));
  text.replace(at, 4, "1e999");
  check_refusal(text, "stages[0].weights[1]", line_of(text, "1e999"));
  // weight_box of the wrong length, with lo > hi, an interval that is not [lo, hi].
  s = blend_json();
  s["weight_box"] = {{0.0, 1.0}};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].weight_box has 1 entries, expected 2 (one [lo, hi] per shape)",
                line_of(text, "\"weight_box\""));
  s["weight_box"] = {{0.0, 1.0}, {1.0, 0.5}};
  text = doc_of(s).dump();
  check_refusal(text, "stages[0].weight_box[1] has lo 1 > hi 0.5", 1);
  s["weight_box"] = {{0.0, 1.0}, {0.5}};
  check_refusal(doc_of(s).dump(), "stages[0].weight_box[1] must be an interval [lo, hi] of 2 numbers", 1);
  // shapes missing, not an array, a shape with an unknown field.
  s = blend_json();
  s.erase("shapes");
  check_refusal(doc_of(s).dump(), "missing field stages[0].shapes", 1);
  s = blend_json();
  s["shapes"][0]["weight"] = 1.0;
  check_refusal(doc_of(s).dump(), "unknown field stages[0].shapes[0].weight", 1);
  s = blend_json();
  s["shapes"][1]["displacements"][2] = {0.0, "x", 0.0};
  check_refusal(doc_of(s).dump(), "stages[0].shapes[1].displacements[2]", 1);
}

TEST_CASE("stack_json: the blend fuzz seed is a valid stack that round-trips", "[io][stack_json][blend]") {
  const std::string path = std::string(FFD_TEST_DATA_DIR) + "/../../fuzz/seeds/stack/blend.json";
  const DeformationStack stack = ffd::io::read_stack(path);
  REQUIRE(stack.size() == 1);
  CHECK(stack.stage(0).type() == "blend");
  const std::string written = ffd::io::stack_to_json(stack);
  CHECK(ffd::io::stack_to_json(ffd::io::parse_stack(written, "again")) == written);
}
