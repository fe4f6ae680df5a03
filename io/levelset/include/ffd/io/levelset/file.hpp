// Level-set files (docs/design.md §6): .vdb through OpenVDB's IO. A reader takes the first float level-set grid, or
// the grid named in the options; a grid that is not a level set (a fog volume, a vector grid) is refused with a
// message naming it and saying what it is. Writes are atomic.
#pragma once

#include "ffd/io/core/solid_options.hpp"
#include "ffd/solids/levelset/solid.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ffd::io {

/// One grid of a file, as listed for messages.
struct VdbGridInfo {
  std::string name;
  std::string type;   ///< "float", "vec3s", ...
  std::string grid_class;  ///< "level set", "fog volume", "unknown", ...
};

/// The grids in a file. Throws IoError / ParseError (not a VDB file).
std::vector<VdbGridInfo> list_vdb_grids(const std::string& path);

/// Reads a level set: the grid named `grid_name`, or the first float level-set grid when it is empty. Throws
/// IoError when the file cannot be read, ParseError naming the file when it is not a VDB file, holds no such grid
/// (the message lists what it holds) or the grid is not a float level set.
std::unique_ptr<solids::VdbSolid> read_vdb(const std::string& path, const std::string& grid_name = {});

/// Writes the level set (grid name `grid_name`, or the solid's own when empty) atomically. Throws IoError.
void write_vdb(const std::string& path, const solids::VdbSolid& solid, const std::string& grid_name = {});

/// The level set (options.grid_name) as a Solid (for load_solid, io/solid): throws as read_vdb.
std::unique_ptr<solids::Solid> load_vdb_solid(const std::string& path, const SolidLoadOptions& options);

}  // namespace ffd::io
