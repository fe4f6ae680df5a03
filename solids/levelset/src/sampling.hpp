// Private to the level-set translation units: the grid's linear index map and trilinear interpolation (value
// and gradient of the interpolant) with a fast path that reads the 8 corners straight from one leaf buffer.
#pragma once

#include "ffd/solids/levelset/grid.hpp"

#include <Eigen/LU>

#include <cmath>

namespace ffd::solids::detail {

/// index = o + A x for a linear transform (A = d index / d world), and its inverse x = w0 + W index.
struct IndexMap {
  Mat3 A, W;
  Vec3 o, w0;
  explicit IndexMap(const openvdb::math::Transform& xf) {
    const openvdb::Vec3d p0 = xf.worldToIndex(openvdb::Vec3d(0, 0, 0));
    o = Vec3(p0.x(), p0.y(), p0.z());
    for (int c = 0; c < 3; ++c) {
      openvdb::Vec3d e(0, 0, 0);
      e[c] = 1.0;
      const openvdb::Vec3d p = xf.worldToIndex(e);
      A.col(c) = Vec3(p.x(), p.y(), p.z()) - o;
    }
    W = A.inverse();
    w0 = -W * o;
  }
  Vec3 to_index(const Vec3& x) const { return o + A * x; }
  Vec3 to_world(const Vec3& p) const { return w0 + W * p; }
};

/// Trilinear interpolation of the 8 voxels around index-space point p; grad_index (may be null) receives the
/// interpolant's gradient in index space. When the 8 corners share a leaf they are read from its buffer (one
/// tree probe instead of eight); when they share a tile, its value is returned with a zero gradient.
template <class Accessor>
inline double trilinear(Accessor& acc, const Vec3& p, Vec3* grad_index) {
  using LeafT = openvdb::FloatTree::LeafNodeType;
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const openvdb::Coord c(static_cast<int>(fx), static_cast<int>(fy), static_cast<int>(fz));
  const double u = p.x() - fx, v = p.y() - fy, w = p.z() - fz;
  double d[2][2][2];
  constexpr int kLast = LeafT::DIM - 1;
  if ((c.x() & kLast) != kLast && (c.y() & kLast) != kLast && (c.z() & kLast) != kLast) {
    if (const LeafT* leaf = acc.probeConstLeaf(c)) {
      const float* b = leaf->buffer().data();
      const openvdb::Index o = LeafT::coordToOffset(c);
      constexpr openvdb::Index kX = 1u << (2 * LeafT::LOG2DIM), kY = 1u << LeafT::LOG2DIM;
      d[0][0][0] = b[o], d[0][0][1] = b[o + 1], d[0][1][0] = b[o + kY], d[0][1][1] = b[o + kY + 1];
      d[1][0][0] = b[o + kX], d[1][0][1] = b[o + kX + 1], d[1][1][0] = b[o + kX + kY], d[1][1][1] = b[o + kX + kY + 1];
    } else {
      if (grad_index) grad_index->setZero();
      return acc.getValue(c);
    }
  } else {
    // The corners straddle leaves: probe each distinct leaf once (usually two or four), tiles by value.
    openvdb::Coord origin[8];
    const LeafT* leaf[8];
    float tile[8];
    int distinct = 0;
    for (int q = 0; q < 8; ++q) {
      const openvdb::Coord cq = c.offsetBy(q >> 2, (q >> 1) & 1, q & 1);
      const openvdb::Coord oq(cq.x() & ~kLast, cq.y() & ~kLast, cq.z() & ~kLast);
      int f = 0;
      while (f < distinct && origin[f] != oq) ++f;
      if (f == distinct) {
        origin[f] = oq;
        leaf[f] = acc.probeConstLeaf(cq);
        if (!leaf[f]) tile[f] = acc.getValue(cq);
        ++distinct;
      }
      d[q >> 2][(q >> 1) & 1][q & 1] = leaf[f] ? leaf[f]->buffer().data()[LeafT::coordToOffset(cq)] : tile[f];
    }
  }
  const double c00 = d[0][0][0] + (d[0][0][1] - d[0][0][0]) * w, c01 = d[0][1][0] + (d[0][1][1] - d[0][1][0]) * w;
  const double c10 = d[1][0][0] + (d[1][0][1] - d[1][0][0]) * w, c11 = d[1][1][0] + (d[1][1][1] - d[1][1][0]) * w;
  const double c0 = c00 + (c01 - c00) * v, c1 = c10 + (c11 - c10) * v;
  if (grad_index) {
    (*grad_index)[0] = c1 - c0;
    (*grad_index)[1] = (1 - u) * (c01 - c00) + u * (c11 - c10);
    const double e00 = d[0][0][1] - d[0][0][0], e01 = d[0][1][1] - d[0][1][0];
    const double e10 = d[1][0][1] - d[1][0][0], e11 = d[1][1][1] - d[1][1][0];
    (*grad_index)[2] = (1 - u) * ((1 - v) * e00 + v * e01) + u * ((1 - v) * e10 + v * e11);
  }
  return c0 + (c1 - c0) * u;
}

}  // namespace ffd::solids::detail
