// det J as a Bernstein polynomial (det_polynomial.hpp).
#include "det_polynomial.hpp"

#include <array>
#include <cmath>

namespace ffd::kernel::detail {
namespace {

using P3 = BernsteinPoly3;

// The three coordinate components of a difference net along `dir`: l * (P_{i+1} - P_i), degree drops by one.
std::array<P3, 3> difference_net(const BernsteinLattice& L, int dir, bool absolute) {
  const Degree& d = L.degree();
  Degree dd = d;
  dd[dir] -= 1;
  std::array<P3, 3> comp{P3(dd), P3(dd), P3(dd)};
  for (int i = 0; i <= dd[0]; ++i)
    for (int j = 0; j <= dd[1]; ++j)
      for (int k = 0; k <= dd[2]; ++k) {
        int n[3] = {i, j, k};
        n[dir] += 1;
        const Vec3 diff = d[dir] * (L.control_point(n[0], n[1], n[2]) - L.control_point(i, j, k));
        for (int c = 0; c < 3; ++c) comp[c](i, j, k) = absolute ? std::abs(diff[c]) : diff[c];
      }
  return comp;
}

P3 add(const P3& a, const P3& b) { return P3::sum(a, b); }
P3 sub(const P3& a, const P3& b) { return P3::sum(a, b.scaled(-1.0)); }

// a · (b × c) of three columns, scaled by `scale`; on absolute values (|a|·(|b|×|c|) with sums) when `absolute`.
P3 det_of(const std::array<P3, 3>& a, const std::array<P3, 3>& b, const std::array<P3, 3>& c, bool absolute,
          double scale) {
  auto cross_c = [&](int p, int q) {
    const P3 x = P3::product(b[p], c[q]);
    const P3 y = P3::product(b[q], c[p]);
    return absolute ? add(x, y) : sub(x, y);
  };
  const P3 c0 = cross_c(1, 2), c1 = cross_c(2, 0), c2 = cross_c(0, 1);
  const P3 r = add(add(P3::product(a[0], c0), P3::product(a[1], c1)), P3::product(a[2], c2));
  return r.scaled(scale);
}

}  // namespace

BernsteinPoly3 mixed_det_jacobian_polynomial(const BernsteinLattice& a, const BernsteinLattice& b,
                                             const BernsteinLattice& c, BernsteinPoly3* abs_poly) {
  for (const BernsteinLattice* o : {&b, &c})
    if (o->degree() != a.degree() || o->frame().origin() != a.frame().origin() || o->frame().axes() != a.frame().axes())
      throw InvalidArgument("mixed_det_jacobian_polynomial: the lattices differ in frame or degree");
  // det [Fs Ft Fu] = Fs · (Ft × Fu); world det = that / det M (M = [S T U]).
  const double inv_det_m = 1.0 / a.frame().det_axes();
  if (abs_poly)
    *abs_poly = det_of(difference_net(a, 0, true), difference_net(b, 1, true), difference_net(c, 2, true), true,
                       std::abs(inv_det_m));
  return det_of(difference_net(a, 0, false), difference_net(b, 1, false), difference_net(c, 2, false), false, inv_det_m);
}

}  // namespace ffd::kernel::detail
