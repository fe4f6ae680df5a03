// The seed's "shape blending to fix skinning" (issue 14, README "Skinning and its artifact"), end to end through the
// `ffd` program: a bar skinned by LBS loses volume at the elbow; `ffd lattice preserve-volume` finds the corrective
// lattice at 90 degrees; a shape_by_example stage with examples at 0 and 90 degrees (and pseudo-examples at 30 and
// 60 degrees whose weights follow the loss, 1 - cos theta) is stacked before the skin stage. The elbow then keeps its
// volume to 1e-9 at the examples, is certified at every angle in between, and its parameter box [0, 90] is certified
// at once. The same stacks go through map, inverse, classify and warp.
#include "support/cli_run.hpp"
#include "support/mesh_shapes.hpp"

#include "ffd/io/mesh/file.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <array>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using json = nlohmann::json;
using ffd::test::quoted;
using ffd::test::run_cli;

constexpr double kPi = 3.14159265358979323846;

const std::string& scratch() {
  static const std::string d = ffd::test::cli_scratch("elbow_fix");
  return d;
}

json skin(double theta) {
  return {{"type", "skin"},
          {"name", "elbow"},
          {"method", "linear"},
          {"bones",
           {{{"name", "upper"}, {"rotation_degrees", 0}, {"axis", {0, 0, 1}}, {"pivot", {0, 0, 0}}, {"translation", {0, 0, 0}}},
            {{"name", "lower"}, {"rotation_degrees", theta}, {"axis", {0, 0, 1}}, {"pivot", {0, 0, 0}}, {"translation", {0, 0, 0}}}}},
          {"weights", {{"type", "axis"}, {"origin", {0, 0, 0}}, {"axis", {1, 0, 0}}, {"range", {-1, 1}}, {"profile", "linear"}}}};
}

// The corrective lattice's frame: inside the band (|x| < 1, so the band planes stay where the skin expects them) and
// around the bar's cross-section with room (|y|, |z| <= 1.5), degree (3, 4, 4): 18 free control points.
json corrective_rest() {
  json zero = json::array();
  for (int p = 0; p < 4 * 5 * 5; ++p) zero.push_back({0.0, 0.0, 0.0});
  return {{"type", "bernstein"},
          {"name", "corrective"},
          {"origin", {-0.99, -1.5, -1.5}},
          {"axes", {{1.98, 0, 0}, {0, 3, 0}, {0, 0, 3}}},
          {"degree", {3, 4, 4}},
          {"displacements", zero}};
}

std::string write_stack(const std::string& name, const json& stages) {
  const std::string path = scratch() + "/" + name;
  std::ofstream(path) << json{{"format", "ffd-stack"}, {"version", 1}, {"units", "mm"}, {"stages", stages}}.dump(1);
  return path;
}

json run_json(const std::string& args, int expected_code = 0) {
  const ffd::test::CliRun r = run_cli("elbow_fix", args + " --json");
  REQUIRE(r.code == expected_code);
  return json::parse(r.out);
}

}  // namespace

TEST_CASE("elbow fix: a corrective shape_by_example before LBS keeps the elbow's volume and stays certified",
          "[cli][sbe][skin][elbow]") {
  // The bar 6 x 1 x 1 (volume 6), fine enough that the skin's certificate, which bounds the solid's image by its
  // triangles' size, sees the bar and not a box around it.
  const std::string bar = scratch() + "/bar.off";
  ffd::io::write_mesh(bar, ffd::solids::box_mesh({-3, -0.5, -0.5}, {3, 0.5, 0.5}, std::array<int, 3>{192, 32, 32}));

  // 1. The 90-degree example: the corrective lattice's least-norm change that gives the skinned bar volume 6.
  const std::string start = write_stack("lattice_lbs90.json", json::array({corrective_rest(), skin(90)}));
  const std::string fixed = scratch() + "/fixed90.json";
  const json pv = run_json("lattice preserve-volume " + quoted(start) + " " + quoted(bar) + " --stage 0 --target 6 -o " +
                           quoted(fixed));
  CHECK(std::abs(pv["volume_after"].get<double>() - 6.0) <= 1e-12 * 6.0);
  std::ifstream in(fixed);
  const json fixed_json = json::parse(in);
  const json example90 = fixed_json["stages"][0]["control_points"];

  // 2. The shape_by_example stage: rest at 0, the corrected lattice at 90, pseudo-examples at 30 and 60.
  auto sbe = [&](double at, bool box) {
    json s = corrective_rest();
    s["type"] = "shape_by_example";
    s["name"] = "elbow_fix";
    s.erase("displacements");
    s["parameters"] = {"bend"};
    s["examples"] = {{{"name", "straight"}, {"at", {0.0}}, {"displacements", corrective_rest()["displacements"]}},
                     {{"name", "bent 90"}, {"at", {90.0}}, {"control_points", example90}}};
    s["pseudo_examples"] = json::array();
    for (double t : {30.0, 60.0}) {
      const double w = 1.0 - std::cos(t * kPi / 180.0);
      s["pseudo_examples"].push_back({{"at", {t}}, {"weights", {1.0 - w, w}}});
    }
    s["at"] = {at};
    if (box) s["parameter_box"] = {{0.0, 90.0}};
    return s;
  };

  for (double theta : {0.0, 30.0, 45.0, 60.0, 90.0}) {
    INFO("bend " << theta);
    const std::string lbs = write_stack("lbs.json", json::array({skin(theta)}));
    const std::string fix = write_stack("fix.json", json::array({sbe(theta, true), skin(theta)}));
    const double v_lbs = run_json("mass " + quoted(bar) + " --stack " + quoted(lbs))["volume"].get<double>();
    const double v_fix = run_json("mass " + quoted(bar) + " --stack " + quoted(fix))["volume"].get<double>();
    // LBS against its closed form: the band (volume 2) loses (1 - cos theta) / 6 of itself.
    CHECK(std::abs(v_lbs - (6.0 - 2.0 * (1.0 - std::cos(theta * kPi / 180.0)) / 6.0)) <= 1e-10);
    if (theta == 0.0 || theta == 90.0) {
      CHECK(std::abs(v_fix - 6.0) <= 1e-9);  // at the examples
    } else {
      CHECK(std::abs(v_fix - 6.0) < std::abs(v_lbs - 6.0) / 10.0);  // in between: at least ten times closer than LBS
    }
    // Certified, with the parameter box [0, 90] certified at once for the corrective stage.
    const json check = run_json("check " + quoted(fix) + " --solid " + quoted(bar));
    CHECK(check["verdict"] == "valid");
    CHECK(check["stages"][0]["rule"] == "parameter_box+rest_boundary");
  }

  // 3. The same stack through map, inverse, classify and warp (at 45 degrees).
  const std::string fix = write_stack("fix45.json", json::array({sbe(45.0, false), skin(45.0)}));
  const std::string pts = scratch() + "/points.txt";
  std::ofstream(pts) << "0 0.3 0.2\n-0.5 -0.4 0.1\n0.7 0.1 -0.45\n2.5 0 0\n";
  const ffd::test::CliRun mapped = run_cli("elbow_fix", "map " + quoted(fix) + " " + quoted(pts));
  REQUIRE(mapped.code == 0);
  const std::string images = scratch() + "/images.txt";
  std::ofstream(images) << mapped.out;
  const ffd::test::CliRun back = run_cli("elbow_fix", "inverse " + quoted(fix) + " " + quoted(images));
  REQUIRE(back.code == 0);
  std::istringstream a(back.out), b("0 0.3 0.2\n-0.5 -0.4 0.1\n0.7 0.1 -0.45\n2.5 0 0\n");
  for (int p = 0; p < 12; ++p) {
    double x = 0, y = 0;
    a >> x;
    b >> y;
    CHECK(std::abs(x - y) <= 1e-9);
  }
  const ffd::test::CliRun inside = run_cli("elbow_fix", "classify " + quoted(bar) + " " + quoted(images) + " --stack " + quoted(fix));
  REQUIRE(inside.code == 0);
  CHECK(inside.out.find("outside") == std::string::npos);  // every image of a point of the bar is inside
  const std::string out = scratch() + "/bent45.stl";
  const json warp = run_json("warp " + quoted(bar) + " " + quoted(out) + " --stack " + quoted(fix));
  CHECK(std::abs(warp["volume"].get<double>() - run_json("mass " + quoted(bar) + " --stack " + quoted(fix))["volume"].get<double>()) <= 1e-9);
}
