// One report schema (docs/cli.md "Reports"): every command's --json prints one JSON object that starts with the common
// fields `command`, `input`, `stack` and `units` with their types, a volume is `volume` with `error_estimate` wherever
// one is reported, and a failure under --json prints the error object {"error": {"code", "kind", "file", "line",
// "message"}} on stdout with the same exit code.
#include "support/cli_run.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ffd::test::quoted;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";
const std::string kMesh = kData + "bracket_bin.stl";

ffd::test::CliRun run(const std::string& args) { return ffd::test::run_cli("report_schema", args); }
std::string path(const std::string& name) { return ffd::test::cli_scratch("report_schema") + "/" + name; }

// The common head: the command as typed, input and stack as strings or null, units a string.
void check_head(const nlohmann::json& j, const std::string& command) {
  INFO(j.dump(2));
  REQUIRE(j.is_object());
  CHECK(j.at("command") == command);
  CHECK((j.at("input").is_string() || j.at("input").is_null()));
  CHECK((j.at("stack").is_string() || j.at("stack").is_null()));
  CHECK(j.at("units").is_string());
  CHECK_FALSE(j.contains("error"));
  // No dialects: the input file is `input`, the volume `volume` with `error_estimate`.
  CHECK_FALSE(j.contains("solid_inside_box"));
  if (j.contains("volume") && !j.at("volume").is_null()) CHECK(j.contains("error_estimate"));
}

nlohmann::json json_run(const std::string& args, int expect_code = 0) {
  const auto r = run(args);
  CHECK(r.code == expect_code);
  INFO(r.out);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("report schema: every command's --json starts with the common fields", "[cli][report_schema]") {
  const std::string fit = path("fit.json"), init = path("init.json"), moved = path("moved.json");
  std::ofstream(path("points.txt")) << "20 10 8\n100 100 100\n";
  const std::string pts = quoted(path("points.txt"));

  check_head(json_run("lattice init --box 0 0 0 10 4 2 --degree 3 3 3 -o " + quoted(init) + " --json"), "lattice init");
  const auto f = json_run("lattice fit " + quoted(kMesh) + " --degree 3 3 3 --margin 0.05 -o " + quoted(fit) + " --json");
  check_head(f, "lattice fit");
  CHECK(f["input"] == kMesh);
  CHECK(f["output"] == fit);
  check_head(json_run("lattice points " + quoted(fit) + " --json"), "lattice points");
  check_head(json_run("lattice move " + quoted(fit) + " --ijk 1 1 1 --by 0 0 1 -o " + quoted(moved) + " --json"),
             "lattice move");
  check_head(json_run("lattice drag " + quoted(fit) + " --from 20 10 8 --to 20 10 9 -o " + quoted(path("d.json")) + " --json"),
             "lattice drag");
  check_head(json_run("lattice preserve-volume " + quoted(moved) + " " + quoted(kMesh) + " -o " + quoted(path("p.json")) +
                      " --json"),
             "lattice preserve-volume");
  const auto c = json_run("check " + quoted(moved) + " --solid " + quoted(kMesh) + " --json");
  check_head(c, "check");
  CHECK(c["input"] == moved);
  CHECK(c["stack"] == moved);
  check_head(json_run("map " + quoted(moved) + " " + pts + " --json"), "map");
  const auto inv = json_run("inverse " + quoted(moved) + " " + pts + " --json");
  check_head(inv, "inverse");
  CHECK(inv["points"].size() == 2u);
  const auto m = json_run("mass " + quoted(kMesh) + " --stack " + quoted(moved) + " --json");
  check_head(m, "mass");
  CHECK(m["input"] == kMesh);
  CHECK(m["stack"] == moved);
  CHECK(m["volume"].is_number());
  CHECK_FALSE(m.contains("solid"));
  const auto cl = json_run("classify " + quoted(kMesh) + " " + pts + " --stack " + quoted(moved) + " --json");
  check_head(cl, "classify");
  CHECK(cl["labels"] == nlohmann::json::array({"inside", "outside"}));
  const auto w = json_run("warp " + quoted(kMesh) + " " + quoted(path("w.stl")) + " --stack " + quoted(moved) + " --json");
  check_head(w, "warp");
  CHECK(w["volume"] == w["volume_exact"]);
  CHECK(w["error_estimate"] == w["volume_exact_error_estimate"]);
  const auto cv = json_run("convert " + quoted(kMesh) + " " + quoted(path("b.vdb")) + " --voxel 0.5 --json");
  check_head(cv, "convert");
  CHECK(cv["volume"].is_number());
  const auto wl = json_run("warp " + quoted(path("b.vdb")) + " " + quoted(path("w.vdb")) + " --stack " + quoted(moved) + " --json");
  check_head(wl, "warp");
  check_head(json_run("convert " + quoted(path("b.vdb")) + " " + quoted(path("b.stl")) + " --json"), "convert");
  check_head(json_run("render " + quoted(kMesh) + " --stack " + quoted(moved) + " -o " + quoted(path("r.png")) +
                      " --size 64 48 --json"),
             "render");
  check_head(json_run("lattice export " + quoted(moved) + " " + quoted(path("net.obj")) + " --json"), "lattice export");
}

TEST_CASE("report schema: a failure under --json is one error object on stdout", "[cli][report_schema]") {
  // Invalid input with the file and line.
  std::ofstream(path("bad_points.txt")) << "1 2 3\n1 2\n";
  const std::string fit = path("fit_err.json");
  REQUIRE(run("lattice init --box 0 0 0 10 4 2 --degree 2 2 2 -o " + quoted(fit)).code == 0);
  const auto bad = json_run("map " + quoted(fit) + " " + quoted(path("bad_points.txt")) + " --json", 1);
  CHECK(bad["error"]["code"] == 1);
  CHECK(bad["error"]["kind"] == "invalid_input");
  CHECK(bad["error"]["file"] == path("bad_points.txt"));
  CHECK(bad["error"]["line"] == 2);
  CHECK(bad["error"]["message"].get<std::string>().find("expected 3 coordinates") != std::string::npos);
  // A usage error, from the parser and from a command.
  const auto usage = json_run("mass " + quoted(kMesh) + " --density 0 --json", 2);
  CHECK(usage["error"]["kind"] == "usage");
  const auto parse = json_run("mass --json", 2);
  CHECK(parse["error"]["code"] == 2);
  // An invalid result: the object, exit 3, nothing written.
  const std::string folded = path("folded.json");
  const auto fold = json_run("lattice move " + quoted(fit) + " --ijk 1 1 1 --by 40 0 0 -o " + quoted(folded) + " --json", 3);
  CHECK(fold["verdict"] == "fold");  // the edit report is the object here (it was printed before the exit)
  CHECK_FALSE(fold.contains("error"));
  CHECK_FALSE(fs::exists(folded));
  const auto missing = json_run("mass " + quoted(path("missing.stl")) + " --json", 1);
  CHECK(missing["error"]["file"] == path("missing.stl"));
}
