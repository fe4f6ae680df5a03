// The level-set warp without the certificate check: the resampling of solids/levelset/src/warp.cpp. The public
// warp_level_set (warp_certified.cpp) checks the stack first, then calls it. Private to solids/levelset/src/.
#pragma once

#include "ffd/solids/levelset/solid.hpp"

namespace ffd::solids {

/// warp_level_set (ffd/solids/levelset/solid.hpp) without the certify_for check: the caller has certified.
VdbWarpResult warp_level_set_unchecked(const VdbSolid& source, const kernel::DeformationStack& stack,
                                       const VdbWarpOptions& options);

}  // namespace ffd::solids
