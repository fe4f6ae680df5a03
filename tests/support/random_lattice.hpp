// Random and constructed lattices for tests and benchmarks: general frames (rotated, sheared, scaled),
// random control-point displacements measured in lattice cells, local lattices that keep rest layers on
// chosen faces, affine lattices, a lattice constructed to fold, and a global lattice bent so that its image
// overlaps itself (with two known preimages of one point). All randomness comes from a caller's seeded
// std::mt19937_64, so every failure is reproducible from the seed a test prints.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <Eigen/Core>

#include <array>
#include <random>

namespace ffd::test {

using Rng = std::mt19937_64;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Uniform double in [lo, hi).
double uniform(Rng& rng, double lo, double hi);
/// Uniform int in [lo, hi].
int uniform_int(Rng& rng, int lo, int hi);

/// Uniform random rotation (normalised Gaussian quaternion).
Mat3 random_rotation(Rng& rng);

struct RandomFrameOptions {
  /// Edge lengths before shearing, world units.
  double min_edge = 0.5;
  double max_edge = 3.0;
  /// Off-diagonal entries of the unit upper-triangular shear, uniform in [-max_shear, max_shear].
  double max_shear = 0.5;
  /// Origin uniform in [-origin_extent, origin_extent]^3, world units.
  double origin_extent = 5.0;
};

/// A general frame: axes = R * Shear * diag(edges), origin random. det(axes) = product of edges > 0.
kernel::Frame random_frame(Rng& rng, const RandomFrameOptions& options = {});

/// Degrees uniform in [lo, hi] per direction.
kernel::Degree random_degree(Rng& rng, int lo, int hi);

/// Uniform point of the unit cube (stu).
Vec3 random_stu(Rng& rng);
/// Uniform point of the frame's box, world units.
Vec3 random_point_in_box(Rng& rng, const kernel::Frame& frame);
/// A point outside the closed box: stu with at least one coordinate in [-margin, -gap] or [1+gap, 1+margin].
Vec3 random_point_outside_box(Rng& rng, const kernel::Frame& frame, double gap = 1e-3, double margin = 0.5);

/// Rest layers per face in the order S0, S1, T0, T1, U0, U1 (as kernel::Face).
using FaceLayers = std::array<int, 6>;
inline FaceLayers uniform_layers(int r) { return {r, r, r, r, r, r}; }

/// Lattice whose control points P_ijk with i in [L[S0], l - L[S1]], j in [L[T0], m - L[T1]],
/// k in [L[U0], n - L[U1]] are displaced from rest by M diag(1/l,1/m,1/n) r_ijk with r_ijk uniform in
/// [-fraction, fraction]^3 (fraction of a cell along each axis); all other points stay at rest, so face f
/// keeps exactly layers[f] rest layers when the index ranges are non-empty (see rest_layers_feasible).
kernel::BernsteinLattice displaced_lattice(Rng& rng, const kernel::Frame& frame, const kernel::Degree& degree,
                                           double fraction, const FaceLayers& layers);
/// True when layers[lo] + layers[hi] <= degree in each direction (some control point moves in every layer
/// the rule above calls interior).
bool rest_layers_feasible(const kernel::Degree& degree, const FaceLayers& layers);

/// Every control point displaced (a global lattice: the boundary moves).
kernel::BernsteinLattice random_global_lattice(Rng& rng, const kernel::Frame& frame, const kernel::Degree& degree,
                                               double fraction);

/// The lattice with P_ijk = A P0_ijk + b: inside the box it is exactly the affine map x -> A x + b.
kernel::BernsteinLattice affine_lattice(const kernel::Frame& frame, const kernel::Degree& degree, const Mat3& A,
                                        const Vec3& b);

/// A local lattice (one rest layer on every face) folded on purpose: the control points with
/// i in [i_lo, i_hi] (1 <= i_lo <= i_hi <= l-1) and 1 <= j <= m-1, 1 <= k <= n-1 are translated by
/// `push_cells` cells (push_cells / l of the box) along S. With g = sum_{i=i_lo}^{i_hi} B_i^l and
/// W_d(t) = 1 - (1-t)^d - t^d, the map is X0 + M (s + (push/l) g(s) W_m(t) W_n(u), t, u), so in closed form
/// det J = 1 + (push/l) g'(s) W_m(t) W_n(u): negative, for a large push, in front of the pushed block.
struct FoldedLattice {
  kernel::BernsteinLattice lattice;
  int i_lo = 1;
  int i_hi = 1;
  double push_cells = 0.0;
  /// det J at stu by the closed form above (any frame: det J is invariant under the frame's similarity).
  double closed_form_det(const Vec3& stu) const;
};
FoldedLattice folded_lattice(const kernel::Frame& frame, const kernel::Degree& degree, int i_lo, int i_hi,
                             double push_cells);

/// A global lattice of degree (3,1,1): a thin bar whose centreline is bent into a self-crossing cubic
/// (a loop), so the image overlaps itself while det J stays positive. `image` has the two preimages
/// `preimage_a` and `preimage_b` (world points on the centre plane t = 1/2, u = 1/2 of the bar).
struct OverlappingBar {
  kernel::BernsteinLattice lattice;
  Vec3 preimage_a = Vec3::Zero();
  Vec3 preimage_b = Vec3::Zero();
  Vec3 image = Vec3::Zero();
};
OverlappingBar overlapping_bar();

}  // namespace ffd::test
