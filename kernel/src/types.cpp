// Frame (parallelepiped) construction and validation.
#include "ffd/kernel/types.hpp"

#include <cmath>
#include <sstream>

namespace ffd::kernel {

Frame::Frame(const Vec3& origin, const Mat3& axes) : origin_(origin), axes_(axes) {
  if (!origin.allFinite() || !axes.allFinite()) throw InvalidArgument("frame: origin and axes must be finite");
  det_axes_ = axes.determinant();
  const double scale = axes.col(0).norm() * axes.col(1).norm() * axes.col(2).norm();
  if (!(std::abs(det_axes_) > kDegenerate * scale) || scale == 0.0) {
    std::ostringstream os;
    os << "frame: degenerate axes (|det [S T U]| = " << std::abs(det_axes_) << " vs |S||T||U| = " << scale << ")";
    throw InvalidArgument(os.str());
  }
  inverse_axes_ = axes.inverse();
}

Frame Frame::axis_aligned(const Vec3& lo, const Vec3& hi) {
  const Vec3 d = hi - lo;
  if (!d.allFinite() || (d.array() <= 0.0).any())
    throw InvalidArgument("frame: box must have positive, finite extent in x, y and z");
  return Frame(lo, d.asDiagonal().toDenseMatrix());
}

Box3 Frame::bounds() const {
  Box3 b;
  for (int c = 0; c < 8; ++c) b.extend(to_world(Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)));
  return b;
}

double Frame::diameter() const {
  double d = 0.0;
  // The four main diagonals of the parallelepiped.
  const Vec3 S = axes_.col(0), T = axes_.col(1), U = axes_.col(2);
  for (const Vec3& v : {Vec3(S + T + U), Vec3(S + T - U), Vec3(S - T + U), Vec3(-S + T + U)}) d = std::max(d, v.norm());
  return d;
}

}  // namespace ffd::kernel
