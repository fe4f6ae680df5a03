// AMF, OpenSCAD's other export (io/mesh/src/read_amf.cpp): the committed export of bracket.scad and a fresh one
// from `openscad` when it is installed load like the binary STL of the same solid; several objects and volumes
// concatenate; the unit is reported, not applied; malformed files are refused naming the line, the object and
// the vertex or triangle, and what is wrong.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/mesh/file.hpp"
#include "ffd/solids/mesh/solid.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using ffd::io::read_mesh;
using ffd::solids::signed_volume;

namespace {

const std::string kData = std::string(FFD_TEST_DATA_DIR) + "/mesh/";

// OpenSCAD's AMF and binary STL both hold float32 values (AMF as shortest decimals): the volumes agree to about
// 3e-6 relative, as across the other formats.
constexpr double kAcrossFormats = 1e-5;
// The hand-written boxes have integer coordinates: only summation rounding remains.
constexpr double kExactModel = 1e-12;

std::string temp_dir() {
  const fs::path d = fs::path(FFD_BINARY_DIR) / "test-tmp" / "mesh_amf" / std::to_string(::getpid());
  fs::create_directories(d);
  return d.string();
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

std::string replaced_last(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.rfind(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

std::string parse_error_of(const std::string& path) {
  try {
    read_mesh(path);
  } catch (const ffd::io::ParseError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("read_amf: several objects and volumes concatenate into one solid with a shell each", "[io][read_amf]") {
  const auto r = read_mesh(kData + "two_boxes.amf");
  CHECK(r.report.format == "amf");
  CHECK(r.report.unit == "millimeter");
  CHECK(r.report.warnings.empty());
  CHECK(r.report.repair.polygons_in == 24);
  CHECK(r.report.repair.shells == 2);
  CHECK(r.report.repair.inverted_shells == 0);
  CHECK(r.mesh.triangles.size() == 24);
  CHECK(std::abs(signed_volume(r.mesh) - 25.0) <= kExactModel * 25.0);
}

TEST_CASE("read_amf: OpenSCAD's AMF export loads like its binary STL", "[io][read_amf]") {
  const auto amf = read_mesh(kData + "bracket.amf");
  const auto stl = read_mesh(kData + "bracket_bin.stl");
  CHECK(amf.report.format == "amf");
  CHECK(amf.report.repair.shells == 1);
  CHECK(amf.mesh.triangles.size() == stl.mesh.triangles.size());
  const double v = signed_volume(stl.mesh);
  CHECK(std::abs(signed_volume(amf.mesh) - v) <= kAcrossFormats * v);
}

TEST_CASE("read_amf: a fresh OpenSCAD AMF export of the bracket loads like the committed STL", "[io][read_amf][openscad]") {
  if (std::system("command -v openscad > /dev/null 2>&1") != 0) {
    WARN("openscad is not on PATH: skipping the live AMF export (install it with apt-get install openscad)");
    return;
  }
  const std::string out = temp_dir() + "/bracket_live.amf", log = temp_dir() + "/openscad.log";
  fs::remove(out);
  const std::string cmd = "openscad -o '" + out + "' '" + kData + "bracket.scad' > '" + log + "' 2>&1 < /dev/null";
  INFO(slurp(log));
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto amf = read_mesh(out);
  const auto stl = read_mesh(kData + "bracket_bin.stl");
  CHECK(amf.report.format == "amf");
  CHECK(amf.report.repair.shells == 1);
  const double v = signed_volume(stl.mesh);
  CHECK(std::abs(signed_volume(amf.mesh) - v) <= kAcrossFormats * v);
}

TEST_CASE("read_amf: a unit other than millimeter is reported and the coordinates are read as written", "[io][read_amf]") {
  const std::string text = slurp(kData + "two_boxes.amf");
  const auto inch = read_mesh(write_text("inch.amf", replaced(text, "unit=\"millimeter\"", "unit=\"Inch\"")));
  CHECK(inch.report.unit == "inch");
  CHECK(std::abs(signed_volume(inch.mesh) - 25.0) <= kExactModel * 25.0);
  REQUIRE(inch.report.warnings.size() == 1);
  CHECK_THAT(inch.report.warnings[0], Catch::Contains("'inch'") && Catch::Contains("not converted"));
  // No unit attribute: AMF's default, millimeter, with no warning.
  const auto none = read_mesh(write_text("no_unit.amf", replaced(text, " unit=\"millimeter\"", "")));
  CHECK(none.report.unit == "millimeter");
  CHECK(none.report.warnings.empty());
}

TEST_CASE("read_amf: malformed files are refused naming the line, the element and what is wrong", "[io][read_amf]") {
  // two_boxes.amf: object 0's vertex i on line 9 + i, its triangle t on line 19 + t (the first volume's six; the
  // second volume's on line 21 + t); object 1's triangle t on line 49 + t.
  const std::string good = slurp(kData + "two_boxes.amf");
  const std::string v2 = "<vertex><coordinates><x>0</x><y>3</y><z>0</z></coordinates></vertex>";
  const std::string t5 = "<triangle><v1>0</v1><v2>5</v2><v3>4</v3></triangle>";  // object 0, line 24
  struct Bad {
    const char* name;
    std::string text;
    const char* expect;
  };
  const Bad cases[] = {
      {"missing_x", replaced(good, v2, "<vertex><coordinates><y>3</y><z>0</z></coordinates></vertex>"),
       ":11: object 0, vertex 2 has no <x> coordinate"},
      {"index_out_of_range", replaced(good, t5, "<triangle><v1>0</v1><v2>5</v2><v3>8</v3></triangle>"),
       ":24: object 0, triangle 5: <v3> 8 is out of range (the object has 8 vertices, indices from 0)"},
      // The second object's indices are its own (0..7), not the file's (8..15).
      {"second_object_index",
       replaced_last(good, "<triangle><v1>1</v1><v2>7</v2><v3>5</v3></triangle>", "<triangle><v1>1</v1><v2>9</v2><v3>5</v3></triangle>"),
       ":60: object 1, triangle 11: <v2> 9 is out of range (the object has 8 vertices"},
      {"nan", replaced(good, v2, "<vertex><coordinates><x>0</x><y>NaN</y><z>0</z></coordinates></vertex>"),
       ":11: object 0, vertex 2: non-finite coordinate <y> 'NaN'"},
      {"inf", replaced(good, v2, "<vertex><coordinates><x>0</x><y>3</y><z>-inf</z></coordinates></vertex>"),
       ":11: object 0, vertex 2: non-finite coordinate <z> '-inf'"},
      {"not_a_number", replaced(good, v2, "<vertex><coordinates><x>0</x><y>3 mm</y><z>0</z></coordinates></vertex>"),
       ":11: object 0, vertex 2: <y> '3 mm' is not a number"},
      {"empty_value", replaced(good, v2, "<vertex><coordinates><x></x><y>3</y><z>0</z></coordinates></vertex>"),
       ":11: object 0, vertex 2: <x> is empty"},
      {"two_x", replaced(good, v2, "<vertex><coordinates><x>0</x><x>1</x><y>3</y><z>0</z></coordinates></vertex>"),
       ":11: object 0, vertex 2 has two <x> coordinates"},
      {"index_not_integer", replaced(good, t5, "<triangle><v1>0</v1><v2>5.0</v2><v3>4</v3></triangle>"),
       ":24: object 0, triangle 5: <v2> '5.0' is not a vertex index"},
      {"negative_index", replaced(good, t5, "<triangle><v1>0</v1><v2>-5</v2><v3>4</v3></triangle>"),
       ":24: object 0, triangle 5: <v2> -5 is negative"},
      {"missing_index", replaced(good, t5, "<triangle><v1>0</v1><v3>4</v3></triangle>"), ":24: object 0, triangle 5 has no <v2>"},
      {"misplaced", replaced(good, v2, "<vertex><x>0</x><y>3</y><z>0</z></vertex>"),
       ":11: <x> must be inside <coordinates>, not inside <vertex>"},
      {"truncated", good.substr(0, good.find(t5) + 30), "malformed XML: "},
      {"mismatched", replaced(good, t5, "<triangle><v1>0</v1><v2>5</v2><v3>4</v3></triangl>"), ":24: malformed XML: mismatched tag"},
      {"constellation", replaced(good, "</amf>", "<constellation id=\"9\"/></amf>"), "constellations"},
      {"root", "<?xml version=\"1.0\"?>\n<amf-like/>\n", ":2: the root element is <amf-like>, not <amf>"},
      {"no_triangles", "<amf>\n<object id=\"0\"><mesh><vertices/></mesh></object>\n</amf>\n", "no triangles (0 vertices)"},
      {"too_long", replaced(good, v2, "<vertex><coordinates><x>" + std::string(300, '1') + "</x><y>3</y><z>0</z></coordinates></vertex>"),
       ":11: the value of <x> is longer than 256 characters"},
  };
  for (const Bad& c : cases) {
    INFO(c.name);
    const std::string p = write_text(std::string(c.name) + ".amf", c.text);
    const std::string e = parse_error_of(p);
    CHECK_THAT(e, Catch::StartsWith(p + ":") && Catch::Contains(c.expect));
  }
  // Truncated: the message says where the file ended.
  CHECK_THAT(parse_error_of(temp_dir() + "/truncated.amf"),
             Catch::Contains("the file ends inside <triangle>") && Catch::Contains("truncated"));
}
