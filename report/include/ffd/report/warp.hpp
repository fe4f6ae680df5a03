// The warp report: one schema (docs/cli.md "Warp report") for every `ffd warp`, mesh or level set. Common fields
// first (input, output, stack, kind, the exact deformed volume and its estimate, seconds), then the fields of the
// kind ("mesh": triangles, checks, chordal error; "level_set": voxels, the written grid's volume).
#pragma once

#include "ffd/report/json.hpp"

#include "ffd/solids/levelset/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"

#include <string>

namespace ffd::report {

struct WarpFiles {
  std::string input, output, stack, units;
};

Json mesh_warp_json(const WarpFiles& files, const solids::WarpReport& report);

/// `exact`: the true deformed solid's mass properties (from the source through the map); `written`: the written
/// grid's own.
Json level_set_warp_json(const WarpFiles& files, const solids::VdbWarpResult& result, double voxel_size,
                         const solids::MassProperties& exact, const solids::MassProperties& written);

}  // namespace ffd::report
