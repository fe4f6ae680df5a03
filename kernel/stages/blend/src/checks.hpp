// The argument checks shared by the blend stage and the weight-box certificate (blend.hpp): the messages name the
// shape (from 0) and the entry. Private to kernel/stages/blend/src/.
#pragma once

#include "ffd/kernel/stages/blend/blend.hpp"

#include <string>
#include <vector>

namespace ffd::kernel::detail {

/// Throws InvalidArgument when a shape's displacement count is not base.num_control_points() or a value is not finite.
void check_blend_shapes(const BernsteinLattice& base, const std::vector<BlendShape>& shapes);
/// Throws InvalidArgument when `box` has not one interval per shape, a bound is not finite or lo > hi.
void check_weight_box(const std::vector<WeightInterval>& box, std::size_t shapes);
/// Throws InvalidArgument when `w` has not one weight per shape or a weight is not finite.
void check_weights(const std::vector<double>& w, std::size_t shapes);

}  // namespace ffd::kernel::detail
