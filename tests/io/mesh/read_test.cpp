// Reading real OpenSCAD and FreeCAD exports (tests/data/mesh, made by tests/data/mesh/regenerate.sh), the
// repairs they need, the refusals of what cannot be a solid (message names the file, what and where), and
// write/read round trips of every format.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/solid/file.hpp"
#include "support/mesh_shapes.hpp"
#include "ffd/solids/mesh/solid.hpp"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using ffd::io::MeshReadOptions;
using ffd::io::read_mesh;
using ffd::solids::check_mesh;
using ffd::solids::signed_volume;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";

// The same tessellation in different formats agrees to about 3e-6 relative (6-digit text vs float32 binary).
constexpr double kAcrossFormats = 1e-5;
// Integer-coordinate models are exact in every format: only summation rounding remains.
constexpr double kExactModel = 1e-12;
// Binary STL stores float32: a round trip moves vertices by up to 2^-24 relative.
constexpr double kFloat32RoundTrip = 1e-6;

std::string temp_dir() {
  const fs::path d = fs::path(FFD_BINARY_DIR) / "test-tmp" / "mesh_read";
  fs::create_directories(d);
  return d.string();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

std::string parse_error_of(const std::string& path, const MeshReadOptions& o = {}) {
  try {
    read_mesh(path, o);
  } catch (const ffd::io::ParseError& e) {
    return e.what();
  }
  return "";
}

void require_solid(const ffd::solids::TriangleMesh& m) {
  const auto c = check_mesh(m);
  INFO(c.first_problem);
  REQUIRE(c.closed);
  REQUIRE(c.manifold);
  REQUIRE(c.outward);
  REQUIRE(c.self_intersections == 0);
}

}  // namespace

TEST_CASE("mesh_read: the FreeCAD part loads from every format with the same volume", "[io][mesh_read]") {
  double freecad_volume = 0.0;
  {
    std::ifstream in(kData + "freecad_part.txt");
    std::string w;
    in >> w >> w >> w >> freecad_volume;  // "facets N volume V solid 1"
    REQUIRE(freecad_volume > 0.0);
  }
  for (const char* name : {"freecad_part_bin.stl", "freecad_part_ascii.stl", "freecad_part.obj", "freecad_part.ply",
                           "freecad_part.off"}) {
    INFO(name);
    const auto r = read_mesh(kData + name);
    require_solid(r.mesh);
    CHECK(r.report.repair.shells == 1);
    CHECK(r.report.repair.inverted_shells == 0);
    CHECK(r.mesh.triangles.size() == 272);
    CHECK(std::abs(signed_volume(r.mesh) - freecad_volume) <= kAcrossFormats * freecad_volume);
  }
  // STL repeats every vertex: the repair merges them back to the shared vertices of the other formats.
  const auto stl = read_mesh(kData + "freecad_part_bin.stl");
  const auto off = read_mesh(kData + "freecad_part.off");
  CHECK(stl.report.format == "stl_binary");
  CHECK(read_mesh(kData + "freecad_part_ascii.stl").report.format == "stl_ascii");
  CHECK(stl.mesh.vertices.size() == off.mesh.vertices.size());
}

TEST_CASE("mesh_read: OpenSCAD CSG output (slivers) loads as one closed shell from STL and OFF", "[io][mesh_read]") {
  const auto ascii = read_mesh(kData + "bracket_ascii.stl");
  const auto binary = read_mesh(kData + "bracket_bin.stl");
  const auto off = read_mesh(kData + "bracket.off");
  for (const auto* r : {&ascii, &binary, &off}) {
    require_solid(r->mesh);
    CHECK(r->report.repair.shells == 1);
  }
  // ASCII STL repeats every vertex: merged on reading, the mesh has the OFF export's shared vertices.
  CHECK(ascii.mesh.vertices.size() == off.mesh.vertices.size());
  const double v = signed_volume(binary.mesh);
  CHECK(std::abs(signed_volume(ascii.mesh) - v) <= kAcrossFormats * v);
  CHECK(std::abs(signed_volume(off.mesh) - v) <= kAcrossFormats * v);
}

TEST_CASE("mesh_read: OpenSCAD's 3MF export loads like its binary STL (both float32)", "[io][mesh_read]") {
  if (!ffd::io::can_read_3mf()) {
    WARN("this build has no lib3mf: checking that .3mf is refused with a message");
    CHECK_THROWS_WITH(read_mesh(kData + "bracket.3mf"), Catch::Contains("3MF is not supported by this build"));
    return;
  }
  const auto m = read_mesh(kData + "bracket.3mf");
  const auto binary = read_mesh(kData + "bracket_bin.stl");
  require_solid(m.mesh);
  CHECK(m.report.format == "3mf");
  CHECK(m.report.repair.shells == 1);
  const double v = signed_volume(binary.mesh);
  CHECK(std::abs(signed_volume(m.mesh) - v) <= kAcrossFormats * v);
  CHECK(m.mesh.triangles.size() == binary.mesh.triangles.size());
}

TEST_CASE("mesh_read: inside-out and mixed-winding polyhedron() exports are reoriented", "[io][mesh_read]") {
  const auto inside_out = read_mesh(kData + "polyhedron_inside_out.stl");
  require_solid(inside_out.mesh);
  CHECK(inside_out.report.repair.inverted_shells == 1);
  CHECK(std::abs(signed_volume(inside_out.mesh) - 240.0) <= kExactModel * 240.0);

  const auto mixed = read_mesh(kData + "polyhedron_mixed.off");
  require_solid(mixed.mesh);
  CHECK(mixed.report.repair.reoriented_polygons > 0);
  CHECK(mixed.report.repair.triangulated_polygons == 3);
  CHECK(std::abs(signed_volume(mixed.mesh) - 140.0) <= kExactModel * 140.0);
}

TEST_CASE("mesh_read: several closed components are one solid with several shells, cavities inward",
          "[io][mesh_read]") {
  const auto r = read_mesh(kData + "shells.off");
  require_solid(r.mesh);
  CHECK(r.report.repair.shells == 3);
  // 20^3 - 10^3 (cavity) + 5*6*7.
  CHECK(std::abs(signed_volume(r.mesh) - 7210.0) <= kExactModel * 7210.0);
  auto solid = ffd::io::load_mesh_solid(kData + "shells.off", {});
  const double inside_cavity[3] = {0.0, 0.0, 0.0}, in_wall[3] = {7.5, 0.0, 0.0};
  ffd::solids::PointClass c[2];
  solid->classify(inside_cavity, 1, 0.0, &c[0]);
  solid->classify(in_wall, 1, 0.0, &c[1]);
  CHECK(c[0] == ffd::solids::PointClass::Outside);
  CHECK(c[1] == ffd::solids::PointClass::Inside);
}

TEST_CASE("mesh_read: an open mesh is refused naming the boundary edges and where", "[io][mesh_read]") {
  const std::string msg = parse_error_of(kData + "open_box.stl");
  INFO(msg);
  CHECK(msg.find("open_box.stl") != std::string::npos);
  CHECK(msg.find("not a closed surface: 4 boundary edges") != std::string::npos);
  CHECK(msg.find("the first joins (") != std::string::npos);
}

TEST_CASE("mesh_read: a non-manifold union is refused naming the place", "[io][mesh_read]") {
  const std::string msg = parse_error_of(kData + "nonmanifold.stl");
  INFO(msg);
  CHECK(msg.find("nonmanifold.stl") != std::string::npos);
  CHECK(msg.find("non-manifold") != std::string::npos);
  // The shared edge runs along x = 10, y = 10.
  CHECK(msg.find("(10, 10,") != std::string::npos);
}

TEST_CASE("mesh_read: self-intersecting input is refused, or accepted with a warning when asked", "[io][mesh_read]") {
  // Two overlapping boxes written as one OFF (two shells that intersect).
  const auto a = ffd::solids::box_mesh({0, 0, 0}, {2, 2, 2});
  const auto b = ffd::solids::box_mesh({1, 1, 1}, {3, 3, 3});
  const auto both = ffd::solids::merge_meshes(a, b);
  const std::string path = temp_dir() + "/overlap.off";
  ffd::io::write_mesh(path, both);
  const std::string msg = parse_error_of(path);
  INFO(msg);
  CHECK(msg.find("self-intersecting: ") != std::string::npos);
  CHECK(msg.find("intersecting triangle pair") != std::string::npos);
  MeshReadOptions allow;
  allow.allow_self_intersections = true;
  const auto r = read_mesh(path, allow);
  CHECK(r.report.repair.self_intersections > 0);
  CHECK_FALSE(r.report.repair.warnings.empty());
}

TEST_CASE("mesh_read: OpenSCAD's 6-digit ASCII export loads clean or is refused as self-intersecting",
          "[io][mesh_read]") {
  // The minkowski model's float32 export is clean; the 6-digit ASCII one may self-intersect after rounding.
  const auto clean = read_mesh(kData + "rounded_bin.stl");
  require_solid(clean.mesh);
  const std::string msg = parse_error_of(kData + "rounded_ascii.stl");
  if (msg.empty()) {
    require_solid(read_mesh(kData + "rounded_ascii.stl").mesh);
  } else {
    INFO(msg);
    CHECK(msg.find("self-intersecting") != std::string::npos);
  }
}

TEST_CASE("mesh_read: malformed files are refused with the file and the problem", "[io][mesh_read]") {
  SECTION("empty file") {
    const std::string p = write_text("empty.stl", "");
    CHECK(parse_error_of(p).find("empty.stl: empty file") != std::string::npos);
  }
  SECTION("no faces") {
    const std::string p = write_text("nofaces.off", "OFF\n0 0 0\n");
    CHECK(parse_error_of(p).find("nofaces.off") != std::string::npos);
  }
  SECTION("non-finite coordinate, with its line") {
    const std::string p = write_text("nan.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 nan 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    const std::string msg = parse_error_of(p);
    INFO(msg);
    CHECK(msg.find("nan.off:5: non-finite coordinate") != std::string::npos);
  }
  SECTION("non-finite coordinate in ASCII STL, with its line") {
    const std::string p =
        write_text("nan.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 inf\n"
                              "   vertex 0 1 0\n  endloop\n endfacet\nendsolid x\n");
    const std::string msg = parse_error_of(p);
    INFO(msg);
    CHECK(msg.find("nan.stl:5: non-finite coordinate") != std::string::npos);
  }
  SECTION("face index out of range") {
    const std::string p = write_text("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    const std::string msg = parse_error_of(p);
    INFO(msg);
    CHECK(msg.find("index.obj") != std::string::npos);
    // The index as written in the file (OBJ counts from 1), on its line.
    CHECK(msg.find("index.obj:4: face 0 refers to vertex 9 but the file has 3 vertices") != std::string::npos);
  }
  SECTION("unknown extension") {
    const std::string p = write_text("mesh.xyz", "whatever");
    CHECK(parse_error_of(p).find("extension") != std::string::npos);
  }
  SECTION("missing file is an I/O error") {
    CHECK_THROWS_AS(read_mesh(temp_dir() + "/does-not-exist.stl"), ffd::io::IoError);
  }
}

TEST_CASE("mesh_read: OBJ faces with normals (f 1//1) and the FreeCAD OBJ load", "[io][mesh_read]") {
  const std::string p =
      write_text("normals.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1//1 3//1 2//1\nf 1//1 2//1 4//1\n"
                                "f 1//1 4//1 3//1\nf 2//1 3//1 4//1\n");
  const auto r = read_mesh(p);
  require_solid(r.mesh);
  CHECK(std::abs(signed_volume(r.mesh) - 1.0 / 6.0) <= kExactModel);
}

TEST_CASE("mesh_read: write then read gives the same solid in every format", "[io][mesh_read]") {
  const auto sphere = ffd::solids::sphere_mesh({0.3, -0.2, 0.1}, 1.7, 3);
  const double v = signed_volume(sphere);
  for (const char* ext : {".stl", ".off", ".obj", ".ply"}) {
    for (bool ascii : {false, true}) {
      if (ascii && std::string(ext) != ".stl") continue;
      INFO(ext << (ascii ? " ascii" : ""));
      const std::string p = temp_dir() + "/round" + (ascii ? "_ascii" : "") + ext;
      ffd::io::MeshWriteOptions wo;
      wo.ascii = ascii;
      ffd::io::write_mesh(p, sphere, wo);
      const auto r = read_mesh(p);
      require_solid(r.mesh);
      CHECK(r.mesh.triangles.size() == sphere.triangles.size());
      CHECK(r.mesh.vertices.size() == sphere.vertices.size());
      const bool float32 = std::string(ext) == ".stl" && !ascii;
      CHECK(std::abs(signed_volume(r.mesh) - v) <= (float32 ? kFloat32RoundTrip : kExactModel) * v);
    }
  }
}

TEST_CASE("mesh_read: a failed write leaves nothing behind", "[io][mesh_read]") {
  const auto box = ffd::solids::box_mesh({0, 0, 0}, {1, 1, 1});
  const std::string dir = temp_dir() + "/no-such-dir";
  CHECK_THROWS_AS(ffd::io::write_mesh(dir + "/x.stl", box), ffd::io::IoError);
  CHECK_FALSE(fs::exists(dir));
  CHECK_THROWS_AS(ffd::io::write_mesh(temp_dir() + "/x.unknown", box), ffd::io::ParseError);
  CHECK_FALSE(fs::exists(temp_dir() + "/x.unknown"));
}
