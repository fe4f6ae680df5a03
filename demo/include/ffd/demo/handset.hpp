// The telephone handset of Sederberg & Parry 1986, Figures 14–16: an implicit rounded bar, a local FFD that
// draws the mouthpiece, a second local FFD that forms the earphone (both keep two rest layers on every face, so
// they join the untouched bar with C1 continuity), and a global FFD that bends the whole handset slightly (the
// bar lies strictly inside its box). Units: millimetres. Used by `ffd demo` and its tests.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/kernel/stack.hpp"
#include "ffd/solids/implicit/solid.hpp"

namespace ffd::demo {

using solids::ImplicitShape;

struct Handset {
  /// The rounded bar: 180 x 28 x 18 mm, edge radius 6 mm, centred at the origin, long axis x; the face side
  /// (where mouthpiece and earphone bulge out) is -z.
  ImplicitShape bar;
  /// Stages in order: "mouthpiece" (local, C1), "earphone" (local, C1), "bend" (global).
  kernel::DeformationStack stack;
};

/// The handset's bar and its three-stage stack.
Handset telephone_handset();

/// The lattice of stage i of a stack whose stages are Bernstein stages (throws kernel::InvalidArgument otherwise).
const kernel::BernsteinLattice& stage_lattice(const kernel::DeformationStack& stack, std::size_t i);

}  // namespace ffd::demo
