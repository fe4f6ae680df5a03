// Mesh files are known by their content (io/mesh/src/sniff.cpp, docs/design.md §6): real exports renamed to another
// mesh extension read as what they are, with the same solid and a warning naming the extension and the format;
// content that is no mesh format is refused saying what its first bytes look like; a damaged file of the
// extension's own format still gets that grammar's message; one list of the readable extensions.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/solids/mesh/solid.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ffd::io::read_mesh;
using ffd::solids::signed_volume;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";

// The same bytes read under another name give the same soup: only summation order could differ.
constexpr double kSameFile = 1e-12;

std::string temp_dir() {
  const fs::path d = fs::path(FFD_BINARY_DIR) / "test-tmp" / "mesh_sniff";
  fs::create_directories(d);
  return d.string();
}

std::string write_bytes(const std::string& name, const std::string& bytes) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string copy_as(const std::string& fixture, const std::string& name) {
  const std::string p = temp_dir() + "/" + name;
  fs::copy_file(kData + fixture, p, fs::copy_options::overwrite_existing);
  return p;
}

std::string parse_error_of(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const ffd::io::ParseError& e) {
    return e.what();
  }
  return "";
}

const char* kCubeOff =
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 0 4 7 3\n4 1 2 6 5\n";

}  // namespace

TEST_CASE("mesh_sniff: an OFF file named .stl is read as OFF, with a warning naming the extension and the format",
          "[io][mesh_sniff]") {
  // The user's report: this file gave "binary STL declares 891302960 triangles ... truncated".
  const std::string p = write_bytes("cube_off.stl", kCubeOff);
  const auto r = read_mesh(p);
  CHECK(r.report.format == "off");
  CHECK(std::abs(signed_volume(r.mesh) - 1.0) <= kSameFile);
  REQUIRE(r.report.warnings.size() == 1);
  CHECK_THAT(r.report.warnings[0], Catch::Contains("the content is OFF") && Catch::Contains("extension .stl"));
  CHECK(r.report.summary().find("(off)") != std::string::npos);
}

TEST_CASE("mesh_sniff: real exports renamed to another mesh extension load as the same solid", "[io][mesh_sniff]") {
  struct Renamed {
    const char* fixture;
    const char* as;
    const char* format;
    const char* shown;  // the format's name in the warning
  };
  std::vector<Renamed> cases = {
      {"bracket_bin.stl", "bracket_bin.obj", "stl_binary", "binary STL"},
      {"freecad_part_ascii.stl", "freecad_ascii_stl.off", "stl_ascii", "ASCII STL"},
      {"freecad_part.off", "freecad_off.obj", "off", "OFF"},
      {"freecad_part.obj", "freecad_obj.ply", "obj", "OBJ"},
      {"freecad_part.ply", "freecad_ply.stl", "ply", "PLY"},
      {"two_boxes.amf", "two_boxes_amf.stl", "amf", "AMF"},
      {"freecad_part_bin.stl", "freecad_bin_stl.amf", "stl_binary", "binary STL"},
  };
  if (ffd::io::can_read_3mf()) cases.push_back({"bracket.3mf", "bracket_3mf.stl", "3mf", "3MF"});
  for (const Renamed& c : cases) {
    INFO(c.fixture << " as " << c.as);
    const auto original = read_mesh(kData + c.fixture);
    CHECK(original.report.warnings.empty());
    const auto renamed = read_mesh(copy_as(c.fixture, c.as));
    CHECK(renamed.report.format == c.format);
    CHECK(renamed.report.format == original.report.format);
    CHECK(renamed.mesh.triangles.size() == original.mesh.triangles.size());
    const double v = signed_volume(original.mesh);
    CHECK(std::abs(signed_volume(renamed.mesh) - v) <= kSameFile * std::abs(v));
    REQUIRE(renamed.report.warnings.size() == 1);
    const std::string ext = fs::path(c.as).extension().string();
    CHECK_THAT(renamed.report.warnings[0], Catch::Contains(std::string("the content is ") + c.shown) &&
                                               Catch::Contains("its extension " + ext) &&
                                               Catch::Contains(std::string("read as ") + c.shown));
  }
}

TEST_CASE("mesh_sniff: load_solid passes the warning on with the path", "[io][mesh_sniff]") {
  const std::string p = write_bytes("cube_off_solid.obj", kCubeOff);
  std::vector<std::string> warnings;
  ffd::io::SolidLoadOptions o;
  o.warnings = &warnings;
  const auto solid = ffd::io::load_solid(p, o);
  REQUIRE(solid);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::StartsWith(p + ": ") && Catch::Contains("OFF") && Catch::Contains(".obj"));
}

TEST_CASE("mesh_sniff: content that is no mesh format is refused saying what its first bytes look like",
          "[io][mesh_sniff]") {
  SECTION("text named .stl (no binary STL size, no 'solid')") {
    const std::string p = write_bytes("notes.stl", "Bolt M4 x 12\nnut M4\n" + std::string(100, '-') + "\n");
    const std::string e = parse_error_of(p);
    CHECK_THAT(e, Catch::StartsWith(p + ": ") && Catch::Contains("no mesh format read here") &&
                      Catch::Contains("begins with text 'Bolt M4 x 12 nut M4 -----"));
  }
  SECTION("binary bytes named .obj") {
    std::string bytes(300, '\0');
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xf0 + i % 16);
    const std::string p = write_bytes("garbage.obj", bytes);
    CHECK_THAT(parse_error_of(p), Catch::StartsWith(p + ": ") && Catch::Contains("no mesh format read here") &&
                                      Catch::Contains("the bytes f0 f1 f2 f3 f4 f5 f6 f7 ..."));
  }
  SECTION("text named .3mf") {
    const std::string p = write_bytes("text.3mf", "solid not a 3mf\n");
    CHECK_THAT(parse_error_of(p), Catch::Contains("no mesh format") && Catch::Contains("text 'solid not a 3mf'"));
  }
  SECTION("known kinds that are not meshes") {
    CHECK_THAT(parse_error_of(write_bytes("part_gz.stl", std::string("\x1f\x8b\x08\x00", 4) + std::string(200, 'x'))),
               Catch::Contains("gzip-compressed data: decompress it first"));
    CHECK_THAT(parse_error_of(write_bytes("grid.stl", std::string(" BDV", 4) + std::string(200, '\0'))),
               Catch::Contains("an OpenVDB file"));
    CHECK_THAT(parse_error_of(write_bytes("implicit.obj", "{\"format\": \"ffd-implicit\"}\n")), Catch::Contains("JSON"));
  }
  SECTION("a compressed AMF (a zip holding an .amf)") {
    std::string zip("PK\x03\x04", 4);
    zip += std::string(22, '\0');
    zip += std::string("\x08\x00\x00\x00", 4);  // name length 8, no extra field
    zip += "part.AMF";
    zip += std::string(100, 'z');
    const std::string p = write_bytes("zipped.amf", zip);
    CHECK_THAT(parse_error_of(p), Catch::Contains("compressed AMF") && Catch::Contains("'part.AMF'") &&
                                      Catch::Contains("unzip it"));
  }
}

TEST_CASE("mesh_sniff: a damaged file of the extension's format gets that format's message", "[io][mesh_sniff]") {
  // No signature matches, but the bytes may be that format: its grammar says what is wrong and where.
  std::string header(80, ' ');
  header.replace(0, 10, "binary STL");
  const std::string count("\x0c\x00\x00\x00", 4);  // 12 triangles declared, 3 present
  CHECK_THAT(parse_error_of(write_bytes("short.stl", header + count + std::string(150, '\0'))),
             Catch::Contains("binary STL declares 12 triangles") && Catch::Contains("truncated"));
  CHECK_THAT(parse_error_of(write_bytes("short_header.stl", "binary STL header cut short")),
             Catch::Contains("truncated binary STL"));
  CHECK_THAT(parse_error_of(write_bytes("headless.off", "8 6 0\n0 0 0\n")), Catch::Contains(":1: missing the OFF header"));
  CHECK_THAT(parse_error_of(write_bytes("magic.ply", "plx\nformat ascii 1.0\n")), Catch::Contains(":1: not a PLY file"));
  CHECK_THAT(parse_error_of(write_bytes("root.amf", "<?xml version=\"1.0\"?>\n<model/>\n")),
             Catch::Contains(":2: the root element is <model>, not <amf>"));
  // And a damaged file of another format, named wrongly, gets its own format's message too.
  CHECK_THAT(parse_error_of(write_bytes("bad_off.stl", "OFF\n8 1 0\n0 0 0\n")),
             Catch::Contains(":2: declares 8 vertices and 1 face"));
}

TEST_CASE("mesh_sniff: one list of the readable and the writable extensions", "[io][mesh_sniff]") {
  using namespace ffd::io;
  for (const char* e : {".stl", ".off", ".obj", ".ply", ".3mf", ".amf"}) CHECK(is_mesh_input_extension(e));
  for (const char* e : {".stl", ".off", ".obj", ".ply"}) CHECK(is_mesh_output_extension(e));
  for (const char* e : {".3mf", ".amf", ".vdb", ".json", ""}) CHECK_FALSE(is_mesh_output_extension(e));
  for (const char* e : {".vdb", ".json", ".txt", ""}) CHECK_FALSE(is_mesh_input_extension(e));
  CHECK(extension_list(mesh_input_extensions()) == ".stl .off .obj .ply .3mf .amf");
  // Read only: writing AMF is refused, naming the extensions that can be written.
  const auto cube = read_mesh(write_bytes("cube_for_write.off", kCubeOff)).mesh;
  CHECK_THROWS_WITH(write_mesh(temp_dir() + "/out.amf", cube), Catch::Contains(".stl .off .obj .ply") && Catch::Contains("read only"));
  CHECK_FALSE(fs::exists(temp_dir() + "/out.amf"));
  // Not a mesh extension at all: refused before the content is looked at.
  CHECK_THAT(parse_error_of(write_bytes("cube.txt", kCubeOff)), Catch::Contains("the extension must be one of"));
}
