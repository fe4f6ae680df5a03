// Tests of the procedural stages' codecs (io/stack/src/{twist,taper,bend,stretch}_codec.cpp and axial_fields.cpp,
// docs/stack-format.md "Procedural stages"): the format page's example and defaults, bit-exact round trips and an
// idempotent writer for every type with awkward doubles, and one refusal per malformed field, each checked for the
// field's path and line.
#include "support/stack_json.hpp"

#include "ffd/io/core/errors.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/bend/bend.hpp"
#include "ffd/kernel/stages/stretch/stretch.hpp"
#include "ffd/kernel/stages/taper/taper.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

namespace {

using ffd::io::ParseError;
using ffd::test::bits;
using ffd::test::check_refusal;
using ffd::test::doc_of;
using ffd::test::line_of;
using ffd::kernel::AxialFrame;
using ffd::kernel::DeformationStack;
using ffd::kernel::ProfileKind;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;
using json = nlohmann::ordered_json;

bool same(const Vec3& a, const Vec3& b) {
  return bits(a.x()) == bits(b.x()) && bits(a.y()) == bits(b.y()) && bits(a.z()) == bits(b.z());
}

json axial(const std::string& type) {
  json s;
  s["type"] = type;
  s["name"] = type + " one";
  s["origin"] = {0.5, -1.0, 2.0};
  s["axis"] = {0.0, 0.0, 2.0};
  s["toward"] = {1.0, 0.5, 0.25};
  s["range"] = {-1.0, 3.0};
  s["profile"] = "smooth";
  return s;
}

json twist_json() {
  json s = axial("twist");
  s["angle_degrees"] = 270.0;
  return s;
}
json bend_json() {
  json s = axial("bend");
  s["angle_degrees"] = -120.0;
  return s;
}
json taper_json() {
  json s = axial("taper");
  s["scale"] = 0.5;
  s["directions"] = "toward";
  return s;
}
json stretch_json() {
  json s = axial("stretch");
  s["factor"] = 1.75;
  s["preserve_volume"] = true;
  return s;
}

/// A double with a random mantissa and a moderate exponent (the shortest decimal of most is 17 digits).
double awkward(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The stage's parameters as bits, in a fixed order, for a bit-for-bit comparison.
std::vector<std::uint64_t> fingerprint(const ffd::kernel::Stage& s) {
  std::vector<std::uint64_t> f;
  const auto add_frame = [&](const AxialFrame& fr, const TrimProfile& p) {
    for (const Vec3* v : {&fr.origin(), &fr.given_axis(), &fr.given_toward()})
      for (int c = 0; c < 3; ++c) f.push_back(bits((*v)[c]));
    f.push_back(bits(p.a()));
    f.push_back(bits(p.b()));
    f.push_back(static_cast<std::uint64_t>(p.kind()));
  };
  if (const auto* t = dynamic_cast<const ffd::kernel::TwistStage*>(&s)) {
    add_frame(t->frame(), t->profile());
    f.push_back(bits(t->angle_degrees()));
  } else if (const auto* b = dynamic_cast<const ffd::kernel::BendStage*>(&s)) {
    add_frame(b->frame(), b->profile());
    f.push_back(bits(b->angle_degrees()));
  } else if (const auto* p = dynamic_cast<const ffd::kernel::TaperStage*>(&s)) {
    add_frame(p->frame(), p->profile());
    f.push_back(bits(p->scale()));
    f.push_back(static_cast<std::uint64_t>(p->directions()));
  } else if (const auto* st = dynamic_cast<const ffd::kernel::StretchStage*>(&s)) {
    add_frame(st->frame(), st->profile());
    f.push_back(bits(st->factor()));
    f.push_back(st->preserve_volume() ? 1 : 0);
  } else {
    FAIL("not a procedural stage: " << s.type());
  }
  return f;
}

}  // namespace

TEST_CASE("stack_json: reads the bend example of the format page, with the defaults of every procedural type",
          "[io][stack_json][procedural]") {
  const std::string example = R"({
  "format": "ffd-stack", "version": 1,
  "stages": [
    { "type": "bend", "name": "hook",
      "origin": [0, 0, 0], "axis": [1, 0, 0], "toward": [0, 1, 0],
      "range": [10, 40], "profile": "linear",
      "angle_degrees": 90 },
    { "type": "twist", "origin": [0, 0, 0], "axis": [0, 0, 1], "toward": [1, 0, 0], "range": [0, 1], "angle_degrees": 45 },
    { "type": "taper", "origin": [0, 0, 0], "axis": [0, 0, 1], "toward": [1, 0, 0], "range": [0, 1], "scale": 2 },
    { "type": "stretch", "origin": [0, 0, 0], "axis": [0, 0, 1], "toward": [1, 0, 0], "range": [0, 1], "factor": 3 }
  ]
})";
  const DeformationStack stack = ffd::io::parse_stack(example, "example.json");
  REQUIRE(stack.size() == 4);
  const auto& bend = dynamic_cast<const ffd::kernel::BendStage&>(stack.stage(0));
  CHECK(bend.name() == "hook");
  CHECK(bend.profile().kind() == ProfileKind::Linear);
  CHECK(bend.profile().a() == 10.0);
  CHECK(bend.angle_degrees() == 90.0);
  // The arc: radius R = 30 / (π/2); the axis's end (40, 0, 0) goes to (10 + R, R, 0).
  const double R = 30.0 / (3.14159265358979323846 / 2);
  CHECK((bend.map(Vec3(40, 0, 0)) - Vec3(10 + R, R, 0)).norm() < 1e-12);
  CHECK(stack.stage(1).type() == "twist");
  CHECK(dynamic_cast<const ffd::kernel::TwistStage&>(stack.stage(1)).profile().kind() == ProfileKind::Linear);
  CHECK(dynamic_cast<const ffd::kernel::TaperStage&>(stack.stage(2)).directions() == ffd::kernel::TaperDirections::Both);
  CHECK_FALSE(dynamic_cast<const ffd::kernel::StretchStage&>(stack.stage(3)).preserve_volume());
  CHECK(stack.stage(0).name() == "hook");
  CHECK(stack.stage(1).name().empty());
}

TEST_CASE("stack_json: procedural stages round-trip bit for bit and the writer is idempotent", "[io][stack_json][procedural]") {
  std::mt19937_64 rng(21);
  for (int it = 0; it < 50; ++it) {
    DeformationStack stack;
    for (int k = 0; k < 4; ++k) {
      const Vec3 origin(awkward(rng, -1e3, 1e3), awkward(rng, -1e-3, 1e-3), awkward(rng, -7, 7));
      const Vec3 axis(awkward(rng, -3, 3), awkward(rng, -3, 3), awkward(rng, 0.5, 3));
      const Vec3 toward(awkward(rng, 0.5, 3), awkward(rng, -3, 3), awkward(rng, -1e-7, 1e-7));
      const double a = awkward(rng, -10, 10);
      const AxialFrame f(origin, axis, toward);
      const TrimProfile p(a, a + awkward(rng, 1e-3, 50), rng() % 2 ? ProfileKind::Linear : ProfileKind::Smooth);
      const std::string name = rng() % 3 ? "stage \"" + std::to_string(it) + "\" \xc3\xa9" : "";
      switch ((it + k) % 4) {
        case 0: stack.push_back(std::make_unique<ffd::kernel::TwistStage>(f, p, awkward(rng, -1e4, 1e4), name)); break;
        case 1: stack.push_back(std::make_unique<ffd::kernel::BendStage>(f, p, awkward(rng, -720, 720), name)); break;
        case 2:
          stack.push_back(std::make_unique<ffd::kernel::TaperStage>(
              f, p, awkward(rng, 1e-3, 1e3), rng() % 2 ? ffd::kernel::TaperDirections::Both : ffd::kernel::TaperDirections::Toward,
              name));
          break;
        default:
          stack.push_back(std::make_unique<ffd::kernel::StretchStage>(f, p, awkward(rng, 0.34, 1e3), rng() % 2 == 0, name));
      }
    }
    const std::string written = ffd::io::stack_to_json(stack);
    const DeformationStack back = ffd::io::parse_stack(written, "round trip");
    REQUIRE(back.size() == stack.size());
    for (std::size_t i = 0; i < stack.size(); ++i) {
      INFO(written);
      REQUIRE(back.stage(i).type() == stack.stage(i).type());
      REQUIRE(back.stage(i).name() == stack.stage(i).name());
      REQUIRE(fingerprint(back.stage(i)) == fingerprint(stack.stage(i)));
      const Vec3 x = stack.stage(i).region().to_world(Vec3(0.5, 0.5, 0.7));
      REQUIRE(same(back.stage(i).map(x), stack.stage(i).map(x)));
    }
    REQUIRE(ffd::io::stack_to_json(back) == written);
  }
}

TEST_CASE("stack_json: the writer emits every field of a procedural stage", "[io][stack_json][procedural]") {
  DeformationStack stack;
  const AxialFrame f(Vec3(1, 2, 3), Vec3(0, 0, 2), Vec3(1, 0, 0));
  stack.push_back(std::make_unique<ffd::kernel::TaperStage>(f, TrimProfile(0, 1, ProfileKind::Linear), 2.0));
  stack.push_back(std::make_unique<ffd::kernel::StretchStage>(f, TrimProfile(0, 1, ProfileKind::Linear), 2.0));
  const std::string text = ffd::io::stack_to_json(stack);
  const json doc = json::parse(text);
  const json& taper = doc["stages"][0];
  for (const char* key : {"type", "origin", "axis", "toward", "range", "profile", "scale", "directions"})
    CHECK(taper.contains(key));
  CHECK(taper["axis"] == json({0.0, 0.0, 2.0}));  // as given, not normalised
  CHECK(taper["directions"] == "both");
  CHECK(taper["profile"] == "linear");
  CHECK_FALSE(taper.contains("name"));
  CHECK(doc["stages"][1]["preserve_volume"] == false);
}

TEST_CASE("stack_json: refuses malformed procedural fields, naming the field and its line", "[io][stack_json][procedural]") {
  // toward parallel to the axis (and zero directions).
  json s = twist_json();
  s["toward"] = {0.0, 0.0, -5.0};
  std::string text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].toward [0.0, 0.0, -5.0] is parallel to stages[0].axis", line_of(text, "\"toward\""));
  s["toward"] = {1e-12, 0.0, 1.0};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].toward", line_of(text, "\"toward\""));
  s = bend_json();
  s["axis"] = {0.0, 0.0, 0.0};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].axis is the zero vector", line_of(text, "\"axis\""));
  s = taper_json();
  s["toward"] = {0.0, 0.0, 0.0};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].toward is the zero vector", line_of(text, "\"toward\""));

  // range: a >= b, not two numbers, too far.
  s = stretch_json();
  s["range"] = {3.0, 1.0};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].range is [3.0, 1.0]: it needs a < b", line_of(text, "\"range\""));
  s["range"] = {2.0, 2.0};
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].range is [2.0, 2.0]: it needs a < b", line_of(text, "\"range\""));
  s["range"] = {0.0, 1.0, 2.0};
  check_refusal(doc_of(s).dump(), "stages[0].range has 3 entries, expected 2 ([a, b])", 1);
  s["range"] = 5;
  check_refusal(doc_of(s).dump(), "stages[0].range must be an array of 2 numbers [a, b], not an integer", 1);
  s["range"] = {0.0, "1"};
  check_refusal(doc_of(s).dump(), "stages[0].range[1] must be a number, not a string", 1);
  s["range"] = {0.0, 1e16};
  check_refusal(doc_of(s).dump(), "stages[0].range is [0.0, 1e+16]: beyond ±1e+15, the reader's limit", 1);

  // Non-positive scale and factor; the smooth preserve-volume stretch's limit.
  s = taper_json();
  s["scale"] = 0.0;
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].scale is 0.0, must be > 0", line_of(text, "\"scale\""));
  s["scale"] = -1.5;
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].scale is -1.5, must be > 0", line_of(text, "\"scale\""));
  s = stretch_json();
  s["factor"] = -2.0;
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].factor is -2.0, must be > 0", line_of(text, "\"factor\""));
  s["factor"] = 0.3;
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].factor is 0.3: with preserve_volume and the smooth profile it must be > 1/3",
                line_of(text, "\"factor\""));
  s["preserve_volume"] = false;
  CHECK_NOTHROW(ffd::io::parse_stack(doc_of(s).dump(), "t.json"));  // a fold, for the certificate to report
  s["preserve_volume"] = "yes";
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].preserve_volume must be true or false, not a string", line_of(text, "\"preserve_volume\""));

  // Non-finite angles: an overflowing literal names the field; NaN and Infinity are not JSON.
  s = twist_json();
  text = doc_of(s).dump(2);
  std::string overflow = text;
  overflow.replace(overflow.find("270.0"), 5, "1e999");
  check_refusal(overflow, "stages[0].angle_degrees is not a finite number (1e999 overflows a double)",
                line_of(text, "\"angle_degrees\""));
  std::string nan = text;
  nan.replace(nan.find("270.0"), 5, "NaN");
  check_refusal(nan, "invalid JSON", line_of(text, "\"angle_degrees\""));
  std::string inf = text;
  inf.replace(inf.find("270.0"), 5, "-Infinity");
  check_refusal(inf, "invalid JSON", line_of(text, "\"angle_degrees\""));
  s = bend_json();
  s["angle_degrees"] = 40000.0;
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].angle_degrees is 40000.0, beyond the reader's limit of ±36000 degrees",
                line_of(text, "\"angle_degrees\""));

  // Unknown strings, unknown and missing fields.
  s = bend_json();
  s["profile"] = "cubic";
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].profile \"cubic\" is not a profile (expected \"linear\" or \"smooth\")",
                line_of(text, "\"profile\""));
  s = taper_json();
  s["directions"] = "sideways";
  text = doc_of(s).dump(2);
  check_refusal(text, "stages[0].directions \"sideways\" is not a taper direction", line_of(text, "\"directions\""));
  s = twist_json();
  s["angle"] = 3;
  text = doc_of(s).dump(2);
  check_refusal(text, "unknown field stages[0].angle (allowed here: type, name, origin, axis, toward, range, profile, angle_degrees)",
                line_of(text, "\"angle\""));
  s = stretch_json();
  s["scale"] = 2;  // a taper's field
  text = doc_of(s).dump(2);
  check_refusal(text, "unknown field stages[0].scale", line_of(text, "\"scale\""));
  s = twist_json();
  s.erase("angle_degrees");
  check_refusal(doc_of(s).dump(), "missing field stages[0].angle_degrees", 1);
  s = taper_json();
  s.erase("toward");
  check_refusal(doc_of(s).dump(), "missing field stages[0].toward", 1);
  s = stretch_json();
  s["origin"] = {0.0, 1.0};
  check_refusal(doc_of(s).dump(), "stages[0].origin has 2 entries, expected 3", 1);
  s = bend_json();
  s["name"] = 7;
  check_refusal(doc_of(s).dump(), "stages[0].name must be a string, not an integer", 1);
  // And the second stage is named as such.
  json two = doc_of(twist_json());
  json bad = taper_json();
  bad["scale"] = -3.0;
  two["stages"].push_back(bad);
  text = two.dump(2);
  check_refusal(text, "stages[1].scale is -3.0, must be > 0", line_of(text, "\"scale\""));
}

TEST_CASE("stack_json: the procedural fuzz seeds are valid stacks that round-trip", "[io][stack_json][procedural]") {
  // What fuzz/fuzz_stack_json.cpp asks of every accepted input, on the seeds that bring the four codecs to it.
  const std::string dir = std::string(FFD_TEST_DATA_DIR) + "/../../fuzz/seeds/stack/";
  for (const char* seed : {"twist.json", "taper.json", "bend.json", "stretch.json"}) {
    INFO(seed);
    const DeformationStack stack = ffd::io::read_stack(dir + seed);
    REQUIRE(stack.size() >= 1);
    CHECK(std::string(stack.stage(0).type()) + ".json" == seed);
    const std::string written = ffd::io::stack_to_json(stack);
    CHECK(ffd::io::stack_to_json(ffd::io::parse_stack(written, "again")) == written);
    for (std::size_t i = 0; i < stack.size(); ++i)
      CHECK(stack.map(stack.stage(i).region().to_world(Vec3::Constant(0.5))).allFinite());
  }
}
