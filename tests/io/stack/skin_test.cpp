// Tests of the skin stage's codec (io/stack/src/skin_codec.cpp, docs/stack-format.md "skin"): the format page's
// example, a bit-exact round trip with awkward doubles and an idempotent writer, and one refusal per malformed
// field, each checked for the field's path and line.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/skin/skin.hpp"
#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <random>
#include <string>

namespace {

using ffd::io::ParseError;
using ffd::kernel::SkinLatticeStage;
using ffd::kernel::SkinStage;
using ffd::kernel::Vec3;
using json = nlohmann::ordered_json;

long line_of(const std::string& text, const std::string& needle, int occurrence = 0) {
  std::size_t pos = std::string::npos, from = 0;
  for (int i = 0; i <= occurrence; ++i) {
    pos = text.find(needle, from);
    REQUIRE(pos != std::string::npos);
    from = pos + 1;
  }
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

void check_refusal(const std::string& text, const std::string& expected, long expected_line) {
  try {
    ffd::io::parse_stack(text, "test.json");
  } catch (const ParseError& e) {
    INFO("message: " << e.what());
    CHECK(e.message().find(expected) != std::string::npos);
    CHECK(e.line() == expected_line);
    return;
  }
  FAIL("parse_stack accepted a file it must refuse:\n" << text);
}

json bone_json(const std::string& name, double degrees) {
  json b;
  b["name"] = name;
  b["rotation_degrees"] = degrees;
  b["axis"] = {0, 0, 1};
  b["pivot"] = {0, 0, 0};
  b["translation"] = {0, 0, 0};
  return b;
}

// The format page's example.
json elbow_json() {
  json s;
  s["type"] = "skin";
  s["name"] = "elbow";
  s["method"] = "linear";
  s["bones"] = json::array({bone_json("upper", 0), bone_json("lower", 90)});
  json w;
  w["type"] = "axis";
  w["origin"] = {0, 0, 0};
  w["axis"] = {1, 0, 0};
  w["range"] = {-0.5, 0.5};
  w["profile"] = "linear";
  s["weights"] = w;
  return s;
}

std::string doc_text(const json& stage) {
  json d;
  d["format"] = "ffd-stack";
  d["version"] = 1;
  d["units"] = "mm";
  d["stages"] = json::array({stage});
  return d.dump(2);
}

// A lattice weight field of degree (1, 1, 2) over `bones` bones, each control point one bone's.
json lattice_json(int bones = 3) {
  json s = elbow_json();
  if (bones == 3) s["bones"].push_back(bone_json("hand", -30));
  json w;
  w["type"] = "lattice";
  w["origin"] = {-1, -0.5, -0.5};
  w["axes"] = {{2, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  w["degree"] = {1, 1, 2};
  json values = json::array();
  for (int p = 0; p < 12; ++p) {
    json row = json::array();
    for (int j = 0; j < bones; ++j) row.push_back(j == p % bones ? 1.0 : 0.0);
    values.push_back(row);
  }
  w["values"] = values;
  s["weights"] = w;
  return s;
}

const SkinLatticeStage& lattice_of(const ffd::kernel::DeformationStack& s) {
  REQUIRE(s.size() == 1);
  const auto* skin = dynamic_cast<const SkinLatticeStage*>(&s.stage(0));
  REQUIRE(skin != nullptr);
  return *skin;
}

const SkinStage& skin_of(const ffd::kernel::DeformationStack& s) {
  REQUIRE(s.size() == 1);
  const auto* skin = dynamic_cast<const SkinStage*>(&s.stage(0));
  REQUIRE(skin != nullptr);
  return *skin;
}

}  // namespace

TEST_CASE("skin codec: reads the format page's elbow", "[io][stack][skin]") {
  const auto stack = ffd::io::parse_stack(doc_text(elbow_json()), "elbow.json");
  const SkinStage& s = skin_of(stack);
  CHECK(s.name() == "elbow");
  CHECK(s.method() == ffd::kernel::SkinMethod::Linear);
  CHECK(s.bones()[1].name == "lower");
  CHECK(s.bones()[1].rotation_degrees == 90.0);
  CHECK(s.profile().a() == -0.5);
  CHECK(s.profile().b() == 0.5);
  // Above the band: bone 1's quarter turn about z.
  CHECK((s.map(Vec3(2, 0, 0)) - Vec3(0, 2, 0)).norm() <= 1e-15);
  // pivot and translation default to zero.
  json e = elbow_json();
  e["bones"][1].erase("pivot");
  e["bones"][1].erase("translation");
  e["method"] = "dual_quaternion";
  const auto dqs = ffd::io::parse_stack(doc_text(e), "e.json");
  const SkinStage& d = skin_of(dqs);
  CHECK(d.method() == ffd::kernel::SkinMethod::DualQuaternion);
  CHECK(d.bones()[1].pivot == Vec3::Zero());
}

TEST_CASE("skin codec: round trips bit for bit and the writer is idempotent", "[io][stack][skin]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 20; ++trial) {
    json s = elbow_json();
    s["method"] = trial % 2 ? "dual_quaternion" : "linear";
    for (int j = 0; j < 2; ++j) {
      s["bones"][j]["rotation_degrees"] = 60 * u(rng);
      s["bones"][j]["axis"] = {u(rng), u(rng), u(rng) + 7};
      s["bones"][j]["pivot"] = {u(rng), u(rng), u(rng)};
      s["bones"][j]["translation"] = {u(rng), u(rng), u(rng)};
    }
    s["weights"]["origin"] = {u(rng), u(rng), u(rng)};
    s["weights"]["axis"] = {u(rng), u(rng) + 8, u(rng)};
    const double a = u(rng);
    s["weights"]["range"] = {a, a + 0.1 + std::abs(u(rng))};
    s["weights"]["profile"] = trial % 3 ? "smooth" : "linear";
    const auto first = ffd::io::parse_stack(doc_text(s), "a.json");
    const std::string written = ffd::io::stack_to_json(first);
    const auto second = ffd::io::parse_stack(written, "b.json");
    CHECK(ffd::io::stack_to_json(second) == written);
    const SkinStage &p = skin_of(first), &q = skin_of(second);
    for (int j = 0; j < 2; ++j) {
      CHECK(p.bones()[j].rotation_degrees == q.bones()[j].rotation_degrees);
      CHECK(p.bones()[j].axis == q.bones()[j].axis);
      CHECK(p.bones()[j].pivot == q.bones()[j].pivot);
      CHECK(p.bones()[j].translation == q.bones()[j].translation);
    }
    CHECK(p.frame().origin() == q.frame().origin());
    CHECK(p.frame().given_axis() == q.frame().given_axis());
    CHECK(p.profile().a() == q.profile().a());
    CHECK(p.profile().b() == q.profile().b());
    CHECK(p.profile().kind() == q.profile().kind());
  }
}

TEST_CASE("skin codec: refuses malformed fields, naming the field and its line", "[io][stack][skin]") {
  {
    json s = elbow_json();
    s["method"] = "quadratic";
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].method \"quadratic\" is not a skinning method", line_of(t, "\"quadratic\""));
  }
  {
    json s = elbow_json();
    s["weights"]["type"] = "spline";
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.type \"spline\" is not a weight field", line_of(t, "\"spline\""));
  }
  {
    json s = elbow_json();
    s["bones"].push_back(bone_json("hand", 10));
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].bones has 3 bones; \"axis\" weights blend exactly 2", line_of(t, "\"bones\""));
  }
  {
    json s = elbow_json();
    s["weights"]["axis"] = {0, 0, 0};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.axis is the zero vector", line_of(t, "\"axis\": [", 2));
  }
  {
    json s = elbow_json();
    s["weights"]["range"] = {0.5, 0.5};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.range is [0.5, 0.5]: it needs a < b", line_of(t, "\"range\""));
  }
  {
    json s = elbow_json();
    s["bones"][1]["axis"] = {0, 0, 0};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].bones[1].axis is the zero vector", line_of(t, "\"axis\": [", 1));
  }
  {
    json s = elbow_json();
    s["bones"][0]["rotation_degrees"] = "ninety";
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].bones[0].rotation_degrees must be a number", line_of(t, "\"ninety\""));
  }
  {
    json s = elbow_json();
    s["weights"]["toward"] = {0, 1, 0};
    const std::string t = doc_text(s);
    check_refusal(t, "unknown field stages[0].weights.toward", line_of(t, "\"toward\""));
  }
  {
    json s = elbow_json();
    s.erase("method");
    const std::string t = doc_text(s);
    check_refusal(t, "missing field stages[0].method", line_of(t, "{", 1));
  }
}

TEST_CASE("skin codec: reads and round trips a lattice weight field bit for bit", "[io][stack][skin]") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.01, 1.0), c(-3, 3);
  for (int trial = 0; trial < 20; ++trial) {
    json s = lattice_json();
    s["method"] = trial % 2 ? "dual_quaternion" : "linear";
    for (int j = 0; j < 3; ++j) s["bones"][j]["rotation_degrees"] = 40 * c(rng);
    s["weights"]["origin"] = {c(rng), c(rng), c(rng)};
    s["weights"]["axes"][1] = {0.1 * c(rng), 1 + u(rng), 0.1 * c(rng)};
    for (auto& row : s["weights"]["values"]) {
      // Awkward doubles whose sum is 1 only to rounding (renormalised by the kernel, written as given).
      const double a = u(rng), b = u(rng), z = u(rng), sum = a + b + z;
      row = {a / sum, b / sum, z / sum};
    }
    const auto first = ffd::io::parse_stack(doc_text(s), "a.json");
    const std::string written = ffd::io::stack_to_json(first);
    const auto second = ffd::io::parse_stack(written, "b.json");
    CHECK(ffd::io::stack_to_json(second) == written);
    const SkinLatticeStage &p = lattice_of(first), &q = lattice_of(second);
    CHECK(p.weights().given_values() == q.weights().given_values());
    CHECK(p.weights().frame().origin() == q.weights().frame().origin());
    CHECK(p.weights().frame().axes() == q.weights().frame().axes());
    CHECK(p.weights().degree() == q.weights().degree());
    CHECK(p.method() == q.method());
    for (int j = 0; j < 3; ++j) CHECK(p.bones()[j].rotation_degrees == q.bones()[j].rotation_degrees);
    // The given values are what the file said.
    CHECK(p.weights().given_values()[0] == s["weights"]["values"][0][0].get<double>());
  }
}

TEST_CASE("skin codec: refuses malformed lattice weight fields, naming the field, control point and line",
          "[io][stack][skin]") {
  {
    json s = lattice_json();
    s["weights"]["values"][4] = {0.5, 0.25, 0.3};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.values[4] sums to 1.05: the weights at control point (i, j, k) = (0, 1, 1) "
                     "must sum to 1", line_of(t, "0.3") - 3);
  }
  {
    json s = lattice_json();
    s["weights"]["values"][5] = {1.25, -0.25, 0.0};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.values[5][1] is -0.25: bone 1's weight at control point (i, j, k) = (0, 1, 2) "
                     "is negative", line_of(t, "-0.25"));
  }
  {
    json s = lattice_json();
    s["weights"]["values"][2] = {0.625, 0.375};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.values[2] (control point (i, j, k) = (0, 0, 2)) has 2 weights, expected 3 "
                     "(one per bone of stages[0].bones)", line_of(t, "0.625") - 1);
  }
  {
    json s = lattice_json();
    s["weights"]["values"].erase(11);
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.values has 11 entries, expected 12 (one per control point) for degree [1,1,2]",
                  line_of(t, "\"values\""));
  }
  {
    json s = lattice_json();
    s["weights"]["axes"] = {{1, 0, 0}, {2, 0, 0}, {0, 0, 1}};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights has a degenerate frame", line_of(t, "\"axes\""));
  }
  {
    json s = lattice_json();
    s["weights"]["degree"] = {1, 12, 2};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.degree[1] is 12, must be between 1 and 11", line_of(t, "12"));
  }
  {
    json s = lattice_json();
    s["weights"]["degree"] = {0, 1, 2};
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.degree[0] is 0, must be between 1 and 11", line_of(t, "\"degree\"") + 1);
  }
  {
    json s = lattice_json();
    s["bones"].erase(2);
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.values[0] (control point (i, j, k) = (0, 0, 0)) has 3 weights, expected 2",
                  line_of(t, "\"values\"") + 1);
  }
  {
    json s = lattice_json();
    s["weights"]["range"] = {0, 1};
    const std::string t = doc_text(s);
    check_refusal(t, "unknown field stages[0].weights.range", line_of(t, "\"range\""));
  }
  {
    json s = lattice_json();
    s["bones"] = json::array();
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].bones has 0 bones; \"lattice\" weights blend 1 to 64", line_of(t, "\"bones\""));
  }
}
