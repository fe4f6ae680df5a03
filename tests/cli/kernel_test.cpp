// End-to-end tests of the `ffd` program's kernel commands (docs/cli.md): `lattice init`, `check`, `map`, `inverse`.
// Each test runs build/bin/ffd in a shell with files in a temporary directory and checks stdout, stderr, the
// exit code (0 ok, 1 invalid input, 2 usage, 3 invalid result) and that failed runs write no output file.
// Oracles: the naive reference FFD and closed forms from tests/support, and the library's own batch paths
// (the program must print exactly what the library computes).
#include "ffd/io/text/points.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/bernstein/simd.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stages/blend/blend.hpp"
#include "support/bent_lattices.hpp"
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"

#include "ffd/kernel/bernstein/simd.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::DeformationStack;
using ffd::kernel::Frame;
using ffd::kernel::Vec3;
using json = nlohmann::json;

/// Scratch directory for the whole test binary, removed at exit.
const fs::path& scratch() {
  struct Dir {
    fs::path path;
    Dir() {
      path = fs::temp_directory_path() / ("ffd_cli_test-" + std::to_string(::getpid()));
      fs::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static Dir dir;
  return dir.path;
}

std::string file(const std::string& name) { return (scratch() / name).string(); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

/// Runs `ffd ARGS` in the scratch directory with `input` on stdin.
Run run_ffd(const std::string& args, const std::string& input = "") {
  static int counter = 0;
  const std::string tag = std::to_string(counter++);
  const std::string in = file("stdin-" + tag), out = file("stdout-" + tag), err = file("stderr-" + tag);
  spit(in, input);
  const std::string command = "cd '" + scratch().string() + "' && '" FFD_BINARY_DIR "/bin/ffd' " + args + " < '" + in +
                              "' > '" + out + "' 2> '" + err + "'";
  const int status = std::system(command.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(in);
  fs::remove(out);
  fs::remove(err);
  UNSCOPED_INFO("ffd " << args << "\n  exit " << r.code << "\n  stderr: " << r.err);
  return r;
}

bool contains(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

/// Parses ffd's "x y z" output lines.
std::vector<Vec3> parse_points(const std::string& text) {
  std::vector<Vec3> pts;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string a, b, c;
    l >> a >> b >> c;
    pts.emplace_back(std::strtod(a.c_str(), nullptr), std::strtod(b.c_str(), nullptr), std::strtod(c.c_str(), nullptr));
  }
  return pts;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

DeformationStack one_stage(BernsteinLattice lattice, const std::string& name = "") {
  DeformationStack s;
  s.push_back(std::make_unique<BernsteinStage>(std::move(lattice), name));
  return s;
}

std::string write_points_file(const std::string& name, const std::vector<Vec3>& pts) {
  std::vector<double> xyz;
  for (const Vec3& p : pts) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  const std::string path = file(name);
  ffd::io::write_points(path, xyz.data(), pts.size());
  return path;
}

/// Residual tolerance of the kernel's inverse (docs/design.md §3: 1e-12 × lattice diameter), with a factor 10 for the
/// rounding of evaluating the oracle's closed-form inverse.
constexpr double kInverseTolerance = 10 * 1e-12;

}  // namespace

TEST_CASE("ffd lattice init: an undeformed stack on the box, to stdout or -o", "[cli][lattice_init]") {
  const Run r = run_ffd("lattice init --box -1 -2 -3 1 2 5 --degree 2 3 1");
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const DeformationStack stack = ffd::io::parse_stack(r.out, "stdout");
  REQUIRE(stack.size() == 1);
  const auto& lat = dynamic_cast<const BernsteinStage&>(stack.stage(0)).lattice();
  CHECK(lat.degree() == ffd::kernel::Degree{2, 3, 1});
  CHECK(lat.frame().origin() == Vec3(-1, -2, -3));
  CHECK(lat.frame().axes() == Vec3(2, 4, 8).asDiagonal().toDenseMatrix());
  // Undeformed: control points at X0 + (i/l) S + (j/m) T + (k/n) U, so the map is the identity.
  constexpr double kRest = 8 * std::numeric_limits<double>::epsilon() * 8.0;  // a product and sums of size <= 8
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 3; ++j)
      for (int k = 0; k <= 1; ++k)
        CHECK((lat.control_point(i, j, k) - Vec3(-1 + 2.0 * i / 2, -2 + 4.0 * j / 3, -3 + 8.0 * k)).norm() <= kRest);

  const std::string out = file("init.json");
  const Run w = run_ffd("lattice init --box 0 0 0 1 1 1 --degree 1 1 1 -o init.json");
  REQUIRE(w.code == 0);
  CHECK(w.out.empty());
  CHECK(ffd::io::read_stack(out).size() == 1);
  // -o and stdout give the same text.
  CHECK(slurp(out) == run_ffd("lattice init --box 0 0 0 1 1 1 --degree 1 1 1").out);
}

TEST_CASE("ffd lattice init: usage errors exit 2 and leave the output file alone", "[cli][lattice_init]") {
  const std::string out = file("keep.json");
  spit(out, "keep");
  for (const char* args : {"--box 0 0 0 1 1 1 --degree 0 1 1", "--box 0 0 0 1 1 1 --degree 1 13 1",
                           "--box 0 0 0 1 1 1 --degree 1 1", "--box 0 0 0 1 1 --degree 1 1 1",
                           "--box 0 0 0 1 -1 1 --degree 1 1 1", "--box 0 0 0 0 1 1 --degree 1 1 1",
                           "--degree 1 1 1", "--box 0 0 0 1 1 1", "--box 0 0 0 1 1 1 --degree 1 1 1 --bogus"}) {
    const Run r = run_ffd(std::string("lattice init ") + args + " -o keep.json");
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK_FALSE(r.err.empty());
    CHECK(slurp(out) == "keep");
  }
  CHECK(contains(run_ffd("lattice init --box 0 0 0 1 -1 1 --degree 1 1 1").err, "Y1 (-1) must be greater than Y0 (0)"));
  // Only the files we made are in the directory: no temporaries left behind.
  for (const auto& e : fs::directory_iterator(scratch())) CHECK(e.path().filename().string().rfind(".", 0) != 0);
}

TEST_CASE("ffd lattice init: an unwritable -o exits 1 naming the path, writing nothing", "[cli][lattice_init]") {
  const Run r = run_ffd("lattice init --box 0 0 0 1 1 1 --degree 1 1 1 -o no-such-dir/out.json");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "no-such-dir/out.json"));
  CHECK(r.out.empty());
  CHECK_FALSE(fs::exists(scratch() / "no-such-dir"));
}

TEST_CASE("ffd: subcommands have --help, and a missing or unknown subcommand is a usage error", "[cli]") {
  for (const char* cmd : {"--help", "lattice --help", "lattice init --help", "check --help", "map --help", "inverse --help"}) {
    const Run r = run_ffd(cmd);
    CHECK(r.code == 0);
    CHECK(contains(r.out, "Usage"));
  }
  CHECK(run_ffd("").code == 2);
  CHECK(run_ffd("lattice").code == 2);
  CHECK(run_ffd("frobnicate").code == 2);
  CHECK(run_ffd("check").code == 2);  // STACK is required
}

TEST_CASE("ffd --version: the version and the SIMD target in use, FFD_SIMD forces a lower one or is refused",
          "[cli][version]") {
  namespace bz = ffd::kernel::bernstein;
  struct Unset {
    ~Unset() { unsetenv("FFD_SIMD"); }
  } unset;
  unsetenv("FFD_SIMD");
  const auto targets = bz::supported_simd_targets();
  REQUIRE(!targets.empty());
  const Run best = run_ffd("--version");
  REQUIRE(best.code == 0);
  CHECK(best.out.rfind("ffd ", 0) == 0);
  CHECK(contains(best.out, "SIMD target: " + targets.front() + " "));
  CHECK(best.err.empty());
  for (const std::string& t : targets) {
    setenv("FFD_SIMD", t.c_str(), 1);
    const Run r = run_ffd("--version");
    REQUIRE(r.code == 0);
    CHECK(contains(r.out, "SIMD target: " + t + " "));
    CHECK(r.err.empty());
  }
  // An unknown name, and a target this build or processor lacks, are ignored with a note on stderr.
  for (const std::string& bad : {std::string("avx1024"), std::string("neon"), std::string("avx512")}) {
    if (std::find(targets.begin(), targets.end(), bad) != targets.end()) continue;
    setenv("FFD_SIMD", bad.c_str(), 1);
    const Run r = run_ffd("--version");
    REQUIRE(r.code == 0);
    CHECK(contains(r.out, "SIMD target: " + targets.front() + " "));
    CHECK(contains(r.err, "FFD_SIMD=" + bad));
    CHECK(contains(r.err, "ignored, using " + targets.front()));
  }
}

TEST_CASE("ffd check: a rest lattice is valid, exit 0, with the JSON fields of docs/cli.md", "[cli][check]") {
  ffd::io::write_stack(one_stage(BernsteinLattice(Frame::axis_aligned(Vec3(0, 0, 0), Vec3(3, 2, 1)), {3, 2, 2}), "rest"),
                       file("rest.json"));
  const Run r = run_ffd("check rest.json --json");
  REQUIRE(r.code == 0);
  const json j = json::parse(r.out);
  CHECK(j["verdict"] == "valid");
  REQUIRE(j["stages"].size() == 1);
  const json& s = j["stages"][0];
  CHECK(s["index"] == 0);
  CHECK(s["name"] == "rest");
  CHECK(s["verdict"] == "valid");
  REQUIRE(s["min_det_lower_bound"].is_number());
  REQUIRE(s["min_det_found"].is_number());
  // The identity has det J = 1 everywhere: the bound is below (or at) 1 and positive; the minimum seen is 1.
  constexpr double kDetRounding = 1e-9;  // rounding of the det J coefficients of a degree (8,5,5) product
  CHECK(s["min_det_lower_bound"].get<double>() > 0.0);
  CHECK(s["min_det_lower_bound"].get<double>() <= 1.0 + kDetRounding);
  CHECK(std::abs(s["min_det_found"].get<double>() - 1.0) <= kDetRounding);
  CHECK(s["folds"].is_array());
  CHECK(s["folds"].empty());
  CHECK(s["rule"].is_string());
  CHECK_FALSE(s["rule"].get<std::string>().empty());
  CHECK(s["detail"].is_string());
  CHECK(s["injective"] == true);

  const Run text = run_ffd("check rest.json");
  CHECK(text.code == 0);
  CHECK(contains(text.out, "rest.json: valid"));
  CHECK(contains(text.out, "stage 0 \"rest\""));
}

TEST_CASE("ffd check: a folded lattice exits 3 and reports folds where det J <= 0", "[cli][check]") {
  ffd::test::Rng rng(5);
  const Frame frame = ffd::test::random_frame(rng);
  // det J = 1 + (push/l) g'(s) W_m(t) W_n(u) with g = B_1^3: g' reaches -1 at s = 2/3 and W_3(1/2)^2 = 0.5625,
  // so a push of 8 cells gives det J = 1 - 1.5 < 0 there.
  const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {3, 3, 3}, 1, 1, 8.0);
  ffd::io::write_stack(one_stage(folded.lattice, "folded"), file("folded.json"));

  const Run r = run_ffd("check folded.json --json");
  CHECK(r.code == 3);
  const json j = json::parse(r.out);
  CHECK(j["verdict"] == "fold");
  const json& s = j["stages"][0];
  CHECK(s["verdict"] == "fold");
  REQUIRE(s["folds"].is_array());
  REQUIRE_FALSE(s["folds"].empty());
  // Each reported place is in the box and the closed-form det J there is <= 0 (up to the rounding of a value
  // of size ~1 computed from degree-3 polynomials).
  constexpr double kDetValueRounding = 1e-12;
  for (const json& f : s["folds"]) {
    const Vec3 p(f["point"][0].get<double>(), f["point"][1].get<double>(), f["point"][2].get<double>());
    const Vec3 stu = frame.to_local(p);
    CHECK(ffd::kernel::in_unit_cube(stu, 1e-12));
    CHECK(folded.closed_form_det(stu) <= kDetValueRounding);
    CHECK(std::abs(f["det"].get<double>() - folded.closed_form_det(stu)) <= 1e-9);
  }
  CHECK(s["min_det_found"].get<double>() <= 0.0);

  const Run text = run_ffd("check folded.json");
  CHECK(text.code == 3);
  CHECK(contains(text.out, "folded.json: fold"));
  CHECK(contains(text.out, "fold at ("));
  CHECK(contains(text.err, "not certified valid"));
}

TEST_CASE("ffd check: a blend's weight box is certified (exit 0), or its folding pose reported (exit 3)",
          "[cli][check][blend]") {
  // A degree-3 block at rest and one shape that pushes the middle of its interior along x: the folded lattice's push
  // (det J = 1 + w (push/l) g'(s) W_m(t) W_n(u), tests/support/random_lattice.hpp). With 8 cells det J < 0 at w = 1;
  // on [0, 0.5] det J >= 1 - 0.5 * 8/3 * 0.5625 = 0.25 > 0.
  const Frame frame = Frame::axis_aligned(Vec3(0, 0, 0), Vec3(10, 4, 2));
  const ffd::test::FoldedLattice folded = ffd::test::folded_lattice(frame, {3, 3, 3}, 1, 1, 8.0);
  const BernsteinLattice rest(frame, {3, 3, 3});
  ffd::kernel::BlendShape push{"push", {}};
  for (int p = 0; p < rest.num_control_points(); ++p)
    push.displacements.push_back(folded.lattice.control_points()[p] - rest.control_points()[p]);
  auto write_blend = [&](const std::string& name, double hi) {
    DeformationStack s;
    s.push_back(std::make_unique<ffd::kernel::BlendStage>(rest, std::vector<ffd::kernel::BlendShape>{push},
                                                           std::vector<double>{0.1},
                                                           std::vector<ffd::kernel::WeightInterval>{{0.0, hi}}, "bulge"));
    ffd::io::write_stack(s, file(name));
  };
  write_blend("blend_ok.json", 0.5);
  const Run ok = run_ffd("check blend_ok.json --json");
  CHECK(ok.code == 0);
  const json j = json::parse(ok.out);
  CHECK(j["verdict"] == "valid");
  CHECK(j["stages"][0]["rule"] == "blend_weight_box+rest_boundary");
  CHECK(j["stages"][0]["min_det_lower_bound"].get<double>() > 0.0);
  CHECK(j["stages"][0]["min_det_lower_bound"].get<double>() <= 0.25 + 1e-9);

  write_blend("blend_fold.json", 1.0);
  const Run bad = run_ffd("check blend_fold.json");
  CHECK(bad.code == 3);
  CHECK(contains(bad.out, "blend_fold.json: fold"));
  CHECK(contains(bad.out, "at the pose ("));
  CHECK(contains(bad.out, "in the sub-box of weights"));
  CHECK(contains(bad.err, "not certified valid"));
  CHECK(contains(bad.err, "blend_weight_box"));
}

TEST_CASE("ffd check: a bar bent to overlap itself is not valid (exit 3)", "[cli][check]") {
  const ffd::test::OverlappingBar bar = ffd::test::overlapping_bar();
  ffd::io::write_stack(one_stage(bar.lattice), file("bar.json"));
  const Run r = run_ffd("check bar.json --json");
  CHECK(r.code == 3);
  const json j = json::parse(r.out);
  CHECK(j["verdict"] == "not_injective");
  // The boundary-embedding rule found two boundary points with one image, and says what it cost.
  const json& s = j["stages"][0];
  CHECK(contains(s["rule"].get<std::string>(), "boundary_embedding"));
  REQUIRE(s["injectivity_witness"].size() == 2);
  const auto point = [](const json& p) { return Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()); };
  const Vec3 a = point(s["injectivity_witness"][0]), b = point(s["injectivity_witness"][1]);
  const double diam = bar.lattice.diameter();
  CHECK((a - b).norm() > 1e-6 * diam);
  CHECK((bar.lattice.map(a) - bar.lattice.map(b)).norm() <= 1e-10 * diam);
  CHECK(s["boundary_embedding"]["patch_pairs_examined"].get<long>() > 0);
}

TEST_CASE("ffd check: bends and twists of 90 degrees and more are valid by the boundary embedding", "[cli][check]") {
  for (const auto& [name, lattice] : {std::pair{std::string("bend90"), ffd::test::bent_bar(90.0)},
                                      std::pair{std::string("bend330"), ffd::test::bent_bar(330.0)},
                                      std::pair{std::string("twist360"), ffd::test::twisted_bar(360.0)}}) {
    ffd::io::write_stack(one_stage(lattice, name), file(name + ".json"));
    const Run r = run_ffd("check " + name + ".json --json");
    CHECK(r.code == 0);
    const json j = json::parse(r.out);
    CHECK(j["verdict"] == "valid");
    const json& s = j["stages"][0];
    CHECK(s["rule"] == "bernstein_coefficients+boundary_embedding");
    CHECK(s["injective"] == true);
    CHECK(s["boundary_embedding"]["patches_examined"].get<long>() >= 6);
    CHECK(s["boundary_embedding"]["patch_pairs_examined"].get<long>() > 0);
    CHECK(s["boundary_embedding"]["seconds"].get<double>() >= 0.0);
    // Text: one line says which rule proved injectivity and what it cost.
    const Run text = run_ffd("check " + name + ".json");
    CHECK(text.code == 0);
    CHECK(contains(text.out, "rule: bernstein_coefficients+boundary_embedding; injective: yes"));
    CHECK(contains(text.out, "the boundary's image is embedded ("));
    CHECK(contains(text.out, "patch pairs"));
  }
}

TEST_CASE("ffd warp: an OpenSCAD strap through a certified 180-degree bend is a valid solid", "[cli][warp]") {
  // tests/data/mesh/strap.scad (exported by OpenSCAD 2021) lies inside [0,82] x [0,14] x [0,6]; the global
  // lattice on that box bends it by 180 degrees toward +y.
  ffd::test::BarShape box;
  box.length = 82.0;
  box.width = 14.0;
  box.height = 6.0;
  ffd::io::write_stack(one_stage(ffd::test::bent_bar(180.0, 8, box), "bend180"), file("strap_bend.json"));
  const std::string strap = std::string(FFD_TEST_DATA_DIR) + "/mesh/strap_bin.stl";
  const Run check = run_ffd("check strap_bend.json --solid '" + strap + "' --json");
  REQUIRE(check.code == 0);
  const json c = json::parse(check.out);
  CHECK(c["verdict"] == "valid");
  CHECK(contains(c["stages"][0]["rule"].get<std::string>(), "boundary_embedding"));
  CHECK(c["stages"][0]["solid_fit"]["fits"] == true);

  const Run warp = run_ffd("warp '" + strap + "' strap_bent.stl --stack strap_bend.json --json");
  REQUIRE(warp.code == 0);
  const json w = json::parse(warp.out);
  CHECK(w["closed"] == true);
  CHECK(w["manifold"] == true);
  CHECK(w["self_intersections"] == 0);
  CHECK(w["triangles_out"].get<long>() > w["triangles_in"].get<long>());  // the flat faces had to bend
  // The mesh's volume approaches the exact volume of the bent solid within the chordal tolerance's effect.
  const double exact = w["volume_exact"].get<double>(), mesh = w["volume_mesh"].get<double>();
  CHECK(std::abs(mesh - exact) <= 1e-2 * exact);
  // The bend turned the strap around: its far end now points back along -x, above the near end.
  const Run mass = run_ffd("mass strap_bent.stl --json");
  REQUIRE(mass.code == 0);
  const json m = json::parse(mass.out);
  CHECK(std::abs(m["volume"].get<double>() - mesh) <= 1e-9 * mesh);
  CHECK(m["centroid"][1].get<double>() > 14.0);  // the centroid of a half-ring of radius 82/pi lies off the strap
}

TEST_CASE("ffd check: a global affine scaling is valid, and a two-stage stack reports both stages", "[cli][check]") {
  const Frame frame = Frame::axis_aligned(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const BernsteinLattice grow = ffd::test::affine_lattice(frame, {2, 2, 2}, 1.5 * ffd::test::Mat3::Identity(), Vec3::Zero());
  DeformationStack stack = one_stage(grow, "grow");
  stack.push_back(std::make_unique<BernsteinStage>(BernsteinLattice(Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1)), {1, 1, 1}), "rest"));
  ffd::io::write_stack(stack, file("two.json"));
  const Run r = run_ffd("check two.json --json");
  CHECK(r.code == 0);
  const json j = json::parse(r.out);
  CHECK(j["verdict"] == "valid");
  REQUIRE(j["stages"].size() == 2);
  CHECK(j["stages"][0]["name"] == "grow");
  CHECK(j["stages"][1]["index"] == 1);
  // det J = 1.5^3 everywhere.
  CHECK(std::abs(j["stages"][0]["min_det_found"].get<double>() - 3.375) <= 1e-12);
}

TEST_CASE("ffd check: a malformed or missing stack exits 1 naming file, field and line", "[cli][check]") {
  json doc = json::parse(run_ffd("lattice init --box 0 0 0 1 1 1 --degree 3 3 3").out);
  doc["stages"][0]["control_points"].erase(10);
  spit(file("short.json"), doc.dump(2));
  const Run r = run_ffd("check short.json");
  CHECK(r.code == 1);
  CHECK(r.out.empty());
  CHECK(contains(r.err, "short.json:"));
  CHECK(contains(r.err, "stages[0].control_points has 63 entries, expected 64 for degree [3,3,3]"));

  // A SOLID that cannot be read is invalid input too, reported before any certificate work.
  ffd::io::write_stack(one_stage(BernsteinLattice(Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1)), {1, 1, 1})),
                       file("fine.json"));
  const Run no_solid = run_ffd("check fine.json --solid none.stl");
  CHECK(no_solid.code == 1);
  CHECK(no_solid.out.empty());
  CHECK(contains(no_solid.err, "none.stl"));

  const Run missing = run_ffd("check none.json");
  CHECK(missing.code == 1);
  CHECK(contains(missing.err, "none.json: cannot read"));
  CHECK(run_ffd("map none.json").code == 1);
  CHECK(run_ffd("inverse none.json").code == 1);
}

TEST_CASE("ffd map: prints the library's forward map with full precision, matching the reference FFD",
          "[cli][map]") {
  ffd::test::Rng rng(11);
  const Frame frame = ffd::test::random_frame(rng);
  const BernsteinLattice lattice = ffd::test::random_global_lattice(rng, frame, {3, 2, 3}, 0.2);
  const DeformationStack stack = one_stage(lattice);
  ffd::io::write_stack(stack, file("map.json"));

  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) pts.push_back(ffd::test::random_point_in_box(rng, frame));
  for (int i = 0; i < 500; ++i) pts.push_back(ffd::test::random_point_outside_box(rng, frame));
  write_points_file("map-points.txt", pts);

  const Run r = run_ffd("map map.json map-points.txt");
  REQUIRE(r.code == 0);
  const std::vector<Vec3> got = parse_points(r.out);
  REQUIRE(got.size() == pts.size());

  // The same points through the library's batch map (what the program must print, bit for bit).
  std::vector<double> xyz;
  for (const Vec3& p : pts) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  const DeformationStack loaded = ffd::io::read_stack(file("map.json"));
  loaded.map(xyz.data(), xyz.data(), pts.size());

  const ffd::test::ReferenceLattice reference(lattice);
  // The reference's triple sum and the kernel's evaluation differ by rounding: a few eps of the image size.
  const double kReferenceTolerance = 1e-13 * (reference.diameter() + frame.origin().norm());
  std::size_t not_bitwise = 0, off_reference = 0, outside_moved = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (int c = 0; c < 3; ++c) not_bitwise += bits(got[i][c]) != bits(xyz[3 * i + c]);
    off_reference += (got[i] - reference.map(pts[i])).norm() > kReferenceTolerance;
    if (i >= 2000) outside_moved += got[i] != pts[i];  // identity outside the box, exactly
  }
  CHECK(not_bitwise == 0);
  CHECK(off_reference == 0);
  CHECK(outside_moved == 0);

  // stdin, when POINTS is absent or "-", gives the same output.
  const std::string text = slurp(file("map-points.txt"));
  CHECK(run_ffd("map map.json", text).out == r.out);
  CHECK(run_ffd("map map.json -", text).out == r.out);
}

TEST_CASE("ffd inverse: round trip, and nan nan nan for points without preimage", "[cli][inverse]") {
  // A global lattice shrinking the box [-1,1]^3 by 1/2 about its centre: the image is [-1/2,1/2]^3, the
  // inverse there is y -> 2y, and points of the box outside the image have no preimage.
  const Frame frame = Frame::axis_aligned(Vec3(-1, -1, -1), Vec3(1, 1, 1));
  const BernsteinLattice shrink = ffd::test::affine_lattice(frame, {3, 3, 3}, 0.5 * ffd::test::Mat3::Identity(), Vec3::Zero());
  ffd::io::write_stack(one_stage(shrink), file("shrink.json"));

  ffd::test::Rng rng(17);
  std::vector<Vec3> pts;
  for (int i = 0; i < 1000; ++i) pts.push_back(0.5 * ffd::test::random_point_in_box(rng, frame));  // in the image
  pts.emplace_back(0.9, 0.0, 0.0);    // in the box, outside the image: no preimage
  pts.emplace_back(-0.2, 0.75, 0.1);  // likewise
  write_points_file("inv-points.txt", pts);

  const Run r = run_ffd("inverse shrink.json inv-points.txt");
  REQUIRE(r.code == 0);
  const std::vector<std::string> lines = [&] {
    std::vector<std::string> l;
    std::istringstream in(r.out);
    for (std::string s; std::getline(in, s);) l.push_back(s);
    return l;
  }();
  REQUIRE(lines.size() == pts.size());
  const std::vector<Vec3> got = parse_points(r.out);
  const double tolerance = kInverseTolerance * frame.diameter();
  std::size_t off = 0;
  for (std::size_t i = 0; i < 1000; ++i) off += (got[i] - 2.0 * pts[i]).norm() > tolerance;
  CHECK(off == 0);
  CHECK(lines[1000] == "nan nan nan");
  CHECK(lines[1001] == "nan nan nan");
  CHECK(contains(r.err, "2 of 1002 points have no preimage"));

  // map then inverse on a random deformed global lattice gives the points back.
  const Frame general = ffd::test::random_frame(rng);
  const BernsteinLattice bent = ffd::test::random_global_lattice(rng, general, {3, 3, 3}, 0.1);
  ffd::io::write_stack(one_stage(bent), file("bent.json"));
  std::vector<Vec3> inside;
  for (int i = 0; i < 1000; ++i) inside.push_back(ffd::test::random_point_in_box(rng, general));
  write_points_file("bent-points.txt", inside);
  const Run mapped = run_ffd("map bent.json bent-points.txt");
  REQUIRE(mapped.code == 0);
  const Run back = run_ffd("inverse bent.json", mapped.out);
  REQUIRE(back.code == 0);
  const std::vector<Vec3> recovered = parse_points(back.out);
  REQUIRE(recovered.size() == inside.size());
  // The residual tolerance is on |F(x) - y|; the error in x is at most that over the smallest singular value
  // of J, which stays above 1/2 for displacements of 0.1 cell: a factor 4 of slack.
  std::size_t lost = 0;
  for (std::size_t i = 0; i < inside.size(); ++i) lost += !((recovered[i] - inside[i]).norm() <= 4 * kInverseTolerance * general.diameter());
  CHECK(lost == 0);
}

TEST_CASE("ffd map/inverse: a malformed points file exits 1 naming file and line, printing nothing",
          "[cli][map]") {
  ffd::io::write_stack(one_stage(BernsteinLattice(Frame::axis_aligned(Vec3(0, 0, 0), Vec3(1, 1, 1)), {1, 1, 1})),
                       file("unit.json"));
  spit(file("bad-points.txt"), "0 0 0\n# fine\n\n0.5 0.5\n");
  for (const char* cmd : {"map", "inverse"}) {
    const Run r = run_ffd(std::string(cmd) + " unit.json bad-points.txt");
    CHECK(r.code == 1);
    CHECK(r.out.empty());
    CHECK(contains(r.err, "bad-points.txt:4: expected 3 coordinates (x y z), found 2"));
  }
  const Run s = run_ffd("map unit.json", "1 2 3\n1 2 x\n");
  CHECK(s.code == 1);
  CHECK(contains(s.err, "<stdin>:2: coordinate 3 ('x') is not a number"));
  CHECK(run_ffd("map unit.json missing-points.txt").code == 1);
}

namespace {

/// Relative volume accuracy of a warped level set at 25 voxels per radius: the voxel quadrature and the
/// resampling together stay well inside 0.5% (measured about 0.15%).
constexpr double kLevelSetVolumeTolerance = 5e-3;

}  // namespace

TEST_CASE("ffd warp: a level set under an affine stack has volume det A times the source's, and folds are refused",
          "[cli][warp]") {
  spit(file("sphere.json"), R"({"format": "ffd-implicit", "version": 1, "solid": {"type": "sphere", "radius": 1}})");
  REQUIRE(run_ffd("convert sphere.json sphere.vdb --voxel 0.04").code == 0);

  // Global affine stage x -> A x on a box enclosing the sphere; det A = 1.2 * 0.9 * 1.1.
  const Frame box = Frame::axis_aligned(Vec3::Constant(-1.5), Vec3::Constant(1.5));
  BernsteinLattice affine(box, {1, 1, 1});
  const Vec3 scale(1.2, 0.9, 1.1);
  for (int i = 0; i <= 1; ++i)
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= 1; ++k) affine.set_control_point(i, j, k, affine.rest_position(i, j, k).cwiseProduct(scale));
  ffd::io::write_stack(one_stage(affine), file("affine.json"));
  const Run w = run_ffd("warp sphere.vdb warped.vdb --stack affine.json --json");
  REQUIRE(w.code == 0);
  const json j = json::parse(w.out);
  const double expected = 4.0 / 3.0 * M_PI * scale.prod();
  CHECK(std::abs(j.at("volume_level_set").get<double>() - expected) <= kLevelSetVolumeTolerance * expected);
  CHECK(std::abs(j.at("volume_exact").get<double>() - expected) <= kLevelSetVolumeTolerance * expected);
  CHECK(j.at("inverse_failures").get<long>() == 0);
  CHECK(fs::exists(file("warped.vdb")));

  // A folding stage: exit 3 and nothing written.
  BernsteinLattice fold(box, {2, 2, 2});
  fold.set_control_point(1, 1, 1, fold.rest_position(2, 1, 1) + 3.0 * box.axes().col(0));
  ffd::io::write_stack(one_stage(fold), file("fold.json"));
  const Run f = run_ffd("warp sphere.vdb folded.vdb --stack fold.json");
  CHECK(f.code == 3);
  CHECK_FALSE(fs::exists(file("folded.vdb")));
}
