// Batch forward map of a Bernstein lattice: points processed in SIMD-width blocks (structure of arrays,
// one lane per point) and blocks spread over cores with TBB. The contraction is hierarchical
// (sum over k, then j, then i), (l+1)(m+1)(n+1)·3 + (l+1)(m+1)·3 + (l+1)·3 multiply-adds per point.
#include "ffd/kernel/lattice.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace ffd::kernel {

namespace {

constexpr int kMaxBasis = kMaxDegree + 1;

template <class T>
struct BatchData {
  T origin[3];
  T minv[9];
  int l, m, n;
  std::vector<T> px, py, pz;  // control points, k fastest
  // Displacement form for lattices where few control points moved (local edits): F = x + sum B D.
  struct Moved {
    int i, j, k;
    T d[3];
  };
  std::vector<Moved> moved;
  bool sparse = false;
};

template <class T>
BatchData<T> make_batch_data(const BernsteinLattice& L) {
  BatchData<T> d;
  for (int c = 0; c < 3; ++c) d.origin[c] = T(L.frame().origin()[c]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) d.minv[3 * r + c] = T(L.frame().inverse_axes()(r, c));
  d.l = L.degree()[0];
  d.m = L.degree()[1];
  d.n = L.degree()[2];
  const int np = L.num_control_points();
  d.px.resize(np);
  d.py.resize(np);
  d.pz.resize(np);
  for (int q = 0; q < np; ++q) {
    d.px[q] = T(L.control_points()[q][0]);
    d.py[q] = T(L.control_points()[q][1]);
    d.pz[q] = T(L.control_points()[q][2]);
  }
  for (int i = 0; i <= d.l; ++i)
    for (int j = 0; j <= d.m; ++j)
      for (int k = 0; k <= d.n; ++k) {
        const Vec3 disp = L.displacement(i, j, k);
        if (disp != Vec3::Zero()) d.moved.push_back({i, j, k, {T(disp[0]), T(disp[1]), T(disp[2])}});
      }
  // The sparse form costs about 5 multiply-adds per moved point against 3 per control point for the full
  // contraction; its sum starts from x exactly, so it is also the more accurate of the two.
  d.sparse = 5 * d.moved.size() < 3 * static_cast<std::size_t>(np);
  return d;
}

// One lane per point: GCC/Clang vector extensions of 64 bytes (8 doubles or 16 floats, one 512-bit register
// with FFD_NATIVE; split by the compiler on narrower targets).
template <class T>
struct LaneType {
  typedef T type __attribute__((vector_size(64)));
};

// Bernstein basis of degree n per lane.
template <class V, class T>
inline void basis_lanes(int n, V t, V* b) {
  const V s = T(1) - t;
  b[0] = V{} + T(1);
  for (int d = 1; d <= n; ++d) {
    V saved = V{};
    for (int i = 0; i < d; ++i) {
      const V tmp = b[i];
      b[i] = saved + s * tmp;
      saved = t * tmp;
    }
    b[d] = saved;
  }
}

// F per lane from the 1D bases: the sparse displacement form or the full k → j → i contraction.
template <class T, class V>
inline void contract_lanes(const BatchData<T>& D, const V* bs, const V* bt, const V* bu, const V& x, const V& y,
                           const V& z, V& fx_out, V& fy_out, V& fz_out) {
  V fx{}, fy{}, fz{};
  if (D.sparse) {
    // F = x + sum over moved control points of B_ijk D_ijk (linear precision: sum B_ijk P0_ijk = x).
    fx = x, fy = y, fz = z;
    for (std::size_t q = 0; q < D.moved.size(); ++q) {
      const auto& mv = D.moved[q];
      const V b = bs[mv.i] * bt[mv.j] * bu[mv.k];
      fx += b * mv.d[0];
      fy += b * mv.d[1];
      fz += b * mv.d[2];
    }
  } else {
    const T* PX = D.px.data();
    const T* PY = D.py.data();
    const T* PZ = D.pz.data();
    int p = 0;
    for (int i = 0; i <= D.l; ++i) {
      V ax{}, ay{}, az{};
      for (int j = 0; j <= D.m; ++j) {
        V qx{}, qy{}, qz{};
        for (int k = 0; k <= D.n; ++k, ++p) {
          qx += bu[k] * PX[p];
          qy += bu[k] * PY[p];
          qz += bu[k] * PZ[p];
        }
        ax += bt[j] * qx;
        ay += bt[j] * qy;
        az += bt[j] * qz;
      }
      fx += bs[i] * ax;
      fy += bs[i] * ay;
      fz += bs[i] * az;
    }
  }
  fx_out = fx;
  fy_out = fy;
  fz_out = fz;
}

// Maps W points (AoS in/out, may alias). Lanes outside the box keep their input.
template <class T, int W>
inline void map_block(const BatchData<T>& D, const T* in, T* out) {
  using V = typename LaneType<T>::type;
  V x, y, z;
  for (int w = 0; w < W; ++w) {
    x[w] = in[3 * w];
    y[w] = in[3 * w + 1];
    z[w] = in[3 * w + 2];
  }
  const V dx = x - D.origin[0], dy = y - D.origin[1], dz = z - D.origin[2];
  const V s = D.minv[0] * dx + D.minv[1] * dy + D.minv[2] * dz;
  const V t = D.minv[3] * dx + D.minv[4] * dy + D.minv[5] * dz;
  const V u = D.minv[6] * dx + D.minv[7] * dy + D.minv[8] * dz;
  const auto inside = (s >= T(0)) & (s <= T(1)) & (t >= T(0)) & (t <= T(1)) & (u >= T(0)) & (u <= T(1));
  bool any_inside = false;
  for (int w = 0; w < W; ++w) any_inside |= inside[w] != 0;
  if (!any_inside) {
    if (in != out)
      for (int q = 0; q < 3 * W; ++q) out[q] = in[q];
    return;
  }
  V bs[kMaxBasis], bt[kMaxBasis], bu[kMaxBasis];
  basis_lanes<V, T>(D.l, s, bs);
  basis_lanes<V, T>(D.m, t, bt);
  basis_lanes<V, T>(D.n, u, bu);
  V fx, fy, fz;
  contract_lanes<T, V>(D, bs, bt, bu, x, y, z, fx, fy, fz);
  fx = inside ? fx : x;
  fy = inside ? fy : y;
  fz = inside ? fz : z;
  for (int w = 0; w < W; ++w) {
    out[3 * w] = fx[w];
    out[3 * w + 1] = fy[w];
    out[3 * w + 2] = fz[w];
  }
}

template <class T>
void map_batch(const BernsteinLattice& L, const T* in, T* out, std::size_t n) {
  constexpr int W = 64 / sizeof(T);  // one 512-bit register of lanes
  const BatchData<T> D = make_batch_data<T>(L);
  const std::size_t blocks = n / W;
  constexpr std::size_t kGrain = 512;  // blocks per task: 4096 doubles of points
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, kGrain), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) map_block<T, W>(D, in + 3 * W * b, out + 3 * W * b);
  });
  const std::size_t done = blocks * W;
  if (done < n) {
    // Tail: pad a full block with copies of the last point.
    alignas(64) T buf[3 * W];
    for (std::size_t q = 0; q < static_cast<std::size_t>(W); ++q) {
      const std::size_t src = std::min(done + q, n - 1);
      for (int c = 0; c < 3; ++c) buf[3 * q + c] = in[3 * src + c];
    }
    map_block<T, W>(D, buf, buf);
    for (std::size_t q = 0; done + q < n; ++q)
      for (int c = 0; c < 3; ++c) out[3 * (done + q) + c] = buf[3 * q + c];
  }
}

}  // namespace

template <class T>
void BernsteinLattice::map(const T* xyz_in, T* xyz_out, std::size_t n) const {
  map_batch<T>(*this, xyz_in, xyz_out, n);
}

// ---- LatticeBinding: bases stored per block of W points (lane-major), re-applied with the same contraction.

template <class T>
LatticeBinding<T>::LatticeBinding(const BernsteinLattice& lattice, const T* xyz, std::size_t n)
    : frame_(lattice.frame()), degree_(lattice.degree()), n_(n), rest_(xyz, xyz + 3 * n), inside_(n) {
  constexpr int W = 64 / sizeof(T);
  const int nb = degree_[0] + degree_[1] + degree_[2] + 3;
  const std::size_t blocks = (n + W - 1) / W;
  bases_.assign(blocks * nb * W, T(0));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    T b[3 * (kMaxDegree + 1)];
    for (std::size_t blk = r.begin(); blk < r.end(); ++blk)
      for (int w = 0; w < W; ++w) {
        const std::size_t p = blk * W + w;
        if (p >= n) break;
        const Vec3 x(xyz[3 * p], xyz[3 * p + 1], xyz[3 * p + 2]);
        const Vec3 stu = frame_.to_local(x);
        inside_[p] = in_unit_cube(stu) ? 1 : 0;
        if (!inside_[p]) continue;
        bernstein_basis<T>(degree_[0], T(stu[0]), b);
        bernstein_basis<T>(degree_[1], T(stu[1]), b + degree_[0] + 1);
        bernstein_basis<T>(degree_[2], T(stu[2]), b + degree_[0] + degree_[1] + 2);
        for (int q = 0; q < nb; ++q) bases_[(blk * nb + q) * W + w] = b[q];
      }
  });
}

template <class T>
void LatticeBinding<T>::apply(const BernsteinLattice& lattice, T* out) const {
  if (lattice.degree() != degree_ || lattice.frame().origin() != frame_.origin() ||
      lattice.frame().axes() != frame_.axes())
    throw InvalidArgument("LatticeBinding::apply: lattice frame or degree differs from the one bound");
  using V = typename LaneType<T>::type;
  constexpr int W = 64 / sizeof(T);
  const BatchData<T> D = make_batch_data<T>(lattice);
  const int nb = degree_[0] + degree_[1] + degree_[2] + 3;
  const std::size_t blocks = (n_ + W - 1) / W;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    V bs[kMaxBasis], bt[kMaxBasis], bu[kMaxBasis];
    for (std::size_t blk = r.begin(); blk < r.end(); ++blk) {
      const int count = static_cast<int>(std::min<std::size_t>(W, n_ - blk * W));
      const T* base = &bases_[blk * nb * W];
      for (int q = 0; q <= D.l; ++q) std::memcpy(&bs[q], base + q * W, sizeof(V));
      for (int q = 0; q <= D.m; ++q) std::memcpy(&bt[q], base + (D.l + 1 + q) * W, sizeof(V));
      for (int q = 0; q <= D.n; ++q) std::memcpy(&bu[q], base + (D.l + D.m + 2 + q) * W, sizeof(V));
      V x{}, y{}, z{};
      for (int w = 0; w < count; ++w) {
        const std::size_t p = blk * W + w;
        x[w] = rest_[3 * p], y[w] = rest_[3 * p + 1], z[w] = rest_[3 * p + 2];
      }
      V fx, fy, fz;
      contract_lanes<T, V>(D, bs, bt, bu, x, y, z, fx, fy, fz);
      for (int w = 0; w < count; ++w) {
        const std::size_t p = blk * W + w;
        const bool in = inside_[p] != 0;
        out[3 * p] = in ? fx[w] : x[w];
        out[3 * p + 1] = in ? fy[w] : y[w];
        out[3 * p + 2] = in ? fz[w] : z[w];
      }
    }
  });
}

template class LatticeBinding<float>;
template class LatticeBinding<double>;

template void BernsteinLattice::map<float>(const float*, float*, std::size_t) const;
template void BernsteinLattice::map<double>(const double*, double*, std::size_t) const;

}  // namespace ffd::kernel
