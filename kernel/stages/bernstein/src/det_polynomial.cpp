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

using Column = std::array<P3, 3>;

// b × c of two columns; on absolute values (|b| x |c| with sums) when `absolute`.
Column cross_of(const Column& b, const Column& c, bool absolute) {
  auto cross_c = [&](int p, int q) {
    const P3 x = P3::product(b[p], c[q]);
    const P3 y = P3::product(b[q], c[p]);
    return absolute ? add(x, y) : sub(x, y);
  };
  return {cross_c(1, 2), cross_c(2, 0), cross_c(0, 1)};
}

// a · bc, scaled by `scale`.
P3 dot_of(const Column& a, const Column& bc, double scale) {
  return add(add(P3::product(a[0], bc[0]), P3::product(a[1], bc[1])), P3::product(a[2], bc[2])).scaled(scale);
}

// a · (b × c) of three columns, scaled by `scale`; on absolute values (|a|·(|b|×|c|) with sums) when `absolute`.
P3 det_of(const Column& a, const Column& b, const Column& c, bool absolute, double scale) {
  return dot_of(a, cross_of(b, c, absolute), scale);
}

void check_same(const BernsteinLattice& a, const BernsteinLattice& o) {
  if (o.degree() != a.degree() || o.frame().origin() != a.frame().origin() || o.frame().axes() != a.frame().axes())
    throw InvalidArgument("det J along lattices: the lattices differ in frame or degree");
}

}  // namespace

BernsteinPoly3 mixed_det_jacobian_polynomial(const BernsteinLattice& a, const BernsteinLattice& b,
                                             const BernsteinLattice& c, BernsteinPoly3* abs_poly) {
  check_same(a, b);
  check_same(a, c);
  // det [Fs Ft Fu] = Fs · (Ft × Fu); world det = that / det M (M = [S T U]).
  const double inv_det_m = 1.0 / a.frame().det_axes();
  if (abs_poly)
    *abs_poly = det_of(difference_net(a, 0, true), difference_net(b, 1, true), difference_net(c, 2, true), true,
                       std::abs(inv_det_m));
  return det_of(difference_net(a, 0, false), difference_net(b, 1, false), difference_net(c, 2, false), false, inv_det_m);
}

void path_det_blossom(const BernsteinLattice& a, const BernsteinLattice& b, std::array<P3, 4>& out,
                      std::array<P3, 4>& abs) {
  check_same(a, b);
  const double inv_det_m = 1.0 / a.frame().det_axes();
  for (int absolute = 0; absolute < 2; ++absolute) {
    const bool ab = absolute != 0;
    const double scale = ab ? std::abs(inv_det_m) : inv_det_m;
    const Column s[2] = {difference_net(a, 0, ab), difference_net(b, 0, ab)};
    const Column t[2] = {difference_net(a, 1, ab), difference_net(b, 1, ab)};
    const Column u[2] = {difference_net(a, 2, ab), difference_net(b, 2, ab)};
    Column tu[2][2];
    for (int x = 0; x < 2; ++x)
      for (int y = 0; y < 2; ++y) tu[x][y] = cross_of(t[x], u[y], ab);
    // det[z x y] = s[z] · (t[x] × u[y]); index 0 is a, 1 is b.
    auto det = [&](int z, int x, int y) { return dot_of(s[z], tu[x][y], scale); };
    std::array<P3, 4>& r = ab ? abs : out;
    r[0] = det(0, 0, 0);
    r[3] = det(1, 1, 1);
    r[1] = add(add(det(1, 0, 0), det(0, 1, 0)), det(0, 0, 1)).scaled(1.0 / 3.0);
    r[2] = add(add(det(0, 1, 1), det(1, 0, 1)), det(1, 1, 0)).scaled(1.0 / 3.0);
  }
}

}  // namespace ffd::kernel::detail
