// Clipping a triangle to the unit box (see clip.hpp).
#include "clip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

void split_by_planes(const Vec3 (&tri)[3], const std::vector<kernel::Plane>& planes, std::vector<Poly>& pieces) {
  pieces.clear();
  Poly first;
  for (const Vec3& p : tri) first.push(p);
  pieces.push_back(first);
  std::vector<Poly> next;
  for (std::size_t k = 0; k < planes.size() && k < kMaxSplitPlanes; ++k) {
    const kernel::Plane& pl = planes[k];
    next.clear();
    for (const Poly& in : pieces) {
      // Vertices within rounding of the plane are on it (CAD parts put vertices on trim planes): a piece that only
      // touches the plane is not cut into a sliver, whose rules would then never agree.
      double dist[12], scale = std::abs(pl.offset);
      for (int i = 0; i < in.n; ++i) {
        const double along = pl.normal.dot(in.v[i]);
        dist[i] = along - pl.offset;
        scale = std::max(scale, std::abs(along));
      }
      const double snap = 64.0 * std::numeric_limits<double>::epsilon() * scale;
      bool below = false, above = false;
      for (int i = 0; i < in.n; ++i) {
        if (std::abs(dist[i]) <= snap) dist[i] = 0.0;
        below = below || dist[i] < 0;
        above = above || dist[i] > 0;
      }
      if (!(below && above)) {
        next.push_back(in);
        continue;
      }
      Poly lo, hi;
      for (int i = 0; i < in.n; ++i) {
        const int j = (i + 1) % in.n;
        const double da = dist[i], db = dist[j];
        if (da <= 0) lo.push(in.v[i]);
        if (da >= 0) hi.push(in.v[i]);
        if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
          const Vec3 p = in.v[i] + (da / (da - db)) * (in.v[j] - in.v[i]);
          lo.push(p);
          hi.push(p);
        }
      }
      if (lo.n >= 3) next.push_back(lo);
      if (hi.n >= 3) next.push_back(hi);
    }
    pieces.swap(next);
  }
}

}  // namespace ffd::solids::detail::mass
