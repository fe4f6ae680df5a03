// Access to the OpenVDB grid behind a VdbSolid, for the few translation units that work on grids directly
// (file IO, rendering, tests). Including this header pulls in OpenVDB; link OpenVDB::openvdb.
#pragma once

#include "ffd/solids/levelset/solid.hpp"

#include <openvdb/openvdb.h>

#include <memory>
#include <utility>

namespace ffd::solids {
namespace detail {

struct VdbGridHolder {
  openvdb::FloatGrid::ConstPtr grid;
};

/// The one door to a VdbSolid's grid (its constructor and holder are private, so the public header names no
/// detail type): make_vdb_solid and vdb_grid go through here.
struct VdbSolidAccess {
  static const VdbGridHolder& holder(const VdbSolid& s) { return *s.grid_; }
  static std::unique_ptr<VdbSolid> make(std::shared_ptr<const VdbGridHolder> grid) {
    return std::unique_ptr<VdbSolid>(new VdbSolid(std::move(grid)));
  }
};

}  // namespace detail

/// Calls openvdb::initialize() once (thread-safe).
void ensure_openvdb_initialized();

/// Wraps a float grid as a solid. Throws kernel::InvalidArgument (naming the grid) when it is not a level set
/// (grid class not GRID_LEVEL_SET), has a non-uniform or non-linear transform, or a non-positive background.
std::unique_ptr<VdbSolid> make_vdb_solid(openvdb::FloatGrid::ConstPtr grid);

/// The grid of a solid.
inline const openvdb::FloatGrid& vdb_grid(const VdbSolid& s) { return *detail::VdbSolidAccess::holder(s).grid; }

}  // namespace ffd::solids
