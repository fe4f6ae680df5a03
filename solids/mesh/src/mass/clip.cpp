// Clipping a triangle to the unit box (see clip.hpp).
#include "clip.hpp"

namespace ffd::solids::detail::mass {
namespace {

using kernel::Vec3;

// Splits `in` by the plane stu[axis] = value into the part with sign*(stu[axis]-value) <= 0 ("kept") and the rest.
void split_poly(const Poly& in, int axis, double value, double sign, Poly& kept, Poly& cut) {
  kept.n = cut.n = 0;
  for (int i = 0; i < in.n; ++i) {
    const Vec3& a = in.v[i];
    const Vec3& b = in.v[(i + 1) % in.n];
    const double da = sign * (a[axis] - value), db = sign * (b[axis] - value);
    if (da <= 0) kept.push(a);
    if (da >= 0) cut.push(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double tau = da / (da - db);
      Vec3 p = a + tau * (b - a);
      p[axis] = value;  // exactly on the plane
      kept.push(p);
      cut.push(p);
    }
  }
  if (kept.n < 3) kept.n = 0;
  if (cut.n < 3) cut.n = 0;
}


}  // namespace

void clip_to_unit_box(const Vec3 (&tri)[3], Poly& inside, std::vector<Poly>& outside) {
  outside.clear();
  inside.n = 0;
  for (const Vec3& p : tri) inside.push(p);
  Poly kept, cut;
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      // side 0: keep stu >= 0 (sign -1: -(x-0) <= 0); side 1: keep stu <= 1.
      const double value = side == 0 ? 0.0 : 1.0, sign = side == 0 ? -1.0 : 1.0;
      split_poly(inside, axis, value, sign, kept, cut);
      if (cut.n) outside.push_back(cut);
      inside = kept;
      if (!inside.n) return;
    }
  }
}

}  // namespace ffd::solids::detail::mass
