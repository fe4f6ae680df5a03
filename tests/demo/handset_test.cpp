// The handset demo: the stack is what the paper's figures need (valid, two C1 local lattices, a global bend that
// contains the bar), its mass properties agree across representations, pictures render and round-trip through
// PNG, and `ffd demo` / `ffd convert` run end to end with the exit codes of docs/cli.md.
#include "ffd/solids/core/validity.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/demo/png.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/io/implicit/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/demo/handset.hpp"
#include "ffd/demo/render.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <catch2/catch.hpp>
#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/wait.h>

using ffd::kernel::DeformationStack;
using ffd::kernel::Vec3;
using namespace ffd::solids;
using namespace ffd::demo;

namespace {

std::string tmp_dir(const std::string& sub) {
  const std::string dir = std::string(FFD_BINARY_DIR) + "/test-volume-tmp/" + sub;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Runs the ffd program with arguments; returns its exit code (stdout and stderr go to `log`).
int run_ffd(const std::string& args, const std::string& log) {
  const std::string cmd = std::string(FFD_BINARY_DIR) + "/bin/ffd " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("demo: the handset stack is certified valid, its local lattices are C1 and the bend contains the bar",
          "[solids][demo]") {
  const Handset h = telephone_handset();
  REQUIRE(h.stack.size() == 3);
  const ffd::kernel::StackReport rep = h.stack.certify();
  CHECK(rep.verdict == ffd::kernel::Verdict::Valid);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& L = stage_lattice(h.stack, i);
    INFO("stage " << h.stack.stage(i).name());
    CHECK_FALSE(h.stack.stage(i).is_global());
    CHECK(L.rest_layers().min_continuity() == 1);  // two rest layers on every face: C1 with the untouched bar
    CHECK(rep.stages[i].min_det_lower_bound > 0.0);
  }
  CHECK(h.stack.stage(2).is_global());
  const ImplicitSolid bar(h.bar);
  for (const StageFit& f : check_solid_fits(bar, h.stack)) CHECK(f.fits);
  // The local FFDs really move the bar (the cups): the face side drops by more than a centimetre at both ends.
  const Vec3 mouth_bottom(-80, 0, -9), ear_bottom(80, 0, -9);
  CHECK(h.stack.stage(0).map(mouth_bottom).z() < -19.0);
  CHECK(h.stack.stage(1).map(ear_bottom).z() < -15.0);
  // ... and leave the middle alone.
  CHECK((h.stack.stage(0).map(Vec3(0, 0, -9)) - Vec3(0, 0, -9)).norm() == 0.0);
}

TEST_CASE("demo: handset mass properties agree across implicit, level set and warped level set", "[solids][demo]") {
  const Handset h = telephone_handset();
  const ImplicitSolid bar(h.bar);
  MassOptions mo;
  const MassProperties mi = bar.mass_properties(h.stack, mo);
  CHECK(mi.error_estimate < 1e-5);
  // The design is symmetric in y: the centroid and the xy, yz products of inertia vanish.
  constexpr double kSymmetry = 1e-6;  // relative to the handset's size and inertia
  CHECK(std::abs(mi.centroid.y()) < kSymmetry * 180.0);
  CHECK(std::abs(mi.inertia(0, 1)) < kSymmetry * mi.inertia.norm());
  CHECK(std::abs(mi.inertia(1, 2)) < kSymmetry * mi.inertia.norm());

  LevelSetOptions lo;
  lo.voxel_size = 0.8;
  const auto ls = implicit_to_level_set(bar.function(), lo);
  const MassProperties mv = ls->mass_properties(h.stack, mo);
  const VdbWarpResult w = warp_level_set(*ls, h.stack);
  CHECK(w.inverse_failures == 0);
  const MassProperties mw = w.solid->mass_properties(DeformationStack(), mo);
  CHECK(std::abs(mv.volume - mi.volume) <= (mv.error_estimate + mi.error_estimate) * mi.volume);
  CHECK(std::abs(mw.volume - mi.volume) <= (mw.error_estimate + mi.error_estimate) * mi.volume);
  CHECK((mv.centroid - mi.centroid).norm() < lo.voxel_size);
}

TEST_CASE("render: a level set renders with its overlay, and PNG round trips exactly", "[solids][demo][render]") {
  LevelSetOptions lo;
  lo.voxel_size = 0.05;
  const auto ls = implicit_to_level_set(ImplicitFunction(ImplicitShape::sphere(1.0)), lo);
  RenderOptions ro;
  ro.width = 160;
  ro.height = 90;
  Box3 box;
  box.extend(Vec3(-1.5, -1.5, -1.5));
  box.extend(Vec3(1.5, 1.5, 1.5));
  ro.camera = frame_camera(box, Vec3(0, -1, 0.2), Vec3(0, 0, 1), 30.0, 160.0 / 90.0);
  LineOverlay marker;
  marker.colour = Vec3(1, 0, 0);
  marker.points.push_back(Vec3(0, -1.0, 0.2).normalized());  // on the sphere, on the view axis: visible, full red
  marker.point_radius_px = 3.0;
  const RgbImage img = render_level_set(*ls, ro, {marker});
  REQUIRE(img.width == 160);
  REQUIRE(img.height == 90);
  REQUIRE(img.rgb.size() == 3u * 160 * 90);
  const auto px = [&](int x, int y) { return &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)]; };
  // The corner is background (light grey), the centre is the red marker on the sphere.
  CHECK(px(0, 0)[0] > 200);
  CHECK(std::abs(int(px(0, 0)[0]) - int(px(0, 0)[2])) < 20);
  const std::uint8_t* c = px(80, 45);
  CHECK(int(c[0]) > 200);
  CHECK(int(c[1]) < 80);
  // Somewhere left of the centre the sphere is shaded: darker than the background, not red.
  const std::uint8_t* s = px(80 - 18, 45);
  CHECK(int(s[0]) < int(px(0, 0)[0]));
  CHECK(std::abs(int(s[0]) - int(s[1])) < 40);

  const std::string path = tmp_dir("png") + "/sphere.png";
  ffd::demo::write_png(path, img);
  const RgbImage back = ffd::demo::read_png(path);
  CHECK(back.width == img.width);
  CHECK(back.height == img.height);
  CHECK(back.rgb == img.rgb);
  RgbImage bad = img;
  bad.rgb.pop_back();
  CHECK_THROWS_AS(ffd::demo::write_png(path, bad), ffd::kernel::InvalidArgument);
}

TEST_CASE("demo: ffd demo writes every file, certified valid, with a closed mesh and level set", "[solids][demo][cli]") {
  const std::string dir = tmp_dir("demo");
  const std::string log = dir + "/log.txt";
  REQUIRE(run_ffd("demo --out " + dir + " --voxel 1 --width 320 --height 180", log) == 0);
  const std::string out = slurp(log);
  INFO(out);
  for (const char* f : {"bar.json", "handset.json", "certificate.json", "handset.vdb", "handset.stl", "mass.json",
                        "1_bar_with_lattices.png", "2_local_ffds.png", "3_handset.png"}) {
    CHECK(std::filesystem::exists(dir + "/" + f));
    CHECK_THAT(out, Catch::Contains(f));
  }
  const auto cert = nlohmann::json::parse(slurp(dir + "/certificate.json"));
  CHECK(cert["verdict"] == "valid");
  CHECK(cert["stages"].size() == 3);
  const auto mass = nlohmann::json::parse(slurp(dir + "/mass.json"));
  const double v = mass["volume"].get<double>();
  for (const char* k : {"centroid", "inertia", "principal_moments", "principal_axes", "error_estimate", "method"})
    CHECK(mass.contains(k));
  const double vls = mass["cross_checks"]["warped_level_set"]["volume"].get<double>();
  const double els = mass["cross_checks"]["warped_level_set"]["error_estimate"].get<double>();
  CHECK(std::abs(vls - v) <= (els + mass["error_estimate"].get<double>()) * v);

  const ffd::io::MeshReadResult mesh = ffd::io::read_mesh(dir + "/handset.stl");
  const MeshCheck mc = check_mesh(mesh.mesh);
  CHECK(mc.ok());
  constexpr double kMeshVolume = 1e-2;  // the polyhedron of a 1 mm band is inscribed: measured 0.6% low
  CHECK(std::abs(mc.volume - v) < kMeshVolume * v);
  const auto ls = ffd::io::read_vdb(dir + "/handset.vdb");
  CHECK(ls->voxel_size() == Approx(1.0));
  CHECK(ffd::demo::read_png(dir + "/3_handset.png").width == 320);
}

TEST_CASE("convert: implicit -> level set -> mesh -> level set, with the exit codes of docs/cli.md", "[solids][demo][cli]") {
  const std::string dir = tmp_dir("convert");
  const std::string log = dir + "/log.txt";
  {
    std::ofstream f(dir + "/ball.json");
    f << R"({"format": "ffd-implicit", "version": 1, "solid": {"type": "sphere", "radius": 10}})";
  }
  REQUIRE(run_ffd("convert " + dir + "/ball.json " + dir + "/ball.vdb --voxel 0.25", log) == 0);
  const auto ls = ffd::io::read_vdb(dir + "/ball.vdb");
  CHECK(ls->voxel_size() == Approx(0.25));
  REQUIRE(run_ffd("convert " + dir + "/ball.vdb " + dir + "/ball.stl", log) == 0);
  const ffd::io::MeshReadResult m = ffd::io::read_mesh(dir + "/ball.stl");
  const double exact = 4.0 / 3.0 * 3.14159265358979323846 * 1000.0;
  CHECK(check_mesh(m.mesh).ok());
  CHECK(std::abs(check_mesh(m.mesh).volume - exact) < 0.01 * exact);
  REQUIRE(run_ffd("convert " + dir + "/ball.stl " + dir + "/back.vdb --voxel 0.5", log) == 0);
  CHECK(ffd::io::read_vdb(dir + "/back.vdb")->voxel_size() == Approx(0.5));

  // A voxel too small for the budget is refused as invalid input (the budget is --max-voxels), and nothing is written.
  CHECK(run_ffd("convert " + dir + "/ball.json " + dir + "/tiny.vdb --voxel 0.0001", log) == 1);
  CHECK_THAT(slurp(log), Catch::Contains("--voxel"));
  CHECK_FALSE(std::filesystem::exists(dir + "/tiny.vdb"));
  CHECK(run_ffd("convert " + dir + "/ball.json " + dir + "/ball.txt", log) == 2);
  CHECK(run_ffd("convert " + dir + "/ball.stl " + dir + "/ball2.stl", log) == 2);
  // Malformed input: exit 1 with the file named.
  {
    std::ofstream f(dir + "/bad.json");
    f << R"({"format": "ffd-implicit", "version": 1, "solid": {"type": "cone", "radius": 10}})";
  }
  CHECK(run_ffd("convert " + dir + "/bad.json " + dir + "/bad.vdb", log) == 1);
  CHECK_THAT(slurp(log), Catch::Contains("bad.json") && Catch::Contains("cone"));
}

TEST_CASE("ffd --grid: every command that reads a .vdb solid takes the grid it names", "[solids][demo][cli]") {
  const std::string dir = tmp_dir("grid");
  const std::string log = dir + "/log.txt";
  const std::string two = dir + "/two.vdb";
  {
    // Two level sets in one file: "small" (radius 5) first, then "big" (radius 10), both centred at the origin.
    openvdb::initialize();
    auto small = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(5.0f, openvdb::Vec3f(0), 0.25f);
    small->setName("small");
    auto big = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(10.0f, openvdb::Vec3f(0), 0.25f);
    big->setName("big");
    openvdb::io::File file(two);
    file.write({small, big});
    file.close();
  }
  const double pi = 3.14159265358979323846;
  const auto volume_of = [&](const std::string& args) {
    REQUIRE(run_ffd("mass " + args + " --json", log) == 0);
    return nlohmann::json::parse(slurp(log)).at("volume").get<double>();
  };
  CHECK(volume_of(two) == Approx(4.0 / 3.0 * pi * 125).epsilon(0.01));  // the first level set by default
  CHECK(volume_of(two + " --grid big") == Approx(4.0 / 3.0 * pi * 1000).epsilon(0.01));

  {
    std::ofstream f(dir + "/points.txt");
    f << "7 0 0\n";
  }
  REQUIRE(run_ffd("classify " + two + " " + dir + "/points.txt", log) == 0);
  CHECK(slurp(log) == "outside\n");
  REQUIRE(run_ffd("classify " + two + " " + dir + "/points.txt --grid big", log) == 0);
  CHECK(slurp(log) == "inside\n");

  REQUIRE(run_ffd("lattice fit " + two + " --grid big --degree 1 1 1 -o " + dir + "/fit.json", log) == 0);
  CHECK(run_ffd("check " + dir + "/fit.json --solid " + two + " --grid big", log) == 0);
  REQUIRE(run_ffd("warp " + two + " " + dir + "/warped.vdb --grid big --stack " + dir + "/fit.json", log) == 0);
  const auto warped = ffd::io::read_vdb(dir + "/warped.vdb");
  CHECK(warped->grid_name() == "big");
  CHECK(warped->mass_properties(DeformationStack(), MassOptions()).volume == Approx(4.0 / 3.0 * pi * 1000).epsilon(0.01));
  REQUIRE(run_ffd("convert " + two + " " + dir + "/big.stl --grid big", log) == 0);

  // A grid that is not there is invalid input naming it; --grid on a solid that is not a level set is a usage error.
  CHECK(run_ffd("mass " + two + " --grid nope", log) == 1);
  CHECK_THAT(slurp(log), Catch::Contains("two.vdb") && Catch::Contains("nope"));
  CHECK(run_ffd("mass " + dir + "/big.stl --grid big", log) == 2);
  CHECK_THAT(slurp(log), Catch::Contains("--grid"));
  CHECK(run_ffd("check " + dir + "/fit.json --grid big", log) == 2);
}

TEST_CASE("demo: ffd render draws a solid, deformed and with its lattices, refuses what it cannot draw",
          "[solids][demo][cli]") {
  const std::string dir = tmp_dir("render");
  const std::string log = dir + "/log.txt";
  const Handset h = telephone_handset();
  ffd::io::write_implicit(h.bar, dir + "/bar.json");
  ffd::io::write_stack(h.stack, dir + "/handset.json");
  // The bar alone, then through the handset stack with its three lattices drawn.
  REQUIRE(run_ffd("render " + dir + "/bar.json -o " + dir + "/bar.png --size 160 90 --voxel 2", log) == 0);
  const RgbImage bar = ffd::demo::read_png(dir + "/bar.png");
  CHECK(bar.width == 160);
  CHECK(bar.height == 90);
  REQUIRE(run_ffd("render " + dir + "/bar.json --stack " + dir + "/handset.json --lattices -o " + dir +
                      "/handset.png --size 160 90 --voxel 2",
                  log) == 0);
  INFO(slurp(log));
  CHECK_THAT(slurp(log), Catch::Contains("3 lattices drawn"));
  const RgbImage bent = ffd::demo::read_png(dir + "/handset.png");
  CHECK(bent.width == 160);
  // The picture shows something: the bent solid and the nets differ from the bar's picture.
  CHECK(bent.rgb != bar.rgb);
  // A folding stack: exit 3, no picture.
  // (the mouthpiece's degree-6 lattice at rest, one inner control point pushed far past its neighbours along s).
  const ffd::kernel::BernsteinLattice& mouth = ffd::demo::stage_lattice(h.stack, 0);
  ffd::kernel::BernsteinLattice fold(mouth.frame(), mouth.degree());
  fold.set_control_point(2, 3, 3, mouth.frame().to_world(Vec3(30.0, 0.5, 0.5)));
  DeformationStack folded;
  folded.push_back(std::make_unique<ffd::kernel::BernsteinStage>(fold));
  ffd::io::write_stack(folded, dir + "/fold.json");
  CHECK(run_ffd("render " + dir + "/bar.json --stack " + dir + "/fold.json -o " + dir + "/fold.png --voxel 2", log) ==
        3);
  CHECK_FALSE(std::filesystem::exists(dir + "/fold.png"));
  // Usage errors: a bad size; a missing file is invalid input.
  CHECK(run_ffd("render " + dir + "/bar.json -o " + dir + "/x.png --size 5 5", log) == 2);
  CHECK(run_ffd("render " + dir + "/missing.stl -o " + dir + "/x.png", log) == 1);
  CHECK_FALSE(std::filesystem::exists(dir + "/x.png"));
}
