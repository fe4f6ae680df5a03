// .vdb files: write/read round trip, the first float level set or a named grid, refusal of fog volumes and of
// missing grids with messages that say what the file holds, and load_vdb_solid through the SOLID loader.
#include "ffd/io/errors.hpp"
#include "ffd/io/vdb_file.hpp"
#include "ffd/solids/vdb_grid.hpp"

#include <catch2/catch.hpp>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <filesystem>
#include <fstream>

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
