// The handset of Sederberg & Parry's Figures 14–16 (see ffd/demo/handset.hpp).
//
// Local lattices have degree 6 in every direction: control planes 0,1 and 5,6 stay at rest on every face (two
// rest layers: C1 with the identity outside), planes 2..4 move. Each box reaches past its end of the bar and is
// centred on it in z; the face-side planes move down much more than the upper ones, so the bottom of the bar
// bulges into a cup while its top barely droops (the certificate proves det J > 0 by subdivision: the control
// net itself is not ordered there). The global lattice has degree (3,1,1): its two inner control planes along
// the bar are raised, a cubic bow of the centre line.
#include "ffd/demo/handset.hpp"

#include <string>

namespace ffd::demo {
namespace {

using kernel::BernsteinLattice;
using kernel::BernsteinStage;
using kernel::Frame;
using kernel::Vec3;

/// A degree-6 local lattice on [lo, hi] whose inner control points (indices 2..4 in each direction) are moved by
/// move(fx, fy, k) with fx, fy in {-1, 0, 1} the point's place across the movable block in x and y.
template <class Move>
BernsteinLattice local_lattice(const Vec3& lo, const Vec3& hi, const Move& move) {
  BernsteinLattice L(Frame::axis_aligned(lo, hi), {6, 6, 6});
  for (int i = 2; i <= 4; ++i)
    for (int j = 2; j <= 4; ++j)
      for (int k = 2; k <= 4; ++k) L.set_control_point(i, j, k, L.rest_position(i, j, k) + move(i - 3, j - 3, k));
  return L;
}

}  // namespace

Handset telephone_handset() {
  Handset h;
  h.bar = ImplicitShape::rounded_box(Vec3(90.0, 14.0, 9.0), 6.0);

  // Mouthpiece at x = -90: a deep cup on the face side, widened sideways and leaning towards the end.
  BernsteinLattice mouth = local_lattice(Vec3(-125, -34, -45), Vec3(-40, 34, 40), [](int fx, int fy, int k) {
    constexpr double kDown[3] = {-55.0, -25.0, -5.0};  // planes k = 2, 3, 4 (face side first)
    return Vec3(-5.0 * (1 - fx), 12.0 * fy, kDown[k - 2]);
  });
  // Earphone at x = +90: a wider, flatter cup.
  BernsteinLattice ear = local_lattice(Vec3(40, -34, -45), Vec3(125, 34, 40), [](int fx, int fy, int k) {
    constexpr double kDown[3] = {-40.0, -18.0, -4.0};
    return Vec3(6.0 * fx, 16.0 * fy, kDown[k - 2]);
  });
  // Global bend: raise the two inner planes of a (3,1,1) lattice, so the ends curl towards the face side.
  BernsteinLattice bend(Frame::axis_aligned(Vec3(-140, -50, -60), Vec3(140, 50, 40)), {3, 1, 1});
  constexpr double kBow = 14.0;  // mm; the centre line's sag is 3/4 of it
  for (int i = 1; i <= 2; ++i)
    for (int j = 0; j <= 1; ++j)
      for (int k = 0; k <= 1; ++k) bend.set_control_point(i, j, k, bend.rest_position(i, j, k) + Vec3(0, 0, kBow));

  h.stack.push_back(std::make_unique<BernsteinStage>(std::move(mouth), "mouthpiece"));
  h.stack.push_back(std::make_unique<BernsteinStage>(std::move(ear), "earphone"));
  h.stack.push_back(std::make_unique<BernsteinStage>(std::move(bend), "bend"));
  h.stack.set_units("mm");
  return h;
}

const kernel::BernsteinLattice& stage_lattice(const kernel::DeformationStack& stack, std::size_t i) {
  const auto* b = dynamic_cast<const BernsteinStage*>(&stack.stage(i));
  if (!b) throw kernel::InvalidArgument("stage " + std::to_string(i) + " is not a Bernstein lattice");
  return b->lattice();
}

}  // namespace ffd::demo
