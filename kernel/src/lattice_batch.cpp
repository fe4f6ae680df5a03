// Batch forward map of a Bernstein lattice: points processed in SIMD-width blocks (structure of arrays,
// one lane per point) and blocks spread over cores with TBB. The contraction is hierarchical
// (sum over k, then j, then i), (l+1)(m+1)(n+1)·3 + (l+1)(m+1)·3 + (l+1)·3 multiply-adds per point.
#include "ffd/kernel/lattice.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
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
  return d;
}

// Bernstein basis of degree n for W lanes: b[i*W + w] = B_i^n(t[w]).
template <class T, int W>
inline void basis_lanes(int n, const T* t, T* b) {
  for (int w = 0; w < W; ++w) b[w] = T(1);
  for (int d = 1; d <= n; ++d) {
    T saved[W];
    for (int w = 0; w < W; ++w) saved[w] = T(0);
    for (int i = 0; i < d; ++i) {
      T* bi = b + i * W;
      for (int w = 0; w < W; ++w) {
        const T tmp = bi[w];
        bi[w] = saved[w] + (T(1) - t[w]) * tmp;
        saved[w] = t[w] * tmp;
      }
    }
    for (int w = 0; w < W; ++w) b[d * W + w] = saved[w];
  }
}

// Maps W points (AoS in/out, may alias). Lanes outside the box keep their input.
template <class T, int W>
inline void map_block(const BatchData<T>& D, const T* in, T* out) {
  alignas(64) T x[W], y[W], z[W], s[W], t[W], u[W];
  for (int w = 0; w < W; ++w) {
    x[w] = in[3 * w];
    y[w] = in[3 * w + 1];
    z[w] = in[3 * w + 2];
  }
  for (int w = 0; w < W; ++w) {
    const T dx = x[w] - D.origin[0], dy = y[w] - D.origin[1], dz = z[w] - D.origin[2];
    s[w] = D.minv[0] * dx + D.minv[1] * dy + D.minv[2] * dz;
    t[w] = D.minv[3] * dx + D.minv[4] * dy + D.minv[5] * dz;
    u[w] = D.minv[6] * dx + D.minv[7] * dy + D.minv[8] * dz;
  }
  bool any_inside = false;
  alignas(64) unsigned char inside[W];
  for (int w = 0; w < W; ++w) {
    inside[w] = s[w] >= T(0) && s[w] <= T(1) && t[w] >= T(0) && t[w] <= T(1) && u[w] >= T(0) && u[w] <= T(1);
    any_inside |= inside[w] != 0;
  }
  if (!any_inside) {
    if (in != out)
      for (int q = 0; q < 3 * W; ++q) out[q] = in[q];
    return;
  }
  alignas(64) T bs[kMaxBasis * W], bt[kMaxBasis * W], bu[kMaxBasis * W];
  basis_lanes<T, W>(D.l, s, bs);
  basis_lanes<T, W>(D.m, t, bt);
  basis_lanes<T, W>(D.n, u, bu);
  alignas(64) T fx[W] = {}, fy[W] = {}, fz[W] = {};
  const T* PX = D.px.data();
  const T* PY = D.py.data();
  const T* PZ = D.pz.data();
  int p = 0;
  for (int i = 0; i <= D.l; ++i) {
    alignas(64) T ax[W] = {}, ay[W] = {}, az[W] = {};
    for (int j = 0; j <= D.m; ++j) {
      alignas(64) T qx[W] = {}, qy[W] = {}, qz[W] = {};
      for (int k = 0; k <= D.n; ++k, ++p) {
        const T cx = PX[p], cy = PY[p], cz = PZ[p];
        const T* b = bu + k * W;
        for (int w = 0; w < W; ++w) {
          qx[w] += b[w] * cx;
          qy[w] += b[w] * cy;
          qz[w] += b[w] * cz;
        }
      }
      const T* b = bt + j * W;
      for (int w = 0; w < W; ++w) {
        ax[w] += b[w] * qx[w];
        ay[w] += b[w] * qy[w];
        az[w] += b[w] * qz[w];
      }
    }
    const T* b = bs + i * W;
    for (int w = 0; w < W; ++w) {
      fx[w] += b[w] * ax[w];
      fy[w] += b[w] * ay[w];
      fz[w] += b[w] * az[w];
    }
  }
  for (int w = 0; w < W; ++w) {
    out[3 * w] = inside[w] ? fx[w] : x[w];
    out[3 * w + 1] = inside[w] ? fy[w] : y[w];
    out[3 * w + 2] = inside[w] ? fz[w] : z[w];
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

template void BernsteinLattice::map<float>(const float*, float*, std::size_t) const;
template void BernsteinLattice::map<double>(const double*, double*, std::size_t) const;

}  // namespace ffd::kernel
