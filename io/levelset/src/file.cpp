// .vdb files through openvdb::io::File; OpenVDB's exceptions are translated into IoError / ParseError here.
#include "ffd/io/levelset/file.hpp"

#include "ffd/io/core/atomic_file.hpp"
#include "ffd/io/core/errors.hpp"
#include "ffd/solids/levelset/grid.hpp"
#include "header.hpp"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>

#include <filesystem>
#include <fstream>
#include <new>

namespace ffd::io {
namespace {

std::string class_name(const openvdb::GridBase& g) {
  switch (g.getGridClass()) {
    case openvdb::GRID_LEVEL_SET: return "level set";
    case openvdb::GRID_FOG_VOLUME: return "fog volume";
    case openvdb::GRID_STAGGERED: return "staggered";
    default: return "unknown class";
  }
}

std::string describe(const std::vector<VdbGridInfo>& grids) {
  if (grids.empty()) return "the file holds no grids";
  std::string s = "the file holds ";
  for (std::size_t i = 0; i < grids.size(); ++i) {
    if (i) s += ", ";
    s += "'" + grids[i].name + "' (" + grids[i].type + ", " + grids[i].grid_class + ")";
  }
  return s;
}

openvdb::io::File open_file(const std::string& path) {
  solids::ensure_openvdb_initialized();
  if (!std::filesystem::exists(path)) throw IoError(path, path + ": cannot read: no such file");
  detail::check_vdb_structure(path);  // lengths and offsets before OpenVDB allocates by them
  openvdb::io::File file(path);
  try {
    file.open(false);
  } catch (const openvdb::IoError& e) {
    throw ParseError(path, std::string("not a readable VDB file (") + e.what() + ")");
  } catch (const openvdb::Exception& e) {
    throw ParseError(path, std::string("not a readable VDB file (") + e.what() + ")");
  }
  return file;
}

std::vector<VdbGridInfo> infos(openvdb::io::File& file) {
  std::vector<VdbGridInfo> out;
  const openvdb::GridPtrVecPtr metas = file.readAllGridMetadata();
  for (const auto& g : *metas) out.push_back({g->getName(), g->valueType(), class_name(*g)});
  return out;
}

}  // namespace

std::vector<VdbGridInfo> list_vdb_grids(const std::string& path) {
  openvdb::io::File file = open_file(path);
  try {
    auto r = infos(file);
    file.close();
    return r;
  } catch (const openvdb::Exception& e) {
    throw ParseError(path, std::string("cannot read the grid list (") + e.what() + ")");
  }
}

std::unique_ptr<solids::VdbSolid> read_vdb(const std::string& path, const std::string& grid_name) {
  openvdb::io::File file = open_file(path);
  try {
    const std::vector<VdbGridInfo> grids = infos(file);
    std::string chosen;
    if (!grid_name.empty()) {
      const auto it = std::find_if(grids.begin(), grids.end(), [&](const VdbGridInfo& g) { return g.name == grid_name; });
      if (it == grids.end()) throw ParseError(path, "no grid named '" + grid_name + "'; " + describe(grids));
      if (it->type != "float")
        throw ParseError(path, "grid '" + grid_name + "' holds " + it->type + " values, not a float level set");
      if (it->grid_class != "level set")
        throw ParseError(path, "grid '" + grid_name + "' is a " + it->grid_class +
                                   ", not a level set (a narrow-band signed distance field)");
      chosen = grid_name;
    } else {
      std::size_t candidates = 0;
      for (const auto& g : grids)
        if (g.type == "float" && g.grid_class == "level set") {
          if (chosen.empty()) chosen = g.name;
          ++candidates;
        }
      if (chosen.empty()) throw ParseError(path, "no float level-set grid; " + describe(grids));
      if (candidates > 1) {
        // The file's grid table is keyed by name, so "first" needs the stream order: read the grids in turn.
        // Without delayLoad = false, Stream copies the input to a temporary file and lists the grids through
        // io::File again, by name (it picked "big" before "small").
        file.close();
        std::ifstream in(path, std::ios::binary);
        openvdb::io::Stream stream(in, /*delayLoad=*/false);
        const openvdb::GridPtrVecPtr all = stream.getGrids();
        for (const auto& g : all ? *all : openvdb::GridPtrVec()) {
          if (!g || !g->isType<openvdb::FloatGrid>()) continue;
          auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
          if (fg && fg->getGridClass() == openvdb::GRID_LEVEL_SET) {
            try {
              return solids::make_vdb_solid(fg);
            } catch (const kernel::InvalidArgument& e) {
              throw ParseError(path, e.what());
            }
          }
        }
        throw ParseError(path, "no float level-set grid; " + describe(grids));
      }
    }
    openvdb::GridBase::Ptr base = file.readGrid(chosen);
    file.close();
    openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid) throw ParseError(path, "grid '" + chosen + "' is not a float grid");
    try {
      return solids::make_vdb_solid(grid);
    } catch (const kernel::InvalidArgument& e) {
      throw ParseError(path, e.what());
    }
  } catch (const openvdb::Exception& e) {
    throw ParseError(path, std::string("cannot read the level set: the file is truncated or corrupt (") + e.what() + ")");
  } catch (const std::bad_alloc&) {
    // A damaged node count or buffer size in the tree data makes OpenVDB ask for absurd amounts (seen by
    // damaging single bytes of a 80 kB file); a genuine file too large for the machine lands here too.
    throw ParseError(path, "cannot read the level set: it asks for more memory than is available (the tree data is "
                           "corrupt, or the file is too large for this machine)");
  }
}

void write_vdb(const std::string& path, const solids::VdbSolid& solid, const std::string& grid_name) {
  solids::ensure_openvdb_initialized();
  const openvdb::FloatGrid& g = solids::vdb_grid(solid);
  // A shallow copy shares the tree (read only here); its metadata is its own to rename.
  openvdb::FloatGrid::Ptr copy = openvdb::ConstPtrCast<openvdb::FloatGrid>(g.copy());
  copy->setName(grid_name.empty() ? (g.getName().empty() ? std::string("level_set") : g.getName()) : grid_name);
  copy->setGridClass(openvdb::GRID_LEVEL_SET);
  write_path_atomically(path, [&](const std::string& tmp) {
    try {
      openvdb::io::File file(tmp);
      openvdb::GridPtrVec grids{copy};
      file.write(grids);
      file.close();
    } catch (const openvdb::Exception& e) {
      throw IoError(path, path + ": cannot write: " + e.what());
    }
  });
}

std::unique_ptr<solids::Solid> load_vdb_solid(const std::string& path, const SolidLoadOptions& options) {
  return read_vdb(path, options.grid_name);
}

}  // namespace ffd::io
