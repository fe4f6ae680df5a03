// .vdb files: write/read round trip, the first float level set or a named grid, refusal of fog volumes and of
// missing grids with messages that say what the file holds, and load_vdb_solid through the SOLID loader.
#include "ffd/io/core/errors.hpp"
#include "ffd/io/levelset/file.hpp"
#include "ffd/solids/levelset/grid.hpp"

#include <catch2/catch.hpp>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <fstream>
#include <iterator>

using ffd::io::ParseError;
using ffd::kernel::Vec3;

namespace {

std::string tmp_dir() {
  const std::string dir = std::string(FFD_BINARY_DIR) + "/test-volume-tmp";
  std::filesystem::create_directories(dir);
  return dir;
}

openvdb::FloatGrid::Ptr sphere_grid(const std::string& name, float radius) {
  ffd::solids::ensure_openvdb_initialized();
  auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, openvdb::Vec3f(0, 0, 0), 0.1f);
  g->setName(name);
  return g;
}

void write_grids(const std::string& path, openvdb::GridPtrVec grids) {
  openvdb::io::File f(path);
  f.write(grids);
  f.close();
}

/// io::File stores grids by name; a stream keeps the order given (as other writers may).
void stream_grids(const std::string& path, const openvdb::GridPtrVec& grids) {
  std::ofstream out(path, std::ios::binary);
  openvdb::io::Stream(out).write(grids);
}

}  // namespace

TEST_CASE("vdb file: write then read gives the same grid", "[solids][vdb][io]") {
  const std::string path = tmp_dir() + "/round.vdb";
  const auto solid = ffd::solids::make_vdb_solid(sphere_grid("ball", 1.0f));
  ffd::io::write_vdb(path, *solid);
  const auto back = ffd::io::read_vdb(path);
  CHECK(back->grid_name() == "ball");
  CHECK(back->voxel_size() == Approx(0.1));
  CHECK(back->active_voxels() == solid->active_voxels());
  auto acc = ffd::solids::vdb_grid(*back).getConstAccessor();
  for (auto it = ffd::solids::vdb_grid(*solid).cbeginValueOn(); it; ++it) REQUIRE(acc.getValue(it.getCoord()) == *it);
  // Through the SOLID loader as well.
  ffd::io::SolidLoadOptions o;
  CHECK(ffd::io::load_vdb_solid(path, o)->kind() == "vdb");
}

TEST_CASE("vdb file: the first float level set is taken or the one named and others are refused", "[solids][vdb][io]") {
  const std::string path = tmp_dir() + "/mixed.vdb";
  auto fog = sphere_grid("density", 1.0f);
  fog->setGridClass(openvdb::GRID_FOG_VOLUME);
  auto vec = openvdb::Vec3SGrid::create();
  vec->setName("velocity");
  stream_grids(path, {fog, vec, sphere_grid("small", 0.5f), sphere_grid("large", 1.5f)});

  // "First" is the order in the file, not the name order of OpenVDB's grid table.
  CHECK(ffd::io::read_vdb(path)->grid_name() == "small");
  CHECK(ffd::io::read_vdb(path, "large")->grid_name() == "large");
  CHECK_THROWS_WITH(ffd::io::read_vdb(path, "density"), Catch::Contains("'density' is a fog volume, not a level set"));
  CHECK_THROWS_WITH(ffd::io::read_vdb(path, "velocity"), Catch::Contains("holds vec3s values"));
  CHECK_THROWS_WITH(ffd::io::read_vdb(path, "nope"), Catch::Contains("no grid named 'nope'") && Catch::Contains("'large'"));

  const std::string fog_only = tmp_dir() + "/fog.vdb";
  write_grids(fog_only, {fog});
  CHECK_THROWS_AS(ffd::io::read_vdb(fog_only), ParseError);
  CHECK_THROWS_WITH(ffd::io::read_vdb(fog_only), Catch::Contains("no float level-set grid") && Catch::Contains("fog volume"));
}

TEST_CASE("vdb file: a file that is not a VDB and a missing file are refused", "[solids][vdb][io]") {
  const std::string path = tmp_dir() + "/garbage.vdb";
  {
    std::ofstream out(path);
    out << "this is not a vdb file\n";
  }
  CHECK_THROWS_AS(ffd::io::read_vdb(path), ParseError);
  CHECK_THROWS_WITH(ffd::io::read_vdb(path), Catch::Contains(path));
  CHECK_THROWS_AS(ffd::io::read_vdb(tmp_dir() + "/missing.vdb"), ffd::io::IoError);
}

TEST_CASE("vdb file: a damaged length, count or offset in the container is refused before OpenVDB allocates by it",
          "[solids][vdb][io][reliability]") {
  // A flipped byte in a metadata or name length made OpenVDB allocate and copy gigabytes for minutes; a zeroed
  // version byte made it misread the file as an older layout. Every single-byte damage to the container part of
  // a file (header, file metadata, grid descriptor, grid metadata: the first bytes) must now give either a grid
  // or a ParseError naming the file.
  const std::string good = tmp_dir() + "/container.vdb";
  const std::string bad = tmp_dir() + "/container_damaged.vdb";
  ffd::solids::ensure_openvdb_initialized();
  auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0, 0, 0), 0.25f);
  grid->setName("ball");
  ffd::io::write_vdb(good, *ffd::solids::make_vdb_solid(grid));
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 600);

  std::size_t refused = 0, read = 0;
  for (std::size_t at = 0; at < 600; ++at) {
    for (const unsigned char v : {0x00, 0xff}) {
      if (static_cast<unsigned char>(bytes[at]) == v) continue;
      std::string damaged = bytes;
      damaged[at] = static_cast<char>(v);
      {
        std::ofstream out(bad, std::ios::binary | std::ios::trunc);
        out << damaged;
      }
      try {
        (void)ffd::io::read_vdb(bad);
        ++read;
      } catch (const ParseError& e) {
        INFO("byte " << at << " set to " << int(v) << ": " << e.what());
        CHECK(std::string(e.what()).find(bad) == 0);
        ++refused;
      }
    }
  }
  INFO(refused << " refused, " << read << " read");
  CHECK(refused > 100);

  // The three kinds the structural check itself names.
  auto damage = [&](std::size_t at, unsigned char v) {
    std::string d = bytes;
    d[at] = static_cast<char>(v);
    std::ofstream out(bad, std::ios::binary | std::ios::trunc);
    out << d;
  };
  damage(8, 0x00);  // file format version 224 -> 0
  CHECK_THROWS_WITH(ffd::io::read_vdb(bad), Catch::Contains("file format version 0 at byte 8"));
  damage(60, 0xff);  // file metadata count
  CHECK_THROWS_WITH(ffd::io::read_vdb(bad), Catch::Contains("file metadata at byte 57 declares"));
  damage(68, 0xff);  // the grid name's length
  CHECK_THROWS_WITH(ffd::io::read_vdb(bad), Catch::Contains("grid 0 name at byte 65 declares 4278190084 bytes"));
#if !defined(__SANITIZE_ADDRESS__)  // ASan aborts on an absurd allocation instead of throwing std::bad_alloc
  // Inside the tree data (not checked structurally): this byte makes OpenVDB ask for an absurd allocation.
  damage(57438, 0x55);
  try {
    (void)ffd::io::read_vdb(bad);
  } catch (const ParseError& e) {
    CHECK(std::string(e.what()).find(bad) == 0);
  }
#endif
}
