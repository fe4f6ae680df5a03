// Honest words and small comforts of the reports (docs/cli.md): "smallest det J seen" from an interior grid, folds
// located before and after their stage with the nearest free control points, containment said to be unchecked,
// `undecided` with a next step, `map` warning about a folded stack, "did you mean" on an unknown field and the column
// of an error in a one-line JSON file, units and the
// inertia convention in `mass`, `classify --echo`.
#include "support/cli_run.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

using ffd::test::quoted;

namespace {

const std::string kMesh = std::string(FFD_TEST_DATA_DIR) + "/mesh/bracket_bin.stl";

ffd::test::CliRun run(const std::string& args) { return ffd::test::run_cli("words", args); }
std::string path(const std::string& name) { return ffd::test::cli_scratch("words") + "/" + name; }
bool has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A degree-3 lattice on [0, 44] x [0, 24] x [0, 20] with control point (1, 1, 1) moved by dx along x.
std::string moved_lattice(const std::string& name, double dx) {
  const std::string p = path(name);
  REQUIRE(run("lattice init --box 0 0 0 44 24 20 --degree 3 3 3 -o " + quoted(p)).code == 0);
  REQUIRE(run("lattice move " + quoted(p) + " --ijk 1 1 1 --by " + std::to_string(dx) + " 0 0 --rest-layers 1 -o " +
              quoted(p) + " --clamp").code == 0);
  return p;
}

}  // namespace

TEST_CASE("words: the smallest det J seen comes from inside the box, not only its corners", "[cli][words]") {
  const std::string p = moved_lattice("inner.json", 100.0);  // det J = 1 + (100/44) B1' B1 B1: below 1 inside
  const auto r = run("check " + quoted(p) + " --json");
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["stages"][0]["min_det_found"].get<double>() < 0.9);
  CHECK(j["stages"][0]["min_det_found"].get<double>() >= j["stages"][0]["min_det_lower_bound"].get<double>());
}

TEST_CASE("words: a fold is located before and after its stage, with the control points that cause it", "[cli][words]") {
  // The same move past the fold: build it by hand (move --clamp would stop short of the fold).
  const std::string p = path("fold.json");
  std::ofstream(p) << R"({"format": "ffd-stack", "version": 1, "stages": [{"type": "bernstein", "origin": [0, 0, 0],
    "axes": [[44, 0, 0], [0, 24, 0], [0, 0, 20]], "degree": [1, 1, 1],
    "control_points": [[0, 0, 0], [0, 0, 20], [0, 24, 0], [0, 24, 20], [44, 0, 0], [44, 0, 20], [-10, 24, 0], [44, 24, 20]]}]})";
  const auto t = run("check " + quoted(p));
  CHECK(t.code == 3);
  CHECK(has(t.out, "before this stage;"));
  CHECK(has(t.out, "after it): det J = "));
  const auto j = nlohmann::json::parse(run("check " + quoted(p) + " --json").out);
  const auto& fold = j["stages"][0]["folds"][0];
  CHECK(fold["deformed_point"].size() == 3u);
  CHECK(fold["nearest_free_control_points"].size() >= 1u);  // a global lattice: every point is free
  // map through it warns, and still maps.
  std::ofstream(path("pts.txt")) << "1 1 1\n";
  const auto m = run("map " + quoted(p) + " " + quoted(path("pts.txt")));
  CHECK(m.code == 0);
  CHECK(has(m.err, "warning"));
  CHECK(has(m.err, "not a valid deformation"));
  // A local lattice names its nearest free control point by index and (i, j, k).
  const std::string local = path("local_fold.json");
  std::ofstream(local) << R"({"format": "ffd-stack", "version": 1, "stages": [{"type": "bernstein", "origin": [0, 0, 0],
    "axes": [[44, 0, 0], [0, 24, 0], [0, 0, 20]], "degree": [2, 2, 2],
    "displacements": [[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],
                      [0,0,0],[0,0,0],[0,0,0],[0,0,0],[-200,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],
                      [0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}]})";
  const auto l = run("check " + quoted(local));
  CHECK(l.code == 3);
  CHECK(has(l.out, "nearest free control points: 13 (1 1 1)"));
}

TEST_CASE("words: containment unchecked, undecided with a next step, did you mean", "[cli][words]") {
  const std::string g = path("global.json");
  REQUIRE(run("lattice fit " + quoted(kMesh) + " --degree 1 1 1 -o " + quoted(g)).code == 0);
  REQUIRE(run("lattice move " + quoted(g) + " --ijk 1 1 1 --by 1 0 0 -o " + quoted(g)).code == 0);
  const auto c = run("check " + quoted(g));
  CHECK(c.code == 0);
  CHECK(has(c.out, "solid containment not checked"));
  CHECK(nlohmann::json::parse(run("check " + quoted(g) + " --json").out)["stages"][0]["solid_fit"]["checked"] == false);
  CHECK(nlohmann::json::parse(run("check " + quoted(g) + " --solid " + quoted(kMesh) + " --json").out)["stages"][0]["solid_fit"]["checked"] == true);
  // A bend is undecided without the solid it acts on: the report says what to do.
  const std::string b = path("bend.json");
  std::ofstream(b) << R"({"format": "ffd-stack", "version": 1, "stages": [{"type": "bend", "origin": [0, 10, 0],
    "axis": [1, 0, 0], "toward": [0, 0, -1], "range": [12, 28], "profile": "smooth", "angle_degrees": 90}]})";
  const auto u = run("check " + quoted(b));
  CHECK(u.code == 3);
  CHECK(has(u.out, "next: "));
  CHECK(has(u.out, "--solid"));
  CHECK(run("check " + quoted(b) + " --solid " + quoted(kMesh)).code == 0);
  CHECK(run("check " + quoted(b) + " --effort 0").code == 2);
  std::ofstream(path("typo.json")) << R"({"format": "ffd-stack", "version": 1, "stages": [{"type": "bend", "origin": [0, 10, 0],
    "axis": [1, 0, 0], "toward": [0, 0, -1], "range": [12, 28], "profile": "smooth", "angle_degree": 90}]})";
  const auto t = run("check " + quoted(path("typo.json")));
  CHECK(t.code == 1);
  CHECK(has(t.err, "did you mean \"angle_degrees\"?"));
  // A stack on one line: the line number says nothing, so the column is given.
  std::ofstream(path("one_line.json")) << R"({"format": "ffd-stack", "version": 1, "stages": [{"type": "bernstein", "origin": [0, 0, 0], "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "degree": [1, 1, 1], "colour": 3}]})";
  const auto o = run("check " + quoted(path("one_line.json")));
  CHECK(o.code == 1);
  CHECK(has(o.err, "one_line.json:1: unknown field stages[0].colour"));
  CHECK(has(o.err, "(column 164)"));  // the key "colour", columns 157 to 164
}

TEST_CASE("words: mass states units and conventions, classify echoes points", "[cli][words]") {
  const auto m = run("mass " + quoted(kMesh));
  REQUIRE(m.code == 0);
  CHECK(has(m.out, " mm^3\n"));
  CHECK(has(m.out, "products of inertia with their minus sign"));
  CHECK(has(m.out, "exact for this tessellation"));
  const std::string g = path("units.json");
  REQUIRE(run("lattice fit " + quoted(kMesh) + " --degree 1 1 1 -o " + quoted(g)).code == 0);
  const auto w = run("mass " + quoted(kMesh) + " --stack " + quoted(g) + " --units inch");
  CHECK(w.code == 0);
  CHECK(has(w.err, "is in mm but --units says the solid is in inch"));
  CHECK(has(w.out, " inch^3\n"));
  std::ofstream(path("cls.txt")) << "20 10 8\n100 0 0\n";
  const auto e = run("classify " + quoted(kMesh) + " " + quoted(path("cls.txt")) + " --echo");
  CHECK(e.code == 0);
  CHECK(e.out == "20 10 8 inside\n100 0 0 outside\n");
}
