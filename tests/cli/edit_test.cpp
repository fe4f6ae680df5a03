// The edit commands end to end (docs/cli.md): `lattice drag` and `lattice preserve-volume` on real OpenSCAD and FreeCAD
// exports — targets hit after the whole stack (checked with `ffd map`), the JSON report's fields, a fold-inducing drag
// exits 3 with t* and writes nothing, --clamp writes a stack `ffd check` certifies, the volume kept or restored to
// 1e-12 (checked with `ffd mass`), pairs files and usage errors.
#include "support/cli_run.hpp"

#include "ffd/io/mesh/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/solids/mesh/repair.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using ffd::test::quoted;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";
const std::string kBracket = kData + "bracket_bin.stl";  // OpenSCAD export, box about [0, 40] x [0, 20] x [0, 16]
const std::string kPart = kData + "freecad_part_bin.stl";

ffd::test::CliRun run(const std::string& args) { return ffd::test::run_cli("edit_cli", args); }
std::string path(const std::string& name) { return ffd::test::cli_scratch("edit_cli") + "/" + name; }

std::string fitted(const std::string& solid, const std::string& name, const std::string& degree = "3 3 3") {
  const std::string p = path(name);
  REQUIRE(run("lattice fit " + quoted(solid) + " --degree " + degree + " --margin 0.05 -o " + quoted(p)).code == 0);
  return p;
}

nlohmann::json json_of(const std::string& text) { return nlohmann::json::parse(text); }

double volume_of(const std::string& solid, const std::string& stack) {
  const auto r = run("mass " + quoted(solid) + (stack.empty() ? "" : " --stack " + quoted(stack)) + " --json");
  REQUIRE(r.code == 0);
  return json_of(r.out)["volume"].get<double>();
}

}  // namespace

TEST_CASE("edit_cli: drag on an OpenSCAD export hits its targets after the stack", "[cli][edit_cli]") {
  const std::string fit = fitted(kBracket, "fit.json");
  const std::string out = path("dragged.json");
  fs::remove(out);
  const auto r = run("lattice drag " + quoted(fit) + " --from 20 10 8 --to 21 10.5 9.5 --from 30 5 8 --to 30 5 8.5 -o " +
                     quoted(out) + " --json");
  REQUIRE(r.code == 0);
  const auto j = json_of(r.out);
  for (const char* key : {"stage", "residual_max", "change_norm", "volume_before", "volume_after", "t_star", "verdict"})
    CHECK(j.contains(key));
  CHECK(j["verdict"] == "valid");
  CHECK(j["solvable"] == true);
  CHECK(j["t_star"].get<double>() == 1.0);
  CHECK(j["residual_max_relative"].get<double>() <= 1e-12);
  REQUIRE(fs::exists(out));
  // `ffd map` of the sources gives the targets.
  std::ofstream(path("from.txt")) << "20 10 8\n30 5 8\n";
  const auto m = run("map " + quoted(out) + " " + quoted(path("from.txt")));
  REQUIRE(m.code == 0);
  std::istringstream in(m.out);
  double x[6];
  for (double& v : x) in >> v;
  CHECK(std::abs(x[0] - 21) + std::abs(x[1] - 10.5) + std::abs(x[2] - 9.5) <= 1e-12 * 54);
  CHECK(std::abs(x[3] - 30) + std::abs(x[4] - 5) + std::abs(x[5] - 8.5) <= 1e-12 * 54);
  CHECK(run("check " + quoted(out) + " --solid " + quoted(kBracket)).code == 0);
}

TEST_CASE("edit_cli: a fold-inducing drag exits 3 with t*, --clamp writes a certified fraction", "[cli][edit_cli]") {
  const std::string fit = fitted(kPart, "fit_fold.json");
  const std::string out = path("folded.json");
  fs::remove(out);
  // Two points close together pulled far apart in opposite directions: the lattice must fold.
  const std::string drag = "lattice drag " + quoted(fit) + " --from 20 10 5 --to 20 10 25 --from 24 10 5 --to 24 10 -15";
  const auto r = run(drag + " -o " + quoted(out) + " --json");
  CHECK(r.code == 3);
  CHECK_FALSE(fs::exists(out));
  const auto j = json_of(r.out);
  CHECK(j["verdict"] == "fold");
  CHECK(j["written"] == false);
  const double t_star = j["t_star"].get<double>();
  CHECK(t_star > 0.0);
  CHECK(t_star < 1.0);
  CHECK(j["path"]["fold"]["t"].get<double>() >= t_star);
  CHECK(r.err.find("--clamp") != std::string::npos);

  const auto c = run(drag + " --clamp --solid " + quoted(kPart) + " -o " + quoted(out) + " --json");
  REQUIRE(c.code == 0);
  const auto jc = json_of(c.out);
  CHECK(jc["t_written"].get<double>() == t_star);
  CHECK(jc["verdict"] == "valid");
  CHECK(jc["residual_max"].get<double>() > 0.0);  // only part of the way
  REQUIRE(fs::exists(out));
  CHECK(run("check " + quoted(out) + " --solid " + quoted(kPart)).code == 0);
}

TEST_CASE("edit_cli: drag --preserve-volume keeps the exact volume, preserve-volume restores it", "[cli][edit_cli]") {
  const std::string fit = fitted(kBracket, "fit_vol.json");
  const double v0 = volume_of(kBracket, "");
  const std::string kept = path("kept.json"), plain = path("plain.json"), restored = path("restored.json");
  const std::string drag = "lattice drag " + quoted(fit) + " --from 20 10 8 --to 22 11 11";
  REQUIRE(run(drag + " --preserve-volume " + quoted(kBracket) + " -o " + quoted(kept)).code == 0);
  CHECK(std::abs(volume_of(kBracket, kept) - v0) <= 1e-12 * v0);
  REQUIRE(run(drag + " -o " + quoted(plain)).code == 0);
  const double v_plain = volume_of(kBracket, plain);
  CHECK(std::abs(v_plain - v0) > 1e-3 * v0);
  const auto p = run("lattice preserve-volume " + quoted(plain) + " " + quoted(kBracket) + " -o " + quoted(restored) + " --json");
  REQUIRE(p.code == 0);
  const auto j = json_of(p.out);
  CHECK(j["volume_before"].get<double>() == Approx(v_plain).epsilon(1e-14));
  CHECK(j["volume_steps"].get<int>() <= 3);
  CHECK(std::abs(volume_of(kBracket, restored) - v0) <= 1e-12 * v0);
  CHECK(run("check " + quoted(restored) + " --solid " + quoted(kBracket)).code == 0);
  // --target: a given volume instead.
  const auto t = run("lattice preserve-volume " + quoted(plain) + " " + quoted(kBracket) + " --target 5000 -o " +
                     quoted(restored));
  REQUIRE(t.code == 0);
  CHECK(std::abs(volume_of(kBracket, restored) - 5000.0) <= 1e-12 * 5000.0);
}

TEST_CASE("edit_cli: pairs files, and refusals that name what is wrong", "[cli][edit_cli]") {
  const std::string fit = fitted(kBracket, "fit_err.json");
  const std::string out = path("err.json");
  std::ofstream(path("pairs.txt")) << "# from            to\n20 10 8  21 10 8\n30, 5, 8, 30, 5, 9  # commas\n";
  const auto ok = run("lattice drag " + quoted(fit) + " --pairs " + quoted(path("pairs.txt")) + " -o " + quoted(out) + " --json");
  REQUIRE(ok.code == 0);
  CHECK(json_of(ok.out)["pairs"] == 2);
  std::ofstream(path("bad_pairs.txt")) << "20 10 8 21 10 8\n20 10 8 21 10\n";
  const auto bad = run("lattice drag " + quoted(fit) + " --pairs " + quoted(path("bad_pairs.txt")) + " -o " + quoted(out));
  CHECK(bad.code == 1);
  CHECK(bad.err.find("bad_pairs.txt:2") != std::string::npos);
  CHECK(bad.err.find("expected 6 coordinates") != std::string::npos);
  // Usage errors (exit 2).
  CHECK(run("lattice drag " + quoted(fit) + " --from 1 2 3 -o " + quoted(out)).code == 2);
  CHECK(run("lattice drag " + quoted(fit) + " --from 20 10 8 --to 21 10 8 --json").code == 2);
  CHECK(run("lattice drag " + quoted(fit) + " --from 20 10 8 --to 21 10 8 --stage 4 -o " + quoted(out)).code == 2);
  // A source outside the lattice box: invalid input naming the pair.
  const auto outside = run("lattice drag " + quoted(fit) + " --from 200 10 8 --to 21 10 8 -o " + quoted(out));
  CHECK(outside.code == 1);
  CHECK(outside.err.find("--from/--to pair 1") != std::string::npos);
  CHECK(outside.err.find("outside stage 0's box") != std::string::npos);
  // An implicit solid has no exact volume gradient: exit 2 with the way forward.
  std::ofstream(path("ball.json")) << R"({"format": "ffd-implicit", "version": 1, "solid": {"type": "sphere", "radius": 5, "translate": [20, 10, 8]}})";
  const auto imp = run("lattice preserve-volume " + quoted(fit) + " " + quoted(path("ball.json")) + " -o " + quoted(out));
  CHECK(imp.code == 2);
  CHECK(imp.err.find("ffd convert") != std::string::npos);
}

TEST_CASE("edit_cli: lattice points lists the net, lattice move moves only free points, certified", "[cli][edit_cli]") {
  const std::string fit = fitted(kBracket, "fit_move.json");
  const auto p = run("lattice points " + quoted(fit) + " --json");
  REQUIRE(p.code == 0);
  const auto j = json_of(p.out);
  REQUIRE(j["points"].size() == 64u);
  CHECK(j["free_points"] == 8);
  // index = (i*(m+1) + j)*(n+1) + k, free exactly when every index is interior.
  for (const auto& pt : j["points"]) {
    const int i = pt["ijk"][0], jj = pt["ijk"][1], k = pt["ijk"][2];
    CHECK(pt["index"] == (i * 4 + jj) * 4 + k);
    CHECK(pt["free"] == (i >= 1 && i <= 2 && jj >= 1 && jj <= 2 && k >= 1 && k <= 2));
    CHECK(pt["rest"] == pt["position"]);
  }
  const auto text = run("lattice points " + quoted(fit));
  REQUIRE(text.code == 0);
  CHECK(text.out.find("21  1 1 1") != std::string::npos);  // index 21 = (1, 1, 1)

  const std::string moved = path("moved.json");
  const auto m = run("lattice move " + quoted(fit) + " --ijk 2 1 2 --ijk 0 0 0 --by 0 0 3 -o " + quoted(moved) + " --json");
  REQUIRE(m.code == 0);
  const auto jm = json_of(m.out);
  CHECK(jm["moved"] == 1);
  CHECK(jm["skipped_rest_points"] == 1);  // (0, 0, 0) is a rest point
  CHECK(jm["verdict"] == "valid");
  CHECK(m.err.find("kept at rest") != std::string::npos);
  const auto after = json_of(run("lattice points " + quoted(moved) + " --json").out);
  const int idx = (2 * 4 + 1) * 4 + 2;
  CHECK(after["points"][idx]["position"][2].get<double>() ==
        Approx(after["points"][idx]["rest"][2].get<double>() + 3.0).epsilon(1e-15));
  CHECK(after["points"][0]["position"] == after["points"][0]["rest"]);
  CHECK(run("check " + quoted(moved) + " --solid " + quoted(kBracket)).code == 0);
  // --near and --inside select by current position; a move that folds exits 3 and writes nothing. Moving the one
  // point (1, 1, 1) by δ along x gives det J = 1 + (δ/44) B1'(s) B1(t) B1(u), whose minimum 1 - (δ/44)(4/9)^2 is 0 at
  // δ = 44 (9/4)^2 = 222.75: the path of a 300 move folds at t = 222.75/300.
  const std::string folded = path("move_folded.json");
  fs::remove(folded);
  const auto f = run("lattice move " + quoted(fit) + " --near 13 5 5 --radius 3 --by 300 0 0 -o " + quoted(folded) + " --json");
  CHECK(f.code == 3);
  CHECK_FALSE(fs::exists(folded));
  CHECK(f.err.find("t* = ") != std::string::npos);
  const double t_fold = 44.0 * (9.0 / 4.0) * (9.0 / 4.0) / 300.0;
  const auto jf = json_of(f.out);
  CHECK(jf["moved"] == 1);
  CHECK(jf["t_star"].get<double>() <= t_fold);
  CHECK(jf["t_star"].get<double>() >= t_fold - 1e-3);
  const auto in = run("lattice move " + quoted(fit) + " --inside -5 -5 -5 50 50 50 --by 0 0 1 -o " + quoted(moved) + " --json");
  REQUIRE(in.code == 0);
  CHECK(json_of(in.out)["moved"] == 8);
  // Usage errors.
  CHECK(run("lattice move " + quoted(fit) + " --by 0 0 1 -o " + quoted(moved)).code == 2);
  CHECK(run("lattice move " + quoted(fit) + " --ijk 4 0 0 --by 0 0 1 -o " + quoted(moved)).code == 2);
  CHECK(run("lattice move " + quoted(fit) + " --near 1 1 1 --by 0 0 1 -o " + quoted(moved)).code == 2);
  CHECK(run("lattice move " + quoted(fit) + " --ijk 0 0 0 --by 0 0 1 -o " + quoted(moved)).code == 1);  // none free
}

TEST_CASE("edit_cli: lattice export writes the net as OBJ lines or STL tubes", "[cli][edit_cli]") {
  const std::string fit = fitted(kBracket, "fit_export.json");
  const std::string moved = path("export_moved.json");
  REQUIRE(run("lattice move " + quoted(fit) + " --ijk 1 1 1 --by 0 0 2 -o " + quoted(moved)).code == 0);
  const std::string obj = path("net.obj"), stl = path("net.stl");
  const auto o = run("lattice export " + quoted(moved) + " " + quoted(obj));
  REQUIRE(o.code == 0);
  const std::string text = ffd::test::slurp_file(obj);
  std::size_t v = 0, l = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    v += line.rfind("v ", 0) == 0;
    l += line.rfind("l ", 0) == 0;
  }
  CHECK(v == 64u);
  CHECK(l == 144u);  // 3 * 4 * 4 * 3 edges of a 4 x 4 x 4 net
  CHECK(text.find("\nv -2 -2 -2\n") != std::string::npos);
  const auto s = run("lattice export " + quoted(moved) + " " + quoted(stl) + " --radius 0.1");
  REQUIRE(s.code == 0);
  ffd::io::MeshReadOptions ro;
  ro.allow_self_intersections = true;  // tubes meet at the control points: a picture, not a solid
  const auto mesh = ffd::io::read_mesh(stl, ro);
  CHECK(mesh.report.repair.inverted_shells == 0u);
  CHECK(mesh.report.repair.reoriented_polygons == 0u);
  CHECK(mesh.report.repair.shells == 64u + 144u);
  CHECK(run("lattice export " + quoted(moved) + " " + quoted(path("net.3mf"))).code == 1);
}
