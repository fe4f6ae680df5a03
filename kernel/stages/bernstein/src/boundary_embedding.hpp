// Injectivity of a global Bernstein stage from its boundary (docs/certificates.md, "boundary embedding").
//
// If det J > 0 on the closed box B = [0,1]^3 and F restricted to the boundary ∂B is injective (the image of
// ∂B is an embedded surface), then F is injective on B: F is a local homeomorphism, every preimage of a point
// inside the image surface counts +1 towards the degree, and the degree is 1 there. The six faces of the box
// are Bernstein patches whose control nets are the lattice's outer layers; this file proves that no two
// distinct boundary points share an image by subdividing pairs of sub-patches:
//   - a pair whose control-net hulls are disjoint (separating axis, rounding-padded) cannot meet;
//   - a pair inside one small convex sub-box C of B on which F is injective cannot meet at distinct points.
//     F is injective on C when ||D(x) - A|| ||A^-1|| < 1 for all x in C, with D = [F_s F_t F_u] and A = D at
//     C's centre; ||D(x) - A|| is bounded by the second derivatives' Bernstein coefficients;
//   - otherwise the larger patch is halved; a pair of small, separated patches whose hulls still overlap is
//     handed to a Gauss-Newton search for two boundary points with one image (a witness of non-injectivity).
// A budget (pairs examined, subdivision depth) ends in `undecided`, never in a guess.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <functional>
#include <string>

namespace ffd::kernel::detail {

enum class EmbeddingVerdict { Embedded, Collision, Undecided };

struct EmbeddingOptions {
  /// Sub-patch pairs examined before answering undecided.
  long max_pairs = 1'000'000;
  /// Halvings of one face patch along one path.
  int max_depth = 30;
  /// Gauss-Newton witness searches before giving up on finding a collision.
  int max_witness_searches = 4000;
  /// Progress: called on the calling thread every 256 pairs with the larger of the share of the work settled and
  /// the fraction of max_pairs spent; it may throw (Cancelled) to stop. Empty: none.
  std::function<void(double)> progress;
};

struct EmbeddingResult {
  EmbeddingVerdict verdict = EmbeddingVerdict::Undecided;
  long pairs_examined = 0;
  long patches = 0;
  double seconds = 0.0;
  /// For Collision: two distinct boundary points (stu) with the same image.
  Vec3 witness_a = Vec3::Zero(), witness_b = Vec3::Zero();
  /// For Undecided: which budget ran out.
  std::string detail;
};

/// Decides whether the image of the box's boundary under `lattice` is embedded. Precondition for the
/// injectivity conclusion (checked by the caller): det J > 0 proven on the closed box.
/// Pure function of the lattice; safe to call from several threads at once.
EmbeddingResult certify_boundary_embedding(const BernsteinLattice& lattice, const EmbeddingOptions& options = {});

}  // namespace ffd::kernel::detail
