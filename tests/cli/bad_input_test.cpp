// The malformed-input corpus end to end (tests/data/bad/manifest.json, written by make_bad.py): every case runs
// the built `ffd` on a scratch copy of its file and must end with the manifest's exit code (1 invalid input, 3 an
// invalid result; never a signal), exactly one line on stderr that names the file and contains the expected
// problem and location, nothing on stdout (except `check`'s report, which is its result), no file in the output
// directory (no temporary left either) and the input byte for byte unchanged. The level-set cases that need
// OpenVDB to write, and a CSG tree too deep to commit, are generated here.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The categories the test cases below run; a manifest category outside this list would silently go untested.
const std::set<std::string> kCategories = {"stl", "off", "obj", "ply", "3mf", "amf", "sniff", "empty", "open",
                                           "nonmanifold", "zeroarea", "stack", "stackguard", "points", "stackresult", "implicit",
                                           "implicitguard", "vdb", "voxelguard"};

const fs::path kCorpus = fs::path(FFD_TEST_DATA_DIR) / "bad";
const std::string kFfd = std::string(FFD_BINARY_DIR) + "/bin/ffd";

// Depth of the generated CSG tree: far beyond any reader limit, deep enough that a recursive parser, walk or
// destructor would overflow a default 8 MiB stack.
constexpr int kDeepCsgLevels = 100000;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(fs::relative(e.path(), dir).string());
  return names;
}

void write_grids(const fs::path& p, openvdb::GridPtrVec grids) {
  openvdb::io::File file(p.string());
  file.write(grids);
  file.close();
}

/// Files the manifest marks "generated": OpenVDB grids of the wrong kind, a truncated level set, a deep CSG tree.
void generate(const std::string& kind, const fs::path& p) {
  openvdb::initialize();
  if (kind == "fog_volume") {
    auto g = openvdb::FloatGrid::create(0.0f);
    g->setName("density");
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    for (int i = 0; i < 4; ++i) g->tree().setValue(openvdb::Coord(i, 0, 0), 1.0f);
    write_grids(p, {g});
  } else if (kind == "vec3_grid") {
    auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    g->setName("velocity");
    g->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1.0f, 0.0f, 0.0f));
    write_grids(p, {g});
  } else if (kind == "truncated_level_set" || kind == "level_set") {
    // A narrow band around a sphere written by hand (a level set's values and class), then cut in half.
    auto g = openvdb::FloatGrid::create(0.3f);
    g->setName("level_set");
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    auto acc = g->getAccessor();
    for (int i = -14; i <= 14; ++i)
      for (int j = -14; j <= 14; ++j)
        for (int k = -14; k <= 14; ++k) {
          const float d = 0.1f * std::sqrt(float(i * i + j * j + k * k)) - 1.0f;
          if (std::abs(d) < 0.3f) acc.setValue(openvdb::Coord(i, j, k), d);
        }
    openvdb::tools::signedFloodFill(g->tree());
    write_grids(p, {g});
    if (kind == "level_set") return;
    const std::string full = slurp(p);
    spit(p, full.substr(0, full.size() / 2));
  } else if (kind == "deep_csg") {
    std::string s = "{\"format\": \"ffd-implicit\", \"version\": 1, \"solid\": ";
    s.reserve(s.size() + kDeepCsgLevels * 32 + 64);
    for (int i = 0; i < kDeepCsgLevels; ++i) s += "{\"type\":\"union\",\"children\":[";
    s += "{\"type\":\"sphere\",\"radius\":1}";
    for (int i = 0; i < kDeepCsgLevels; ++i) s += "]}";
    s += "}\n";
    spit(p, s);
  } else {
    FAIL("unknown generated kind " << kind);
  }
}

struct Corpus {
  fs::path scratch, in, logs;
  nlohmann::json cases;
};

/// The scratch copy of the corpus, made once per process (CTest runs each test case as its own process).
const Corpus& corpus() {
  static const Corpus c = [] {
    Corpus k;
    k.scratch = fs::path(FFD_BINARY_DIR) / "test-tmp" / "bad_input" / std::to_string(::getpid());
    fs::remove_all(k.scratch);
    k.in = k.scratch / "in";
    k.logs = k.scratch / "logs";
    fs::create_directories(k.logs);
    fs::copy(kCorpus, k.in, fs::copy_options::recursive);
    k.cases = nlohmann::json::parse(slurp(kCorpus / "manifest.json")).at("cases");
    for (const auto& c : k.cases)
      if (c.contains("generated") && !fs::exists(k.in / c.at("file").get<std::string>()))
        generate(c.at("generated").get<std::string>(), k.in / c.at("file").get<std::string>());
    return k;
  }();
  return c;
}

void run_case(std::size_t index, const nlohmann::json& c) {
  const Corpus& k = corpus();
  const std::string name = c.at("file").get<std::string>();
  const fs::path file = k.in / name;
  const fs::path out_dir = k.scratch / "out" / std::to_string(index);
  fs::create_directories(out_dir);
  std::string args = c.at("command").get<std::string>();
  args = replace_all(args, "{file}", q(file));
  args = replace_all(args, "{out}", q(out_dir / "result"));
  args = replace_all(args, "{good_mesh}", q(k.in / "good" / "cube.off"));
  args = replace_all(args, "{good_stack}", q(k.in / "good" / "stack.json"));
  args = replace_all(args, "{good_points}", q(k.in / "good" / "points.txt"));
  const fs::path o = k.logs / (std::to_string(index) + ".out"), e = k.logs / (std::to_string(index) + ".err");

  const std::string before = slurp(file);
  const std::set<std::string> inputs_before = listing(k.in);
  const std::string cmd = kFfd + " " + args + " > " + q(o) + " 2> " + q(e) + " < /dev/null";
  const int status = std::system(cmd.c_str());
  const std::string out = slurp(o), err = slurp(e);
  INFO("ffd " << args);
  INFO("stderr: " << err);
  INFO("stdout: " << out.substr(0, 400));

  // Terminated normally (a signal is a crash), with the manifest's code.
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) < 128);  // the shell reports a child killed by a signal as 128 + signal
  CHECK(WEXITSTATUS(status) == c.at("exit").get<int>());
  // Exactly one line on stderr: no stack trace, no library warnings.
  CHECK(!err.empty());
  CHECK(err.find('\n') == err.size() - 1);
  // It names the file, the problem and where.
  CHECK(err.find(file.string()) != std::string::npos);
  for (const auto& want : c.at("expect")) CHECK_THAT(err, Catch::Contains(want.get<std::string>()));
  // No partial results on stdout, no output (or temporary) file, the input unchanged.
  if (!c.value("stdout_allowed", false)) CHECK(out.empty());
  CHECK(listing(out_dir).empty());
  CHECK(listing(k.in) == inputs_before);
  CHECK(slurp(file) == before);
}

/// Runs every case whose category is in `categories` (empty: all), each in its own section.
void run_categories(const std::set<std::string>& categories) {
  const Corpus& k = corpus();
  std::size_t n = 0;
  for (std::size_t i = 0; i < k.cases.size(); ++i) {
    const auto& c = k.cases[i];
    if (!categories.count(c.at("category").get<std::string>())) continue;
    ++n;
    DYNAMIC_SECTION(c.at("file").get<std::string>() << " [" << c.at("command").get<std::string>() << "]") { run_case(i, c); }
  }
  CHECK(n > 0);
}

}  // namespace

TEST_CASE("bad_input: the corpus has at least 50 committed files and every one is in the manifest", "[cli][bad_input]") {
  const Corpus& k = corpus();
  std::set<std::string> listed;
  for (const auto& c : k.cases) {
    listed.insert(c.at("file").get<std::string>());
    INFO(c.at("file").get<std::string>());
    CHECK(kCategories.count(c.at("category").get<std::string>()) == 1);
  }
  std::size_t committed = 0;
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || name == "manifest.json" || name == "make_bad.py") continue;
    ++committed;
    INFO(name);
    CHECK(listed.count(name) == 1);
    CHECK(fs::file_size(e.path()) < 200000);
  }
  CHECK(committed >= 50);
}

TEST_CASE("bad_input: the valid fixtures the cases refer to are accepted", "[cli][bad_input]") {
  // Otherwise a refusal could come from a broken fixture rather than from the bad file.
  const Corpus& k = corpus();
  const fs::path good = k.in / "good", out = k.scratch / "good-out";
  fs::create_directories(out);
  const std::vector<std::string> commands = {
      "mass " + q(good / "cube.off"),
      "mass " + q(good / "cube_crlf.stl"),
      "mass " + q(good / "cube_colours.off"),
      "mass " + q(good / "cube.ply"),
      "mass " + q(good / "cube_bin.ply"),
      "check " + q(good / "stack.json") + " --solid " + q(good / "cube.off"),
      "map " + q(good / "stack.json") + " " + q(good / "points.txt"),
      "classify " + q(good / "cube.off") + " " + q(good / "points.txt"),
      "warp " + q(good / "cube.off") + " " + q(out / "cube.stl") + " --stack " + q(good / "stack.json"),
      "convert " + q(good / "cube.off") + " " + q(out / "cube.vdb") + " --voxel 0.05",
  };
  for (const std::string& args : commands) {
    INFO("ffd " << args);
    CHECK(std::system((kFfd + " " + args + " > /dev/null 2>&1 < /dev/null").c_str()) == 0);
  }
  CHECK(fs::exists(out / "cube.stl"));
  CHECK(fs::exists(out / "cube.vdb"));
}

TEST_CASE("bad_input: malformed STL files are refused with the triangle or line named", "[cli][bad_input]") {
  run_categories({"stl"});
}

TEST_CASE("bad_input: malformed OFF and OBJ files are refused with the line named", "[cli][bad_input]") {
  run_categories({"off", "obj"});
}

TEST_CASE("bad_input: malformed PLY and 3MF files and empty files are refused", "[cli][bad_input]") {
  run_categories({"ply", "3mf", "empty"});
}

TEST_CASE("bad_input: malformed AMF files are refused with the line, the object and the element named", "[cli][bad_input]") {
  run_categories({"amf"});
}

TEST_CASE("bad_input: content that is no mesh format is refused saying what it looks like, whatever the extension",
          "[cli][bad_input]") {
  run_categories({"sniff"});
}

TEST_CASE("bad_input: open, non-manifold and zero-area meshes are refused as solids", "[cli][bad_input]") {
  run_categories({"open", "nonmanifold", "zeroarea"});
}

TEST_CASE("bad_input: malformed stacks and points files are refused with the field or line named", "[cli][bad_input]") {
  run_categories({"stack", "stackguard", "points"});
}

TEST_CASE("bad_input: folding and too small global stacks give exit 3 with nothing written", "[cli][bad_input]") {
  run_categories({"stackresult"});
}

TEST_CASE("bad_input: malformed implicit solids, non-level-set VDB files and the voxel budget", "[cli][bad_input]") {
  run_categories({"implicit", "implicitguard", "vdb", "voxelguard"});
}
