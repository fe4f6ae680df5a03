// Tests of the skin stage's codec (io/stack/src/skin_codec.cpp, docs/stack-format.md "skin"): the format page's
// example, a bit-exact round trip with awkward doubles and an idempotent writer, and one refusal per malformed
// field, each checked for the field's path and line.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/skin/skin.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <random>
#include <string>

namespace {

using ffd::io::ParseError;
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
    s["weights"]["type"] = "lattice";
    const std::string t = doc_text(s);
    check_refusal(t, "stages[0].weights.type \"lattice\" is not supported yet", line_of(t, "\"lattice\""));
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
