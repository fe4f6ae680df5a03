// det J of a Bernstein lattice as an exact Bernstein polynomial, with the columns of the Jacobian allowed to come
// from different lattices of one frame and degree: det [Fs(a) Ft(b) Fu(c)] / det M. With a = b = c it is the
// lattice's own det J (BernsteinLattice::det_jacobian_polynomial); mixed, it gives the blossom of det J along a
// straight path of control nets, the Bernstein coefficients in the path parameter of the path certificate
// (edit.hpp, docs/certificates.md). Private to kernel/stages/bernstein/src/; pure functions.
#pragma once

#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <array>

namespace ffd::kernel::detail {

/// det [Fs(a) Ft(b) Fu(c)] / det M over [0,1]^3, degree (3l-1, 3m-1, 3n-1). `abs_poly` (may be null) receives the
/// same computation on absolute values, the rounding companion of BernsteinLattice::det_jacobian_abs_polynomial.
/// Throws InvalidArgument when the lattices differ in frame or degree.
BernsteinPoly3 mixed_det_jacobian_polynomial(const BernsteinLattice& a, const BernsteinLattice& b,
                                             const BernsteinLattice& c, BernsteinPoly3* abs_poly);

/// The four Bernstein coefficients in the path parameter of det J along P(t) = (1 - t) a + t b, t in [0, 1]:
/// b[0] = det[a a a], b[1] = (det[b a a] + det[a b a] + det[a a b]) / 3, b[2] likewise with two b's, b[3] = det[b b b]
/// (det[x y z] = mixed_det_jacobian_polynomial(x, y, z)), and their rounding companions in abs. The four cross
/// products Ft(x) × Fu(y) are shared by the eight determinants.
void path_det_blossom(const BernsteinLattice& a, const BernsteinLattice& b, std::array<BernsteinPoly3, 4>& out,
                      std::array<BernsteinPoly3, 4>& abs);

}  // namespace ffd::kernel::detail
