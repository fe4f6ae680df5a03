// The public level-set warp: the one contract of operations on deformed solids (ffd/solids/core/validity.hpp,
// docs/design.md §5) in front of the inverse resampling (warp.cpp).
#include "warp_unchecked.hpp"

#include "ffd/solids/core/validity.hpp"

namespace ffd::solids {

VdbWarpResult warp_level_set(const VdbSolid& source, const kernel::DeformationStack& stack,
                             const VdbWarpOptions& options) {
  if (!options.assume_valid) require_certified(stack, source);
  return warp_level_set_unchecked(source, stack, options);
}

}  // namespace ffd::solids
