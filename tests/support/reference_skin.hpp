// Naive reference skinning with a lattice weight field (docs/stack-format.md "skin"), written from the formulas and
// independently of kernel/stages/skin: the weights by the literal triple sum of reference_ffd's Bernstein
// polynomials at the clamped local coordinates (the reference's own M^-1), each bone's motion by Eigen's AngleAxis,
// LBS as the weighted sum of the motions, DQS as Kavan et al.'s normalised blend of Eigen unit quaternions (each
// sign-aligned with bone 0's). Only the stage's data (bones, frame, degree, values) is taken from the kernel.
#pragma once

#include "ffd/kernel/stages/skin/skin_lattice.hpp"

#include <Eigen/Core>

#include <vector>

namespace ffd::test {

/// The field's weights at x (one per bone), from the given values divided by their row sums.
std::vector<double> reference_skin_weights(const kernel::SkinLatticeStage& stage, const Eigen::Vector3d& x);
/// The skinned point.
Eigen::Vector3d reference_skin_map(const kernel::SkinLatticeStage& stage, const Eigen::Vector3d& x);

}  // namespace ffd::test
