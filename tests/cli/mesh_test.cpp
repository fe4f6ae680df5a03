// The mesh commands of the `ffd` program end to end (docs/cli.md): `lattice fit`, `mass`, `classify`, `warp` with
// their outputs, JSON fields and exit codes, and the real-client proof: OpenSCAD imports our warped STL (a lattice
// edit, and a 90-degree bend), subtracts a cube and renders it without CGAL errors (skipped, with a message, when
// `openscad` is not installed).
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/stack/file.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/solids/mesh/repair.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using ffd::kernel::Vec3;

namespace {

const std::string kFfd = std::string(FFD_BINARY_DIR) + "/bin/ffd";
const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";

struct Run {
  int code = -1;
  std::string out, err;
};

// One directory per process: CTest runs the test cases of this file as parallel processes.
std::string dir() {
  const fs::path d = fs::path(FFD_BINARY_DIR) / "test-tmp" / "mesh_cli" / std::to_string(::getpid());
  fs::create_directories(d);
  return d.string();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Run run(const std::string& args, const std::string& program = kFfd) {
  const std::string o = dir() + "/stdout.txt", e = dir() + "/stderr.txt";
  const std::string cmd = program + " " + args + " > '" + o + "' 2> '" + e + "' < /dev/null";
  const int status = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

// A fitted lattice around the FreeCAD part with its interior control points moved: a valid, visible bend.
std::string bent_stack() {
  const std::string fit = dir() + "/fit.json", bent = dir() + "/bent.json";
  const Run r = run("lattice fit " + q(kData + "freecad_part_bin.stl") + " --degree 3 3 2 -o " + q(fit));
  REQUIRE(r.code == 0);
  ffd::kernel::DeformationStack s = ffd::io::read_stack(fit);
  auto& st = dynamic_cast<ffd::kernel::BernsteinStage&>(s.stage(0));
  ffd::kernel::BernsteinLattice lat = st.lattice();
  for (int i = 1; i < 3; ++i)
    for (int j = 1; j < 3; ++j) lat.set_control_point(i, j, 1, lat.control_point(i, j, 1) + Vec3(0, 0, i == 1 ? 3.0 : -2.0));
  st.set_lattice(lat);
  ffd::io::write_stack(s, bent);
  return bent;
}

// A lattice folded on purpose (interior layer pushed far along S) around the same part.
std::string folded_stack() {
  const std::string fit = dir() + "/fit_fold.json", folded = dir() + "/folded.json";
  REQUIRE(run("lattice fit " + q(kData + "freecad_part_bin.stl") + " --degree 3 3 3 -o " + q(fit)).code == 0);
  ffd::kernel::DeformationStack s = ffd::io::read_stack(fit);
  auto& st = dynamic_cast<ffd::kernel::BernsteinStage&>(s.stage(0));
  ffd::kernel::BernsteinLattice lat = st.lattice();
  const Vec3 S = lat.frame().axes().col(0);
  for (int j = 1; j < 3; ++j)
    for (int k = 1; k < 3; ++k) lat.set_control_point(1, j, k, lat.control_point(1, j, k) + 4.0 * S);
  st.set_lattice(lat);
  ffd::io::write_stack(s, folded);
  return folded;
}

}  // namespace

TEST_CASE("mesh_cli: lattice fit writes an undeformed stack whose box strictly encloses the solid", "[cli][mesh_cli]") {
  const std::string out = dir() + "/fit_test.json";
  const Run r = run("lattice fit " + q(kData + "bracket_bin.stl") + " --degree 2 3 4 --margin 0.05 -o " + q(out));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const ffd::kernel::DeformationStack s = ffd::io::read_stack(out);
  REQUIRE(s.size() == 1);
  const auto piece = s.stage(0).polynomial_piece();
  REQUIRE(piece);
  CHECK(piece->degree == ffd::kernel::Degree{2, 3, 4});
  const auto mesh = ffd::io::read_mesh(kData + "bracket_bin.stl").mesh;
  for (const Vec3& v : mesh.vertices) {
    const Vec3 stu = piece->box.to_local(v);
    CHECK((stu.array() > 0.0).all());
    CHECK((stu.array() < 1.0).all());
    CHECK((s.map(v) - v).norm() <= 1e-12 * v.norm() + 1e-12);  // undeformed
  }
  // To stdout when no -o; a bad margin is a usage error.
  const Run so = run("lattice fit " + q(kData + "bracket_bin.stl") + " --degree 1 1 1");
  CHECK(so.code == 0);
  CHECK(so.out.find("\"ffd-stack\"") != std::string::npos);
  CHECK(run("lattice fit " + q(kData + "bracket_bin.stl") + " --degree 1 1 1 --margin -1").code == 2);
}

TEST_CASE("mesh_cli: mass --json has the fields of docs/cli.md and matches the library", "[cli][mesh_cli]") {
  const Run r = run("mass " + q(kData + "shells.off") + " --density 2 --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"volume", "mass", "centroid", "inertia", "principal_moments", "principal_axes", "error_estimate", "method"})
    CHECK(j.contains(k));
  CHECK(std::abs(j["volume"].get<double>() - 7210.0) <= 1e-9);
  CHECK(std::abs(j["mass"].get<double>() - 14420.0) <= 1e-9);
  CHECK(j["inertia"].size() == 3);
  CHECK(j["inertia"][0].size() == 3);
  CHECK(j["principal_axes"].size() == 3);
  CHECK(j["method"] == "divergence_theorem_exact_gauss");
  CHECK(j["error_estimate"].get<double>() < 1e-12);
  CHECK(j["shells"] == 3);  // shells.off: two boxes, one with a cavity
  // Deformed: the bent stack changes the volume; text output works too.
  const std::string bent = bent_stack();
  const Run d = run("mass " + q(kData + "freecad_part_bin.stl") + " --stack " + q(bent) + " --json");
  REQUIRE(d.code == 0);
  CHECK(nlohmann::json::parse(d.out)["volume"].get<double>() > 0.0);
  const Run t = run("mass " + q(kData + "freecad_part_bin.stl"));
  CHECK(t.code == 0);
  CHECK(t.out.find("volume") != std::string::npos);
  CHECK(t.out.find("(mesh, 1 shell, density 1)") != std::string::npos);
}

TEST_CASE("mesh_cli: exit codes of mass, classify and warp", "[cli][mesh_cli]") {
  const std::string folded = folded_stack();
  SECTION("invalid input is 1, naming the file") {
    const Run r = run("mass " + q(kData + "open_box.stl"));
    CHECK(r.code == 1);
    CHECK(r.err.find("open_box.stl") != std::string::npos);
    CHECK(r.err.find("boundary edge") != std::string::npos);
    CHECK(run("mass " + q(dir() + "/missing.stl")).code == 1);
  }
  SECTION("usage is 2") {
    CHECK(run("mass " + q(kData + "shells.off") + " --density -3").code == 2);
    CHECK(run("mass").code == 2);
    CHECK(run("warp " + q(kData + "shells.off") + " " + q(dir() + "/x.txt") + " --stack " + q(folded)).code == 2);
  }
  SECTION("an invalid result is 3 and nothing is written") {
    const std::string out = dir() + "/never.stl";
    fs::remove(out);
    const Run w = run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(out) + " --stack " + q(folded));
    INFO(w.err);
    CHECK(w.code == 3);
    CHECK(w.err.find("not certified valid") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK(run("mass " + q(kData + "freecad_part_bin.stl") + " --stack " + q(folded)).code == 3);
  }
  SECTION("level sets go to the level-set warp") {
    const Run v = run("warp in.vdb out.vdb --stack " + q(folded));
    CHECK(v.code == 1);
  }
}

TEST_CASE("mesh_cli: classify prints one word per point, through the stack too", "[cli][mesh_cli]") {
  const std::string pts = dir() + "/points.txt";
  std::ofstream(pts) << "# x y z\n1 1 1\n15 10 5\n-5 0 0\n29,19,9\n";
  const Run r = run("classify " + q(kData + "freecad_part_bin.stl") + " " + q(pts));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out == "inside\noutside\noutside\ninside\n");
  // On the surface within the band.
  std::ofstream(pts) << "0 10 5\n";
  CHECK(run("classify " + q(kData + "freecad_part_bin.stl") + " " + q(pts) + " --tolerance 1e-6").out == "boundary\n");
  // Through an undeformed fitted stack the answers are the same.
  std::ofstream(pts) << "1 1 1\n15 10 5\n";
  const std::string fit = dir() + "/fit_c.json";
  REQUIRE(run("lattice fit " + q(kData + "freecad_part_bin.stl") + " --degree 2 2 2 -o " + q(fit)).code == 0);
  CHECK(run("classify " + q(kData + "freecad_part_bin.stl") + " " + q(pts) + " --stack " + q(fit)).out == "inside\noutside\n");
  // A malformed points file is invalid input.
  std::ofstream(pts) << "1 2\n";
  CHECK(run("classify " + q(kData + "freecad_part_bin.stl") + " " + q(pts)).code == 1);
}

TEST_CASE("mesh_cli: warp writes a valid mesh and reports per docs/cli.md", "[cli][mesh_cli]") {
  const std::string bent = bent_stack();
  for (const char* ext : {".stl", ".off"}) {
    const std::string out = dir() + "/warped" + ext;
    const Run r = run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(out) + " --stack " + q(bent) + " --json");
    INFO(r.err);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    for (const char* k : {"triangles_in", "triangles_out", "closed", "manifold", "self_intersections", "volume_exact",
                          "volume_mesh", "max_chordal_error"})
      CHECK(j.contains(k));
    CHECK(j["closed"] == true);
    CHECK(j["manifold"] == true);
    CHECK(j["self_intersections"] == 0);
    CHECK(j["triangles_out"].get<int>() > j["triangles_in"].get<int>());
    const auto back = ffd::io::read_mesh(out);
    CHECK(back.mesh.triangles.size() == j["triangles_out"].get<std::size_t>());
    const double v = ffd::solids::signed_volume(back.mesh);
    CHECK(std::abs(v - j["volume_mesh"].get<double>()) <= 1e-5 * v);
  }
  // A refinement that would need more triangles than --max-triangles: invalid input naming the flag, no file.
  const std::string capped = dir() + "/capped.stl";
  fs::remove(capped);
  const Run c = run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(capped) + " --stack " + q(bent) +
                    " --max-triangles 400");
  CHECK(c.code == 1);
  CHECK(c.err.find("--max-triangles") != std::string::npos);
  CHECK_FALSE(fs::exists(capped));
}

TEST_CASE("mesh_cli: level set -> mesh where the part's faces lie on voxel planes, and with --adaptivity",
          "[cli][mesh_cli][convert]") {
  // The bracket (40 x 20 x 4, faces at multiples of 0.25) at voxel 0.25: OpenVDB's points of adjacent cells
  // coincide on the faces, and the extraction was refused as "120 intersecting triangle pairs; the first:
  // triangles 46109 and 46109". The repair of the extracted polygons makes it a valid solid.
  const std::string vdb = dir() + "/bracket025.vdb", stl = dir() + "/bracket025.stl";
  REQUIRE(run("convert " + q(kData + "bracket.off") + " " + q(vdb) + " --voxel 0.25").code == 0);
  const Run r = run("convert " + q(vdb) + " " + q(stl));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto back = ffd::io::read_mesh(stl);
  const auto check = ffd::solids::check_mesh(back.mesh);
  INFO(check.first_problem);
  CHECK(check.ok());
  CHECK(r.out.find(std::to_string(back.mesh.triangles.size()) + " triangles") != std::string::npos);
  CHECK(r.out.find("change ") != std::string::npos);
  // Adaptivity: far fewer triangles for the flat faces, still a valid solid, the volume change reported.
  const std::string coarse = dir() + "/bracket025_a.stl";
  const Run a = run("convert " + q(vdb) + " " + q(coarse) + " --adaptivity 0.5");
  INFO(a.err);
  REQUIRE(a.code == 0);
  const auto small = ffd::io::read_mesh(coarse);
  CHECK(small.mesh.triangles.size() * 5 < back.mesh.triangles.size());
  CHECK(ffd::solids::check_mesh(small.mesh).ok());
  CHECK(run("convert " + q(vdb) + " " + q(coarse) + " --adaptivity 1.5").code == 2);
}

TEST_CASE("mesh_cli: warp takes a level set or a .3mf to a mesh, and --max-seconds refuses naming itself",
          "[cli][mesh_cli]") {
  const std::string bent = bent_stack();
  SECTION("level set in, mesh out") {
    const std::string vdb = dir() + "/part.vdb", out = dir() + "/part_from_vdb.stl";
    REQUIRE(run("convert " + q(kData + "freecad_part_bin.stl") + " " + q(vdb) + " --voxel 0.5").code == 0);
    const Run w = run("warp " + q(vdb) + " " + q(out) + " --stack " + q(bent) + " --json");
    INFO(w.err);
    REQUIRE(w.code == 0);
    const auto j = nlohmann::json::parse(w.out);
    CHECK(j["closed"] == true);
    CHECK(j["self_intersections"] == 0);
    CHECK(ffd::solids::check_mesh(ffd::io::read_mesh(out).mesh).ok());
    CHECK(run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(out) + " --stack " + q(bent) + " --adaptivity 0.2")
              .code == 2);
  }
  SECTION(".3mf in") {
    if (!ffd::io::can_read_3mf()) return;
    const std::string out = dir() + "/bracket_from_3mf.off";
    const std::string fit = dir() + "/fit_3mf.json";
    REQUIRE(run("lattice fit " + q(kData + "bracket.3mf") + " --degree 2 2 2 -o " + q(fit)).code == 0);
    const Run w = run("warp " + q(kData + "bracket.3mf") + " " + q(out) + " --stack " + q(fit));
    INFO(w.err);
    CHECK(w.code == 0);
    CHECK(ffd::io::read_mesh(out).mesh.triangles.size() > 0);
  }
  SECTION("time budget") {
    const std::string out = dir() + "/timed.stl";
    fs::remove(out);
    const Run t = run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(out) + " --stack " + q(bent) +
                      " --max-seconds 1e-6");
    CHECK(t.code == 1);
    CHECK(t.err.find("--max-seconds") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK(run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(out) + " --stack " + q(bent) + " --max-seconds 0")
              .code == 2);
  }
}

TEST_CASE("mesh_cli: a mesh is read by its content, the disagreeing extension a warning on stderr, AMF too",
          "[cli][mesh_cli]") {
  // The OFF export of the bracket named .stl: every command that reads a mesh reads it as OFF and says so.
  const std::string misnamed = dir() + "/bracket_off.stl";
  fs::copy_file(kData + "bracket.off", misnamed, fs::copy_options::overwrite_existing);
  const Run ref = run("mass " + q(kData + "bracket.off") + " --json");
  REQUIRE(ref.code == 0);
  CHECK(ref.err.empty());
  const double volume = nlohmann::json::parse(ref.out)["volume"].get<double>();
  const std::string warning = "ffd: warning: " + misnamed + ": the content is OFF, not the STL its extension .stl names";
  const Run m = run("mass " + q(misnamed) + " --json");
  INFO(m.err);
  REQUIRE(m.code == 0);
  CHECK(m.err.find(warning) != std::string::npos);
  CHECK(nlohmann::json::parse(m.out)["volume"].get<double>() == volume);
  const std::string fit = dir() + "/fit_misnamed.json", warped = dir() + "/warped_misnamed.off";
  const Run f = run("lattice fit " + q(misnamed) + " --degree 1 1 1 -o " + q(fit));
  CHECK(f.code == 0);
  CHECK(f.err.find(warning) != std::string::npos);
  const Run w = run("warp " + q(misnamed) + " " + q(warped) + " --stack " + q(fit));
  CHECK(w.code == 0);
  CHECK(w.err.find(warning) != std::string::npos);
  const Run c = run("convert " + q(misnamed) + " " + q(dir() + "/misnamed.vdb"));
  CHECK(c.code == 0);
  CHECK(c.err.find(warning) != std::string::npos);
  // AMF through mass and warp (read only: not an OUT).
  const Run a = run("mass " + q(kData + "two_boxes.amf") + " --json");
  INFO(a.err);
  REQUIRE(a.code == 0);
  CHECK(a.err.empty());
  CHECK(std::abs(nlohmann::json::parse(a.out)["volume"].get<double>() - 25.0) <= 1e-9);
  const std::string fit_amf = dir() + "/fit_amf.json";
  REQUIRE(run("lattice fit " + q(kData + "two_boxes.amf") + " --degree 1 1 1 -o " + q(fit_amf)).code == 0);
  CHECK(run("warp " + q(kData + "two_boxes.amf") + " " + q(dir() + "/boxes.stl") + " --stack " + q(fit_amf)).code == 0);
  const Run out_amf = run("warp " + q(kData + "two_boxes.amf") + " " + q(dir() + "/boxes.amf") + " --stack " + q(fit_amf));
  CHECK(out_amf.code == 2);
  CHECK(out_amf.err.find(".stl .off .obj .ply") != std::string::npos);
}

TEST_CASE("mesh_cli: OpenSCAD renders our warped STL minus a cube without CGAL errors", "[cli][mesh_cli][openscad]") {
  if (std::system("command -v openscad > /dev/null 2>&1") != 0) {
    WARN("openscad is not on PATH: skipping the real-client test (install it with apt-get install openscad)");
    return;
  }
  const std::string bent = bent_stack();
  const std::string warped = dir() + "/for_openscad.stl";
  REQUIRE(run("warp " + q(kData + "freecad_part_bin.stl") + " " + q(warped) + " --stack " + q(bent)).code == 0);
  const std::string scad = dir() + "/subtract.scad", result = dir() + "/subtract_result.stl";
  std::ofstream(scad) << "difference() {\n  import(\"" << warped << "\");\n  translate([20, 5, -5]) cube([20, 20, 20]);\n}\n";
  fs::remove(result);
  const Run r = run("-o " + q(result) + " " + q(scad), "openscad");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(fs::exists(result));
  CHECK(fs::file_size(result) > 1000);
  CHECK(r.err.find("ERROR") == std::string::npos);
  CHECK(r.err.find("CGAL error") == std::string::npos);
  CHECK(r.err.find("valid 2-manifold") == std::string::npos);
  // The difference is a valid solid again, smaller than the warped part.
  const auto diff = ffd::io::read_mesh(result);
  const double v = ffd::solids::signed_volume(diff.mesh);
  CHECK(v > 0.0);
  CHECK(v < ffd::solids::signed_volume(ffd::io::read_mesh(warped).mesh));
}

TEST_CASE("mesh_cli: an OpenSCAD export bent 90 degrees survives OpenSCAD's difference()", "[cli][mesh_cli][openscad]") {
  if (std::system("command -v openscad > /dev/null 2>&1") != 0) {
    WARN("openscad is not on PATH: skipping the real-client test (install it with apt-get install openscad)");
    return;
  }
  // The bracket (about [0, 40] x [0, 20] x [0, 16]) bent down by 90 degrees between x = 12 and x = 28: its far side
  // from the centre of curvature, so det J = 1 - κd >= 1.
  const std::string stack = dir() + "/bend90.json", warped = dir() + "/bent90.stl";
  std::ofstream(stack) << R"({ "format": "ffd-stack", "version": 1, "stages": [
    { "type": "bend", "origin": [0, 10, 0], "axis": [1, 0, 0], "toward": [0, 0, -1],
      "range": [12, 28], "profile": "smooth", "angle_degrees": 90 } ] })";
  const Run w = run("warp " + q(kData + "bracket_bin.stl") + " " + q(warped) + " --stack " + q(stack) + " --json");
  REQUIRE(w.code == 0);
  const auto report = nlohmann::json::parse(w.out);
  // The tail turned: the bent part reaches well below the original's bottom face z = 0.
  const auto bent = ffd::io::read_mesh(warped);
  double zmin = 0.0;
  for (const Vec3& v : bent.mesh.vertices) zmin = std::min(zmin, v.z());
  CHECK(zmin < -10.0);
  const std::string scad = dir() + "/bent_subtract.scad", result = dir() + "/bent_subtract.stl";
  std::ofstream(scad) << "difference() {\n  import(\"" << warped << "\");\n  translate([30, -5, -30]) cube([20, 30, 20]);\n}\n";
  fs::remove(result);
  const Run r = run("-o " + q(result) + " " + q(scad), "openscad");
  INFO(r.err);
  CHECK(r.code == 0);
  REQUIRE(fs::exists(result));
  CHECK(r.err.find("ERROR") == std::string::npos);
  CHECK(r.err.find("CGAL error") == std::string::npos);
  CHECK(r.err.find("valid 2-manifold") == std::string::npos);
  const double v = ffd::solids::signed_volume(ffd::io::read_mesh(result).mesh);
  CHECK(v > 0.0);
  CHECK(v < 0.99 * report["volume_mesh"].get<double>());
}

TEST_CASE("mesh_cli: a skin with a lattice weight field through check, map, inverse, mass, classify and warp",
          "[cli][mesh_cli][skin]") {
  // Bone 0 fixed on the boundary of the weight box [-2, 2]³, bone 1 (20° about z) owning the middle control point:
  // certified valid without the solid; a cube [-1, 1]³ inside.
  std::string values;
  for (int p = 0; p < 27; ++p) values += std::string(p ? ", " : "") + (p == 13 ? "[0, 1]" : "[1, 0]");
  const std::string stack = dir() + "/skin_lattice.json";
  std::ofstream(stack) << R"({"format": "ffd-stack", "version": 1, "units": "mm", "stages": [
  {"type": "skin", "name": "knot", "method": "linear",
   "bones": [{"rotation_degrees": 0, "axis": [0, 0, 1]}, {"rotation_degrees": 20, "axis": [0, 0, 1]}],
   "weights": {"type": "lattice", "origin": [-2, -2, -2], "axes": [[4, 0, 0], [0, 4, 0], [0, 0, 4]],
               "degree": [2, 2, 2], "values": [)" << values << "]}}]}\n";
  const std::string cube = dir() + "/skin_cube.off";
  {
    std::ofstream o(cube);
    o << "OFF\n8 12 0\n";
    for (int c = 0; c < 8; ++c) o << ((c & 1) ? 1 : -1) << " " << ((c & 2) ? 1 : -1) << " " << ((c & 4) ? 1 : -1) << "\n";
    o << "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6\n3 0 1 4\n3 1 5 4\n3 2 6 3\n3 3 6 7\n3 0 4 2\n3 2 4 6\n3 1 3 5\n3 3 7 5\n";
  }
  const Run c = run("check " + q(stack) + " --solid " + q(cube));
  INFO(c.out << c.err);
  REQUIRE(c.code == 0);
  CHECK(c.out.find("skin_lattice_rigid_boundary") != std::string::npos);

  // map: the library's map, printed with full precision; inverse: the points back.
  const ffd::kernel::DeformationStack lib = ffd::io::read_stack(stack);
  const std::string pts = dir() + "/skin_points.txt";
  std::ofstream(pts) << "0.3 -0.2 0.5\n1.5 1.5 -1\n0 0 0\n3 -1 0.5\n";
  const Run m = run("map " + q(stack) + " " + q(pts));
  REQUIRE(m.code == 0);
  std::istringstream mapped(m.out);
  const Vec3 xs[4] = {{0.3, -0.2, 0.5}, {1.5, 1.5, -1}, {0, 0, 0}, {3, -1, 0.5}};
  for (const Vec3& x : xs) {
    Vec3 y;
    mapped >> y.x() >> y.y() >> y.z();
    CHECK((y - lib.map(x)).norm() <= 1e-15 * (1 + y.norm()));
  }
  std::ofstream(dir() + "/skin_images.txt") << m.out;
  const Run inv = run("inverse " + q(stack) + " " + q(dir() + "/skin_images.txt"));
  REQUIRE(inv.code == 0);
  std::istringstream back(inv.out);
  for (const Vec3& x : xs) {
    Vec3 p;
    back >> p.x() >> p.y() >> p.z();
    CHECK((p - x).norm() <= 1e-9);
  }

  // mass: the deformed volume differs from 8 and is what the library computes; classify and warp run.
  const Run ms = run("mass " + q(cube) + " --stack " + q(stack) + " --json");
  INFO(ms.err);
  REQUIRE(ms.code == 0);
  const double v = nlohmann::json::parse(ms.out)["volume"].get<double>();
  CHECK(std::abs(v - 8.0) > 1e-6);
  CHECK(std::abs(v - 8.0) < 0.5);
  std::ofstream(dir() + "/skin_classify.txt") << lib.map(Vec3(0.2, 0.1, 0.3)).transpose() << "\n5 5 5\n";
  const Run cl = run("classify " + q(cube) + " " + q(dir() + "/skin_classify.txt") + " --stack " + q(stack));
  INFO(cl.err);
  REQUIRE(cl.code == 0);
  CHECK(cl.out == "inside\noutside\n");
  const std::string out = dir() + "/skin_warped.off";
  const Run w = run("warp " + q(cube) + " " + q(out) + " --stack " + q(stack));
  INFO(w.err);
  CHECK(w.code == 0);
  CHECK(fs::exists(out));
}
