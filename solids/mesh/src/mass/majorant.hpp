// Majorant polynomials in h (coefficients >= 0) for the derivative bounds that choose the exact path's rule
// degrees (ffd/solids/mesh/mass.hpp, docs/design.md §5). Private to solids/mesh/src/mass/; pure functions.
#pragma once

#include <vector>

namespace ffd::solids::detail::mass {

using Poly1 = std::vector<double>;

/// The product a b.
Poly1 conv(const Poly1& a, const Poly1& b);
/// a += b (coefficient-wise, a grown as needed).
void add_to(Poly1& a, const Poly1& b);
/// a = max(a, b) coefficient-wise.
void max_to(Poly1& a, const Poly1& b);
/// sum_{k>p} a_k h^k.
double tail(const Poly1& a, int p, double h);
/// Largest h in (0, 1] with tail(a, p, h) <= target (inf when it holds at h = 1).
double threshold(const Poly1& a, int p, double target);
/// n!
double factorial(int n);
/// d! / (d-a)!
double falling(int d, int a);

}  // namespace ffd::solids::detail::mass
