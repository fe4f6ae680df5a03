// The evaluation core of eval.hpp: Bernstein bases, eq. (2) with first derivatives, and the batch kernels built on
// them (forward map, binding, local evaluation, Newton lanes), compiled once per SIMD target with Highway
// (foreach_target re-includes this file per target; see docs/simd.md for why Highway) and dispatched at run time.
//
// Everything between HWY_BEFORE_NAMESPACE and HWY_AFTER_NAMESPACE is compiled with the target's instruction set:
// it uses Highway operations, plain numbers and pointers only (no Eigen, no std:: containers), so that no inline
// function shared with other translation units is ever emitted with instructions the processor may lack.
// The single-point path is the same code at one lane of the static (baseline) target.
//
// Paper notation (Sederberg & Parry 1986): s,t,u local coordinates; P control points; B Bernstein bases; l,m,n the
// degrees.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "bernstein/eval.cpp"
#include <hwy/foreach_target.h>  // re-includes this file once per target

#include <hwy/highway.h>

#include "ffd/kernel/bernstein/eval.hpp"

#include <cstddef>
#include <cstdint>
#include <type_traits>

HWY_BEFORE_NAMESPACE();
namespace ffd::kernel::bernstein {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

constexpr int kMaxBasis = kMaxDegree + 1;
// Partial sums per moment of SurfaceMoments, whatever the vector width (a multiple of every target's doubles).
constexpr std::size_t kSurfaceLanes = 8;

// Number of basis values a degree template needs: kD for a degree fixed at compile time, else the largest degree.
template <int kD>
constexpr int basis_capacity() {
  return kD ? kD + 1 : kMaxBasis;
}

// ---- Bernstein bases ------------------------------------------------------------------------------------------
// B_i^n(t) by raising the degree one step at a time: B_i^d = (1-t) B_i^{d-1} + t B_{i-1}^{d-1}. Every term is a
// convex combination on [0,1], so the recurrence is stable there. kN > 0 fixes the degree at compile time.

template <int kN, class D, class V>
HWY_INLINE void lanes_basis(D d, int n_runtime, V t, V* b) {
  using T = hn::TFromD<D>;
  const int n = kN ? kN : n_runtime;
  const V s = hn::Sub(hn::Set(d, T(1)), t);
  b[0] = hn::Set(d, T(1));
  for (int deg = 1; deg <= n; ++deg) {
    V saved = hn::Zero(d);
    for (int i = 0; i < deg; ++i) {
      const V tmp = b[i];
      b[i] = hn::MulAdd(s, tmp, saved);
      saved = hn::Mul(t, tmp);
    }
    b[deg] = saved;
  }
}

// Bases and derivatives: d/dt B_i^n = n (B_{i-1}^{n-1} - B_i^{n-1}), from the degree n-1 bases, which are then
// raised to degree n.
template <int kN, class D, class V>
HWY_INLINE void lanes_basis_deriv(D d, int n_runtime, V t, V* b, V* db) {
  using T = hn::TFromD<D>;
  const int n = kN ? kN : n_runtime;
  lanes_basis<kN ? kN - 1 : 0>(d, n - 1, t, b);
  const V nn = hn::Set(d, T(n));
  db[0] = hn::Neg(hn::Mul(nn, b[0]));
  for (int i = 1; i < n; ++i) db[i] = hn::Mul(nn, hn::Sub(b[i - 1], b[i]));
  db[n] = hn::Mul(nn, b[n - 1]);
  const V s = hn::Sub(hn::Set(d, T(1)), t);
  V saved = hn::Zero(d);
  for (int i = 0; i < n; ++i) {
    const V tmp = b[i];
    b[i] = hn::MulAdd(s, tmp, saved);
    saved = hn::Mul(t, tmp);
  }
  b[n] = saved;
}

// ---- Equation (2) ---------------------------------------------------------------------------------------------
// F(s,t,u) = sum_i B_i^l(s) A_i,  A_i = sum_j B_j^m(t) Q_ij,  Q_ij = sum_k B_k^n(u) P_ijk,
// contracted innermost first: (l+1)(m+1)(n+1) + (l+1)(m+1) + (l+1) multiply-adds per coordinate. With kFirst the
// same sums give the first derivatives: dF/ds = sum_i B_i' A_i, dF/dt = sum_i B_i sum_j B_j' Q_ij,
// dF/du = sum_i B_i sum_j B_j sum_k B_k' P_ijk. jac[3c + a] = dF_c / dstu_a.
//
// The displacement form is the same sum over the moved control points only: with D_ijk = P_ijk - P0_ijk and linear
// precision (sum B_ijk P0_ijk = X0 + M stu, the rest map), F = base + sum_moved B_ijk D_ijk, where base is the rest
// map at stu (or the point x itself on the forward path, which is the rest map's value there without rounding).

template <int kD, bool kFirst, class D, class V>
HWY_INLINE void contract_dense(D d, const NetView<hn::TFromD<D>>& net, const V* bs, const V* ds, const V* bt,
                               const V* dt, const V* bu, const V* du, V* f, V* jac) {
  using T = hn::TFromD<D>;
  const int l = kD ? kD : net.l, m = kD ? kD : net.m, n = kD ? kD : net.n;
  const T* P[3] = {net.px, net.py, net.pz};
  for (int c = 0; c < 3; ++c) f[c] = hn::Zero(d);
  if (kFirst)
    for (int c = 0; c < 9; ++c) jac[c] = hn::Zero(d);
  int p0 = 0;  // first control point of the current (i, j) row
  for (int i = 0; i <= l; ++i) {
    V a[3], at[3], au[3];
    for (int c = 0; c < 3; ++c) a[c] = at[c] = au[c] = hn::Zero(d);
    for (int j = 0; j <= m; ++j, p0 += n + 1) {
      for (int c = 0; c < 3; ++c) {
        V q = hn::Zero(d), qu = hn::Zero(d);
        for (int k = 0; k <= n; ++k) {
          const V pk = hn::Set(d, P[c][p0 + k]);
          q = hn::MulAdd(bu[k], pk, q);
          if (kFirst) qu = hn::MulAdd(du[k], pk, qu);
        }
        a[c] = hn::MulAdd(bt[j], q, a[c]);
        if (kFirst) {
          at[c] = hn::MulAdd(dt[j], q, at[c]);
          au[c] = hn::MulAdd(bt[j], qu, au[c]);
        }
      }
    }
    for (int c = 0; c < 3; ++c) {
      f[c] = hn::MulAdd(bs[i], a[c], f[c]);
      if (kFirst) {
        jac[3 * c] = hn::MulAdd(ds[i], a[c], jac[3 * c]);
        jac[3 * c + 1] = hn::MulAdd(bs[i], at[c], jac[3 * c + 1]);
        jac[3 * c + 2] = hn::MulAdd(bs[i], au[c], jac[3 * c + 2]);
      }
    }
  }
}

template <bool kFirst, class D, class V>
HWY_INLINE void contract_sparse(D d, const NetView<hn::TFromD<D>>& net, const V* bs, const V* ds, const V* bt,
                                const V* dt, const V* bu, const V* du, const V* base, V* f, V* jac) {
  for (int c = 0; c < 3; ++c) f[c] = base[c];
  if (kFirst)
    for (int c = 0; c < 9; ++c) jac[c] = hn::Set(d, net.axes[c]);
  const hn::TFromD<D>* disp[3] = {net.dx, net.dy, net.dz};
  for (int q = 0; q < net.moved; ++q) {
    const int i = net.mi[q], j = net.mj[q], k = net.mk[q];
    const V tu = hn::Mul(bt[j], bu[k]);
    const V b = hn::Mul(bs[i], tu);
    V bds, bdt, bdu;
    if (kFirst) {
      bds = hn::Mul(ds[i], tu);
      const V su = hn::Mul(bs[i], bu[k]);
      bdt = hn::Mul(su, dt[j]);
      bdu = hn::Mul(hn::Mul(bs[i], bt[j]), du[k]);
    }
    for (int c = 0; c < 3; ++c) {
      const V dc = hn::Set(d, disp[c][q]);
      f[c] = hn::MulAdd(b, dc, f[c]);
      if (kFirst) {
        jac[3 * c] = hn::MulAdd(bds, dc, jac[3 * c]);
        jac[3 * c + 1] = hn::MulAdd(bdt, dc, jac[3 * c + 1]);
        jac[3 * c + 2] = hn::MulAdd(bdu, dc, jac[3 * c + 2]);
      }
    }
  }
}

// F (and with kFirst its derivatives) at stu per lane: bases, then the dense or the displacement contraction.
template <int kD, bool kFirst, bool kSparse, class D, class V>
HWY_INLINE void eval_lanes(D d, const NetView<hn::TFromD<D>>& net, V s, V t, V u, const V* base, V* f, V* jac) {
  constexpr int kCap = basis_capacity<kD>();
  V bs[kCap], bt[kCap], bu[kCap], ds[kCap], dt[kCap], du[kCap];
  if (kFirst) {
    lanes_basis_deriv<kD>(d, net.l, s, bs, ds);
    lanes_basis_deriv<kD>(d, net.m, t, bt, dt);
    lanes_basis_deriv<kD>(d, net.n, u, bu, du);
  } else {
    lanes_basis<kD>(d, net.l, s, bs);
    lanes_basis<kD>(d, net.m, t, bt);
    lanes_basis<kD>(d, net.n, u, bu);
  }
  if (kSparse) {
    contract_sparse<kFirst>(d, net, bs, ds, bt, dt, bu, du, base, f, jac);
  } else {
    contract_dense<kD, kFirst>(d, net, bs, ds, bt, dt, bu, du, f, jac);
  }
}

// Calls f with the degree as a compile-time constant for the usual equal degrees 1..3, else with 0 (run time).
template <class F>
HWY_INLINE void with_degree(int l, int m, int n, const F& f) {
  if (l == m && m == n) {
    if (l == 1) return f(std::integral_constant<int, 1>());
    if (l == 2) return f(std::integral_constant<int, 2>());
    if (l == 3) return f(std::integral_constant<int, 3>());
  }
  f(std::integral_constant<int, 0>());
}

template <class F>
HWY_INLINE void with_bool(bool b, const F& f) {
  if (b) return f(std::true_type());
  f(std::false_type());
}

// Local coordinates stu = M^-1 (x - X0) per lane.
template <class D, class V>
HWY_INLINE void to_local(D d, const NetView<hn::TFromD<D>>& net, V x, V y, V z, V& s, V& t, V& u) {
  const V ex = hn::Sub(x, hn::Set(d, net.origin[0]));
  const V ey = hn::Sub(y, hn::Set(d, net.origin[1]));
  const V ez = hn::Sub(z, hn::Set(d, net.origin[2]));
  const auto* mi = net.minv;
  s = hn::MulAdd(hn::Set(d, mi[0]), ex, hn::MulAdd(hn::Set(d, mi[1]), ey, hn::Mul(hn::Set(d, mi[2]), ez)));
  t = hn::MulAdd(hn::Set(d, mi[3]), ex, hn::MulAdd(hn::Set(d, mi[4]), ey, hn::Mul(hn::Set(d, mi[5]), ez)));
  u = hn::MulAdd(hn::Set(d, mi[6]), ex, hn::MulAdd(hn::Set(d, mi[7]), ey, hn::Mul(hn::Set(d, mi[8]), ez)));
}

// Lanes whose stu lies in the closed cube [lo, hi]^3.
template <class D, class V>
HWY_INLINE auto in_cube(D d, V s, V t, V u, hn::TFromD<D> lo, hn::TFromD<D> hi) {
  const V vl = hn::Set(d, lo), vh = hn::Set(d, hi);
  return hn::And(hn::And(hn::And(s >= vl, s <= vh), hn::And(t >= vl, t <= vh)), hn::And(u >= vl, u <= vh));
}

// ---- Forward map -----------------------------------------------------------------------------------------------

template <int kD, bool kSparse, class D>
HWY_INLINE void map_world_block(D d, const NetView<hn::TFromD<D>>& net, const hn::TFromD<D>* src,
                                hn::TFromD<D>* dst) {
  using T = hn::TFromD<D>;
  using V = hn::Vec<D>;
  V x, y, z;
  hn::LoadInterleaved3(d, src, x, y, z);
  V s, t, u;
  to_local(d, net, x, y, z, s, t, u);
  const auto inside = in_cube(d, s, t, u, T(0), T(1));
  if (hn::AllFalse(d, inside)) {
    if (src != dst) hn::StoreInterleaved3(x, y, z, d, dst);
    return;
  }
  const V base[3] = {x, y, z};
  V f[3];
  eval_lanes<kD, false, kSparse>(d, net, s, t, u, base, f, static_cast<V*>(nullptr));
  hn::StoreInterleaved3(hn::IfThenElse(inside, f[0], x), hn::IfThenElse(inside, f[1], y),
                        hn::IfThenElse(inside, f[2], z), d, dst);
}

template <class T>
HWY_INLINE void map_world_run(const NetView<T>& net, const T* in, T* out, std::size_t n) {
  const hn::ScalableTag<T> d;
  const std::size_t N = hn::Lanes(d);
  with_degree(net.l, net.m, net.n, [&](auto degree) HWY_ATTR {
    with_bool(net.sparse_value, [&](auto sparse) HWY_ATTR {
      constexpr int kD = decltype(degree)::value;
      constexpr bool kSparse = decltype(sparse)::value;
      std::size_t i = 0;
      for (; i + N <= n; i += N) map_world_block<kD, kSparse>(d, net, in + 3 * i, out + 3 * i);
      if (i < n) {
        // Tail: a full block padded with copies of the last point.
        HWY_ALIGN T buf[3 * hn::MaxLanes(hn::ScalableTag<T>())];
        for (std::size_t q = 0; q < N; ++q) {
          const std::size_t src = i + q < n ? i + q : n - 1;
          for (int c = 0; c < 3; ++c) buf[3 * q + c] = in[3 * src + c];
        }
        map_world_block<kD, kSparse>(d, net, buf, buf);
        for (std::size_t q = 0; i + q < n; ++q)
          for (int c = 0; c < 3; ++c) out[3 * (i + q) + c] = buf[3 * q + c];
      }
    });
  });
}

void MapWorldD(const NetView<double>& net, const double* in, double* out, std::size_t n) {
  map_world_run(net, in, out, n);
}
void MapWorldF(const NetView<float>& net, const float* in, float* out, std::size_t n) {
  map_world_run(net, in, out, n);
}

// ---- Binding ---------------------------------------------------------------------------------------------------
// Blocks of kBindBlock points; vectors of at most kBindBlock lanes cover a block in whole vectors.

template <class T>
HWY_INLINE void bind_bases_run(const NetView<T>& net, const T* in, std::size_t n, T* bases) {
  const hn::CappedTag<T, kBindBlock> d;
  using V = hn::Vec<decltype(d)>;
  const std::size_t N = hn::Lanes(d);
  const int rows = net.l + net.m + net.n + 4;
  const std::size_t blocks = (n + kBindBlock - 1) / kBindBlock;
  V b[kMaxBasis];
  HWY_ALIGN T buf[3 * kBindBlock];
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    T* base = bases + blk * rows * kBindBlock;
    for (std::size_t w = 0; w < static_cast<std::size_t>(kBindBlock); w += N) {
      const std::size_t first = blk * kBindBlock + w;
      if (first >= n) {
        for (int r = 0; r < rows; ++r) hn::StoreU(hn::Zero(d), d, base + r * kBindBlock + w);
        continue;
      }
      const T* src = in + 3 * first;
      if (first + N > n) {
        for (std::size_t q = 0; q < N; ++q) {
          const std::size_t p = first + q < n ? first + q : n - 1;
          for (int c = 0; c < 3; ++c) buf[3 * q + c] = in[3 * p + c];
        }
        src = buf;
      }
      V x, y, z, s, t, u;
      hn::LoadInterleaved3(d, src, x, y, z);
      to_local(d, net, x, y, z, s, t, u);
      auto inside = in_cube(d, s, t, u, T(0), T(1));
      if (first + N > n) inside = hn::And(inside, hn::FirstN(d, n - first));
      int row = 0;
      const V stu[3] = {s, t, u};
      const int deg[3] = {net.l, net.m, net.n};
      for (int a = 0; a < 3; ++a) {
        lanes_basis<0>(d, deg[a], stu[a], b);
        for (int q = 0; q <= deg[a]; ++q, ++row) hn::StoreU(hn::IfThenElseZero(inside, b[q]), d, base + row * kBindBlock + w);
      }
      hn::StoreU(hn::IfThenElseZero(inside, hn::Set(d, T(1))), d, base + row * kBindBlock + w);
    }
  }
}

template <int kD, bool kSparse, class T>
HWY_INLINE void apply_bound_blocks(const NetView<T>& net, const T* bases, const T* rest, std::size_t blocks, T* out) {
  const hn::CappedTag<T, kBindBlock> d;
  using V = hn::Vec<decltype(d)>;
  const std::size_t N = hn::Lanes(d);
  const int l = kD ? kD : net.l, m = kD ? kD : net.m, n = kD ? kD : net.n;
  const int rows = l + m + n + 4;
  constexpr int kCap = basis_capacity<kD>();
  V bs[kCap], bt[kCap], bu[kCap];
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    const T* base = bases + blk * rows * kBindBlock;
    for (std::size_t w = 0; w < static_cast<std::size_t>(kBindBlock); w += N) {
      for (int q = 0; q <= l; ++q) bs[q] = hn::LoadU(d, base + q * kBindBlock + w);
      for (int q = 0; q <= m; ++q) bt[q] = hn::LoadU(d, base + (l + 1 + q) * kBindBlock + w);
      for (int q = 0; q <= n; ++q) bu[q] = hn::LoadU(d, base + (l + m + 2 + q) * kBindBlock + w);
      const auto inside = hn::LoadU(d, base + (rows - 1) * kBindBlock + w) > hn::Zero(d);
      const std::size_t first = blk * kBindBlock + w;
      V x, y, z;
      hn::LoadInterleaved3(d, rest + 3 * first, x, y, z);
      const V xyz[3] = {x, y, z};
      V f[3];
      if (kSparse) {
        contract_sparse<false>(d, net, bs, bs, bt, bt, bu, bu, xyz, f, static_cast<V*>(nullptr));
      } else {
        contract_dense<kD, false>(d, net, bs, bs, bt, bt, bu, bu, f, static_cast<V*>(nullptr));
      }
      hn::StoreInterleaved3(hn::IfThenElse(inside, f[0], x), hn::IfThenElse(inside, f[1], y),
                            hn::IfThenElse(inside, f[2], z), d, out + 3 * first);
    }
  }
}

template <class T>
HWY_INLINE void apply_bound_run(const NetView<T>& net, const T* bases, const T* rest, std::size_t blocks, T* out) {
  with_degree(net.l, net.m, net.n, [&](auto degree) HWY_ATTR {
    with_bool(net.sparse_value, [&](auto sparse) HWY_ATTR {
      apply_bound_blocks<decltype(degree)::value, decltype(sparse)::value>(net, bases, rest, blocks, out);
    });
  });
}

void BindBasesD(const NetView<double>& net, const double* in, std::size_t n, double* bases) {
  bind_bases_run(net, in, n, bases);
}
void BindBasesF(const NetView<float>& net, const float* in, std::size_t n, float* bases) {
  bind_bases_run(net, in, n, bases);
}
void ApplyBoundD(const NetView<double>& net, const double* bases, const double* rest, std::size_t blocks, double* out) {
  apply_bound_run(net, bases, rest, blocks, out);
}
void ApplyBoundF(const NetView<float>& net, const float* bases, const float* rest, std::size_t blocks, float* out) {
  apply_bound_run(net, bases, rest, blocks, out);
}

// ---- Local evaluation (mesh mass quadrature) --------------------------------------------------------------------

template <int kD, class D>
HWY_INLINE void evaluate_local_vec(D d, const NetView<double>& net, const double* s, const double* t, const double* u,
                                   double* f, double* jac, std::size_t stride, std::size_t at) {
  using V = hn::Vec<D>;
  const V vs = hn::LoadU(d, s + at), vt = hn::LoadU(d, t + at), vu = hn::LoadU(d, u + at);
  V fv[3], jv[9];
  if (jac) {
    eval_lanes<kD, true, false>(d, net, vs, vt, vu, fv, fv, jv);
    for (int c = 0; c < 9; ++c) hn::StoreU(jv[c], d, jac + c * stride + at);
  } else {
    eval_lanes<kD, false, false>(d, net, vs, vt, vu, fv, fv, jv);
  }
  for (int c = 0; c < 3; ++c) hn::StoreU(fv[c], d, f + c * stride + at);
}

void EvaluateLocal(const NetView<double>& net, const double* s, const double* t, const double* u, std::size_t n,
                   double* f, double* jac, std::size_t stride) {
  const hn::ScalableTag<double> d;
  const hn::CappedTag<double, 1> d1;
  const std::size_t N = hn::Lanes(d);
  with_degree(net.l, net.m, net.n, [&](auto degree) HWY_ATTR {
    constexpr int kD = decltype(degree)::value;
    std::size_t i = 0;
    for (; i + N <= n; i += N) evaluate_local_vec<kD>(d, net, s, t, u, f, jac, stride, i);
    for (; i < n; ++i) evaluate_local_vec<kD>(d1, net, s, t, u, f, jac, stride, i);
  });
}

// ---- Surface moments (mesh mass quadrature) ---------------------------------------------------------------------
// The divergence-theorem integrand on the image of a surface (docs/design.md §5), fused with the evaluation so that
// F and dF/dstu stay in registers: with D = dF/dstu and N the piece's scaled normal in stu,
// c = cof(D) N = N_s (D_t × D_u) + N_t (D_u × D_s) + N_u (D_s × D_t), and wq = w (F · c);
// acc += [wq, wq F_x, wq F_y, wq F_z, wq F_x², wq F_y², wq F_z², wq F_x F_y, wq F_x F_z, wq F_y F_z, |wq|].

template <int kD, class D>
HWY_INLINE void surface_moments_vec(D d, const NetView<double>& net, const SurfacePoints& pts, std::size_t at,
                                    hn::Vec<D>* acc) {
  using V = hn::Vec<D>;
  const V vs = hn::LoadU(d, pts.s + at), vt = hn::LoadU(d, pts.t + at), vu = hn::LoadU(d, pts.u + at);
  V f[3], j[9];
  eval_lanes<kD, true, false>(d, net, vs, vt, vu, f, f, j);
  // j[3c + a] = dF_c / dstu_a.
  const V sx = j[0], sy = j[3], sz = j[6], tx = j[1], ty = j[4], tz = j[7], ux = j[2], uy = j[5], uz = j[8];
  const V ns = hn::LoadU(d, pts.ns + at), nt = hn::LoadU(d, pts.nt + at), nu = hn::LoadU(d, pts.nu + at);
  const V c0 = hn::MulAdd(ns, hn::MulSub(ty, uz, hn::Mul(tz, uy)),
                          hn::MulAdd(nt, hn::MulSub(uy, sz, hn::Mul(uz, sy)), hn::Mul(nu, hn::MulSub(sy, tz, hn::Mul(sz, ty)))));
  const V c1 = hn::MulAdd(ns, hn::MulSub(tz, ux, hn::Mul(tx, uz)),
                          hn::MulAdd(nt, hn::MulSub(uz, sx, hn::Mul(ux, sz)), hn::Mul(nu, hn::MulSub(sz, tx, hn::Mul(sx, tz)))));
  const V c2 = hn::MulAdd(ns, hn::MulSub(tx, uy, hn::Mul(ty, ux)),
                          hn::MulAdd(nt, hn::MulSub(ux, sy, hn::Mul(uy, sx)), hn::Mul(nu, hn::MulSub(sx, ty, hn::Mul(sy, tx)))));
  const V wq = hn::Mul(hn::LoadU(d, pts.w + at), hn::MulAdd(f[0], c0, hn::MulAdd(f[1], c1, hn::Mul(f[2], c2))));
  acc[0] = hn::Add(acc[0], wq);
  for (int c = 0; c < 3; ++c) acc[1 + c] = hn::MulAdd(wq, f[c], acc[1 + c]);
  const V wx = hn::Mul(wq, f[0]), wy = hn::Mul(wq, f[1]);
  acc[4] = hn::MulAdd(wx, f[0], acc[4]);
  acc[5] = hn::MulAdd(wy, f[1], acc[5]);
  acc[6] = hn::MulAdd(hn::Mul(wq, f[2]), f[2], acc[6]);
  acc[7] = hn::MulAdd(wx, f[1], acc[7]);
  acc[8] = hn::MulAdd(wx, f[2], acc[8]);
  acc[9] = hn::MulAdd(wy, f[2], acc[9]);
  acc[10] = hn::Add(acc[10], hn::Abs(wq));
}

void SurfaceMoments(const NetView<double>& net, const SurfacePoints& pts, std::size_t n, double* acc) {
  // kSurfaceLanes partial sums per moment on every target (a vector of 8 doubles on AVX-512, two of 4 on AVX2, four
  // of 2 on SSE4), each point going to partial sum (index mod 8), and the last partial block padded with zero
  // weights: the sums' rounding, and so every bit of a mass result, do not depend on the vector width.
  const hn::ScalableTag<double> d;
  using V = hn::Vec<decltype(d)>;
  constexpr std::size_t N = hn::MaxLanes(d);  // every x86 and NEON target: 1, 2, 4 or 8, fixed at compile time
  static_assert(N <= kSurfaceLanes && kSurfaceLanes % N == 0, "the partial sums need a whole number of vectors");
  constexpr std::size_t kGroups = kSurfaceLanes / N;
  with_degree(net.l, net.m, net.n, [&](auto degree) HWY_ATTR {
    constexpr int kD = decltype(degree)::value;
    V va[kGroups][kSurfaceMoments];
    for (std::size_t g = 0; g < kGroups; ++g)
      for (int q = 0; q < kSurfaceMoments; ++q) va[g][q] = hn::Zero(d);
    const std::size_t whole = n / kSurfaceLanes * kSurfaceLanes;
    for (std::size_t i = 0; i < whole; i += kSurfaceLanes)
      for (std::size_t g = 0; g < kGroups; ++g) surface_moments_vec<kD>(d, net, pts, i + g * N, va[g]);
    if (whole < n) {
      HWY_ALIGN double pad[7][kSurfaceLanes];
      const double* src[7] = {pts.s, pts.t, pts.u, pts.w, pts.ns, pts.nt, pts.nu};
      for (std::size_t j = 0; j < kSurfaceLanes; ++j) {
        const std::size_t at = whole + j < n ? whole + j : n - 1;
        for (int a = 0; a < 7; ++a) pad[a][j] = src[a][at];
        if (whole + j >= n) pad[3][j] = 0.0;  // zero weight: adds exactly 0 to every sum
      }
      const SurfacePoints tail{pad[0], pad[1], pad[2], pad[3], pad[4], pad[5], pad[6]};
      for (std::size_t g = 0; g < kGroups; ++g) surface_moments_vec<kD>(d, net, tail, g * N, va[g]);
    }
    HWY_ALIGN double parts[kSurfaceLanes];
    for (int q = 0; q < kSurfaceMoments; ++q) {
      for (std::size_t g = 0; g < kGroups; ++g) hn::Store(va[g][q], d, parts + g * N);
      double sum = 0.0;
      for (std::size_t j = 0; j < kSurfaceLanes; ++j) sum += parts[j];
      acc[q] += sum;
    }
  });
}

// ---- Newton lanes (inverse map) ---------------------------------------------------------------------------------

template <int kD, bool kSparse, class D>
HWY_INLINE void newton_block(D d, const NetView<double>& net, const NewtonSettings& st, const double* y_in,
                             double* x_out, NewtonLane* flag, std::size_t count) {
  using V = hn::Vec<D>;
  const std::size_t N = hn::Lanes(d);
  V yx, yy, yz;
  hn::LoadInterleaved3(d, y_in, yx, yy, yz);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0);
  // Finite iff v - v == 0 (inf - inf and NaN - NaN are NaN).
  const auto finite = hn::And(hn::And(hn::Sub(yx, yx) == zero, hn::Sub(yy, yy) == zero), hn::Sub(yz, yz) == zero);
  V s, t, u;
  to_local(d, net, yx, yy, yz, s, t, u);
  const auto in_box = in_cube(d, s, t, u, 0.0, 1.0);
  const auto active = st.local ? hn::And(finite, in_box) : finite;
  {
    const V ex = hn::Sub(yx, hn::Set(d, st.start_b[0]));
    const V ey = hn::Sub(yy, hn::Set(d, st.start_b[1]));
    const V ez = hn::Sub(yz, hn::Set(d, st.start_b[2]));
    const double* A = st.start_a;
    V v[3];
    for (int r = 0; r < 3; ++r)
      v[r] = hn::MulAdd(hn::Set(d, A[3 * r]), ex,
                        hn::MulAdd(hn::Set(d, A[3 * r + 1]), ey, hn::Mul(hn::Set(d, A[3 * r + 2]), ez)));
    // Clamp to the box; a non-finite start (inactive lane) becomes 0.
    for (V& c : v) c = hn::IfThenElse(c == c, hn::Min(hn::Max(c, zero), one), zero);
    s = v[0], t = v[1], u = v[2];
  }
  const V lo = hn::Set(d, -0.25), hi = hn::Set(d, 1.25);
  const V tol2 = hn::Set(d, st.tolerance * st.tolerance);
  auto done = hn::FirstN(d, 0);
  for (int it = 0; it < st.iterations; ++it) {
    V f[3], jac[9], base[3];
    if (kSparse) {
      // The rest map X0 + M stu.
      const double* M = net.axes;
      for (int c = 0; c < 3; ++c)
        base[c] = hn::MulAdd(hn::Set(d, M[3 * c]), s,
                             hn::MulAdd(hn::Set(d, M[3 * c + 1]), t,
                                        hn::MulAdd(hn::Set(d, M[3 * c + 2]), u, hn::Set(d, net.origin[c]))));
    }
    eval_lanes<kD, true, kSparse>(d, net, s, t, u, base, f, jac);
    const V rx = hn::Sub(f[0], yx), ry = hn::Sub(f[1], yy), rz = hn::Sub(f[2], yz);
    done = hn::MulAdd(rx, rx, hn::MulAdd(ry, ry, hn::Mul(rz, rz))) <= tol2;
    if (hn::AllTrue(d, hn::Or(done, hn::Not(active)))) break;
    // Newton step: solve D delta = r by the adjugate (Cramer's rule); converged lanes keep their point.
    const V a = jac[0], b = jac[1], c = jac[2], e = jac[3], g = jac[4], h = jac[5], k = jac[6], m = jac[7],
            q = jac[8];
    const V c00 = hn::Sub(hn::Mul(g, q), hn::Mul(h, m)), c01 = hn::Sub(hn::Mul(h, k), hn::Mul(e, q)),
            c02 = hn::Sub(hn::Mul(e, m), hn::Mul(g, k));
    const V c10 = hn::Sub(hn::Mul(c, m), hn::Mul(b, q)), c11 = hn::Sub(hn::Mul(a, q), hn::Mul(c, k)),
            c12 = hn::Sub(hn::Mul(b, k), hn::Mul(a, m));
    const V c20 = hn::Sub(hn::Mul(b, h), hn::Mul(c, g)), c21 = hn::Sub(hn::Mul(c, e), hn::Mul(a, h)),
            c22 = hn::Sub(hn::Mul(a, g), hn::Mul(b, e));
    const V det = hn::MulAdd(a, c00, hn::MulAdd(b, c01, hn::Mul(c, c02)));
    const V inv = hn::IfThenZeroElse(done, hn::Div(one, det));
    // Clamp to a slightly enlarged box: the polynomial is defined everywhere, and clamping keeps far-off
    // iterates from diverging; a NaN from a singular step lands on the lower bound.
    auto step = [&](V v, V r0, V r1, V r2) HWY_ATTR {
      const V nv = hn::NegMulAdd(hn::MulAdd(r0, rx, hn::MulAdd(r1, ry, hn::Mul(r2, rz))), inv, v);
      return hn::IfThenElse(nv == nv, hn::Min(hn::Max(nv, lo), hi), lo);
    };
    s = step(s, c00, c10, c20);
    t = step(t, c01, c11, c21);
    u = step(u, c02, c12, c22);
  }
  const double slack = st.box_slack;
  const auto ok = hn::And(hn::And(done, active), in_cube(d, s, t, u, -slack, 1.0 + slack));
  // World point X0 + M clamp(stu, 0, 1) for converged lanes; y or NaN for the inactive ones.
  const V cs = hn::Min(hn::Max(s, zero), one), ct = hn::Min(hn::Max(t, zero), one), cu = hn::Min(hn::Max(u, zero), one);
  const double* M = net.axes;
  V w[3];
  const V yv[3] = {yx, yy, yz};
  const V nan = hn::Set(d, __builtin_nan(""));
  for (int c = 0; c < 3; ++c) {
    const V x = hn::MulAdd(hn::Set(d, M[3 * c]), cs,
                           hn::MulAdd(hn::Set(d, M[3 * c + 1]), ct,
                                      hn::MulAdd(hn::Set(d, M[3 * c + 2]), cu, hn::Set(d, net.origin[c]))));
    w[c] = hn::IfThenElse(active, x, hn::IfThenElse(finite, yv[c], nan));
  }
  HWY_ALIGN double out[3 * hn::MaxLanes(D())];
  hn::StoreInterleaved3(w[0], w[1], w[2], d, out);
  HWY_ALIGN double okv[hn::MaxLanes(D())], actv[hn::MaxLanes(D())], finv[hn::MaxLanes(D())];
  hn::Store(hn::VecFromMask(d, ok), d, okv);
  hn::Store(hn::VecFromMask(d, active), d, actv);
  hn::Store(hn::VecFromMask(d, finite), d, finv);
  for (std::size_t q = 0; q < count && q < N; ++q) {
    for (int c = 0; c < 3; ++c) x_out[3 * q + c] = out[3 * q + c];
    // VecFromMask lanes are all-ones bits (a NaN, which is != 0) or +0.
    const bool is_ok = okv[q] != 0.0, is_active = actv[q] != 0.0, is_finite = finv[q] != 0.0;
    flag[q] = is_ok ? NewtonLane::Converged
                    : (!is_active ? (is_finite ? NewtonLane::Identity : NewtonLane::NonFinite) : NewtonLane::Fallback);
  }
}

void NewtonWorld(const NetView<double>& net, const NewtonSettings& st, const double* y, std::size_t n, double* x,
                 NewtonLane* flag) {
  const hn::ScalableTag<double> d;
  const std::size_t N = hn::Lanes(d);
  with_degree(net.l, net.m, net.n, [&](auto degree) HWY_ATTR {
    with_bool(net.sparse_first, [&](auto sparse) HWY_ATTR {
      constexpr int kD = decltype(degree)::value;
      constexpr bool kSparse = decltype(sparse)::value;
      std::size_t i = 0;
      for (; i + N <= n; i += N) newton_block<kD, kSparse>(d, net, st, y + 3 * i, x + 3 * i, flag + i, N);
      if (i < n) {
        HWY_ALIGN double buf[3 * hn::MaxLanes(hn::ScalableTag<double>())];
        for (std::size_t q = 0; q < N; ++q) {
          const std::size_t src = i + q < n ? i + q : n - 1;
          for (int c = 0; c < 3; ++c) buf[3 * q + c] = y[3 * src + c];
        }
        newton_block<kD, kSparse>(d, net, st, buf, x + 3 * i, flag + i, n - i);
      }
    });
  });
}

std::int64_t TargetBit() { return HWY_TARGET; }

// ---- One lane of the static target: the single-point path ------------------------------------------------------
#if HWY_TARGET == HWY_STATIC_TARGET

constexpr int kMaxScalarBasis = kMaxBasisDegree + 1;

template <class T>
HWY_INLINE void basis_one(int n, T t, T* out) {
  const hn::CappedTag<T, 1> d;
  using V = hn::Vec<decltype(d)>;
  V b[kMaxScalarBasis];
  lanes_basis<0>(d, n, hn::Set(d, t), b);
  for (int i = 0; i <= n; ++i) out[i] = hn::GetLane(b[i]);
}

template <class T>
HWY_INLINE void basis_deriv_one(int n, T t, T* out, T* dout) {
  const hn::CappedTag<T, 1> d;
  using V = hn::Vec<decltype(d)>;
  V b[kMaxScalarBasis], db[kMaxScalarBasis];
  lanes_basis_deriv<0>(d, n, hn::Set(d, t), b, db);
  for (int i = 0; i <= n; ++i) {
    out[i] = hn::GetLane(b[i]);
    dout[i] = hn::GetLane(db[i]);
  }
}

void EvaluatePoint(const NetView<double>& net, const double stu[3], double f[3], double* jac) {
  const hn::CappedTag<double, 1> d;
  using V = hn::Vec<decltype(d)>;
  const V s = hn::Set(d, stu[0]), t = hn::Set(d, stu[1]), u = hn::Set(d, stu[2]);
  V base[3], fv[3], jv[9];
  const bool sparse = jac ? net.sparse_first : net.sparse_value;
  if (sparse) {
    const double* M = net.axes;
    for (int c = 0; c < 3; ++c)
      base[c] = hn::Set(d, net.origin[c] + (M[3 * c] * stu[0] + M[3 * c + 1] * stu[1] + M[3 * c + 2] * stu[2]));
  }
  with_bool(sparse, [&](auto sp) HWY_ATTR {
    if (jac) {
      eval_lanes<0, true, decltype(sp)::value>(d, net, s, t, u, base, fv, jv);
      for (int c = 0; c < 9; ++c) jac[c] = hn::GetLane(jv[c]);
    } else {
      eval_lanes<0, false, decltype(sp)::value>(d, net, s, t, u, base, fv, jv);
    }
  });
  for (int c = 0; c < 3; ++c) f[c] = hn::GetLane(fv[c]);
}

#endif

}  // namespace HWY_NAMESPACE
}  // namespace ffd::kernel::bernstein
HWY_AFTER_NAMESPACE();

// ---- Once: dispatch, nets, targets -------------------------------------------------------------------------------
#if HWY_ONCE

#include "ffd/kernel/bernstein/simd.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace ffd::kernel::bernstein {

HWY_EXPORT(MapWorldD);
HWY_EXPORT(MapWorldF);
HWY_EXPORT(BindBasesD);
HWY_EXPORT(BindBasesF);
HWY_EXPORT(ApplyBoundD);
HWY_EXPORT(ApplyBoundF);
HWY_EXPORT(EvaluateLocal);
HWY_EXPORT(SurfaceMoments);
HWY_EXPORT(NewtonWorld);
HWY_EXPORT(TargetBit);

namespace {

// Our names for Highway's targets, best first. AVX3 is Highway's AVX-512 (F, VL, DQ, BW); "scalar" is its portable
// 128-bit emulation, which the compiler maps to baseline x86-64 (SSE2) instructions.
struct NamedTarget {
  const char* name;
  std::int64_t bits;
};
constexpr NamedTarget kNamedTargets[] = {
    {"avx512", HWY_AVX3 | HWY_AVX3_DL}, {"avx2", HWY_AVX2}, {"sse4", HWY_SSE4},
    {"neon", HWY_NEON},                 {"scalar", HWY_EMU128 | HWY_SCALAR},
};

std::string name_of(std::int64_t bit) {
  for (const NamedTarget& t : kNamedTargets)
    if (t.bits & bit) return t.name;
  return hwy::TargetName(bit);
}

const NamedTarget* find_target(const std::string& name) {
  for (const NamedTarget& t : kNamedTargets)
    if (name == t.name) return &t;
  return nullptr;
}

// Targets compiled here that the processor supports (before any of ours is disabled).
std::int64_t usable_targets() {
  static const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  return usable;
}

// The best usable target within `t`'s bits (0 when none).
std::int64_t usable_bit(const NamedTarget& t) {
  const std::int64_t m = usable_targets() & t.bits;
  return m & -m;
}

void use_bit(std::int64_t bit) {
  // Highway's targets are ordered by bit value, lower = better: disabling every lower bit leaves `bit` the best.
  hwy::DisableTargets(bit - 1);
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}

std::string known_names() {
  std::string s;
  for (const NamedTarget& t : kNamedTargets) {
    if (!s.empty()) s += ", ";
    s += t.name;
  }
  return s;
}

// FFD_SIMD, applied once before the first evaluation; the note says what was ignored and why.
const std::string& environment() {
  static const std::string note = [] {
    usable_targets();
    const char* env = std::getenv("FFD_SIMD");
    if (env == nullptr || *env == '\0') return std::string();
    const std::string want(env);
    const std::int64_t best = hwy::SupportedTargets() & HWY_TARGETS;
    const std::string using_best = name_of(best & -best);
    const NamedTarget* t = find_target(want);
    std::ostringstream os;
    if (t == nullptr) {
      os << "FFD_SIMD=" << want << " is not one of " << known_names() << ": ignored, using " << using_best;
      return os.str();
    }
    const std::int64_t bit = usable_bit(*t);
    if (bit == 0) {
      const bool compiled = (HWY_TARGETS & t->bits) != 0;
      os << "FFD_SIMD=" << want << ": " << (compiled ? "this processor does not support it" : "not compiled in this build")
         << "; ignored, using " << using_best;
      return os.str();
    }
    use_bit(bit);
    return std::string();
  }();
  return note;
}

}  // namespace

std::string simd_environment_note() { return environment(); }

std::string simd_target() {
  environment();
  return name_of(HWY_DYNAMIC_DISPATCH(TargetBit)());
}

std::vector<std::string> supported_simd_targets() {
  std::vector<std::string> out;
  for (const NamedTarget& t : kNamedTargets)
    if (usable_bit(t) != 0) out.push_back(t.name);
  return out;
}

bool set_simd_target(const std::string& name) {
  environment();
  const NamedTarget* t = find_target(name);
  if (t == nullptr) return false;
  const std::int64_t bit = usable_bit(*t);
  if (bit == 0) return false;
  use_bit(bit);
  return true;
}

void reset_simd_target() {
  environment();
  hwy::DisableTargets(0);
  hwy::GetChosenTarget().Update(hwy::SupportedTargets());
}

// ---- Dispatching entry points ------------------------------------------------------------------------------------

namespace {
void check_scalar_degree(int n) {
  if (n < 0 || n > kMaxBasisDegree) throw InvalidArgument("Bernstein basis: degree out of range (0..127)");
}
}  // namespace

template <class T>
void basis(int n, T t, T* out) {
  check_scalar_degree(n);
  HWY_STATIC_DISPATCH(basis_one)(n, t, out);
}
template <class T>
void basis_and_derivative(int n, T t, T* b, T* db) {
  check_scalar_degree(n);
  HWY_STATIC_DISPATCH(basis_deriv_one)(n, t, b, db);
}
template void basis<float>(int, float, float*);
template void basis<double>(int, double, double*);
template void basis_and_derivative<float>(int, float, float*, float*);
template void basis_and_derivative<double>(int, double, double*, double*);

void evaluate_point(const NetView<double>& net, const double stu[3], double f[3], double* d) {
  HWY_STATIC_DISPATCH(EvaluatePoint)(net, stu, f, d);
}

namespace {
// Double and float kernels by overload, for the templates below.
void map_world_t(const NetView<double>& net, const double* in, double* out, std::size_t n) {
  HWY_DYNAMIC_DISPATCH(MapWorldD)(net, in, out, n);
}
void map_world_t(const NetView<float>& net, const float* in, float* out, std::size_t n) {
  HWY_DYNAMIC_DISPATCH(MapWorldF)(net, in, out, n);
}
void bind_bases_t(const NetView<double>& net, const double* in, std::size_t n, double* bases) {
  HWY_DYNAMIC_DISPATCH(BindBasesD)(net, in, n, bases);
}
void bind_bases_t(const NetView<float>& net, const float* in, std::size_t n, float* bases) {
  HWY_DYNAMIC_DISPATCH(BindBasesF)(net, in, n, bases);
}
void apply_bound_t(const NetView<double>& net, const double* bases, const double* rest, std::size_t blocks,
                   double* out) {
  HWY_DYNAMIC_DISPATCH(ApplyBoundD)(net, bases, rest, blocks, out);
}
void apply_bound_t(const NetView<float>& net, const float* bases, const float* rest, std::size_t blocks, float* out) {
  HWY_DYNAMIC_DISPATCH(ApplyBoundF)(net, bases, rest, blocks, out);
}
}  // namespace

template <class T>
void map_world(const NetView<T>& net, const T* in, T* out, std::size_t n) {
  environment();
  map_world_t(net, in, out, n);
}
template <class T>
void bind_bases(const NetView<T>& net, const T* in, std::size_t n, T* bases) {
  environment();
  bind_bases_t(net, in, n, bases);
}
template <class T>
void apply_bound(const NetView<T>& net, const T* bases, const T* rest, std::size_t blocks, T* out) {
  environment();
  apply_bound_t(net, bases, rest, blocks, out);
}
template void map_world<float>(const NetView<float>&, const float*, float*, std::size_t);
template void map_world<double>(const NetView<double>&, const double*, double*, std::size_t);
template void bind_bases<float>(const NetView<float>&, const float*, std::size_t, float*);
template void bind_bases<double>(const NetView<double>&, const double*, std::size_t, double*);
template void apply_bound<float>(const NetView<float>&, const float*, const float*, std::size_t, float*);
template void apply_bound<double>(const NetView<double>&, const double*, const double*, std::size_t, double*);

void evaluate_local(const NetView<double>& net, const double* s, const double* t, const double* u, std::size_t n,
                    double* f, double* d, std::size_t stride) {
  environment();
  HWY_DYNAMIC_DISPATCH(EvaluateLocal)(net, s, t, u, n, f, d, stride);
}

void surface_moments(const NetView<double>& net, const SurfacePoints& points, std::size_t n,
                     double acc[kSurfaceMoments]) {
  environment();
  HWY_DYNAMIC_DISPATCH(SurfaceMoments)(net, points, n, acc);
}

void newton_world(const NetView<double>& net, const NewtonSettings& settings, const double* y, std::size_t n,
                  double* x, NewtonLane* flag) {
  environment();
  HWY_DYNAMIC_DISPATCH(NewtonWorld)(net, settings, y, n, x, flag);
}

// ---- LaneNet -------------------------------------------------------------------------------------------------------

template <class T>
LaneNet<T>::LaneNet(const Degree& degree, const std::vector<Vec3>& points) {
  init(nullptr, degree, points);
}

template <class T>
LaneNet<T>::LaneNet(const Frame& frame, const Degree& degree, const std::vector<Vec3>& points) {
  init(&frame, degree, points);
}

template <class T>
LaneNet<T>::LaneNet(const LaneNet& other)
    : degree_(other.degree_), p_(other.p_), idx_(other.idx_), disp_(other.disp_), view_(other.view_) {
  point_view();
}

template <class T>
LaneNet<T>& LaneNet<T>::operator=(const LaneNet& other) {
  if (this != &other) {
    degree_ = other.degree_;
    p_ = other.p_;
    idx_ = other.idx_;
    disp_ = other.disp_;
    view_ = other.view_;
    point_view();
  }
  return *this;
}

template <class T>
void LaneNet<T>::point_view() {
  const std::size_t np = p_.size() / 3;
  view_.px = p_.data();
  view_.py = p_.data() + np;
  view_.pz = p_.data() + 2 * np;
  const std::size_t nm = static_cast<std::size_t>(view_.moved);
  view_.mi = idx_.data();
  view_.mj = idx_.data() + nm;
  view_.mk = idx_.data() + 2 * nm;
  view_.dx = disp_.data();
  view_.dy = disp_.data() + nm;
  view_.dz = disp_.data() + 2 * nm;
}

template <class T>
void LaneNet<T>::init(const Frame* frame, const Degree& degree, const std::vector<Vec3>& points) {
  for (int a = 0; a < 3; ++a)
    if (degree[a] < 1 || degree[a] > kMaxDegree) throw InvalidArgument("LaneNet: degree out of range");
  const int l = degree[0], m = degree[1], n = degree[2];
  const std::size_t np = static_cast<std::size_t>(l + 1) * (m + 1) * (n + 1);
  if (points.size() != np) throw InvalidArgument("LaneNet: wrong number of control points");
  degree_ = degree;
  view_ = NetView<T>();
  view_.l = l, view_.m = m, view_.n = n;
  p_.resize(3 * np);
  for (std::size_t q = 0; q < np; ++q)
    for (int c = 0; c < 3; ++c) p_[c * np + q] = T(points[q][c]);
  idx_.clear();
  disp_.clear();
  if (frame) {
    view_.has_frame = true;
    for (int r = 0; r < 3; ++r) {
      view_.origin[r] = T(frame->origin()[r]);
      for (int c = 0; c < 3; ++c) {
        view_.minv[3 * r + c] = T(frame->inverse_axes()(r, c));
        view_.axes[3 * r + c] = T(frame->axes()(r, c));
      }
    }
    // Moved control points and their displacements from the rest net (computed in double, then rounded).
    std::vector<std::int32_t> mi, mj, mk;
    std::vector<T> dx, dy, dz;
    for (int i = 0; i <= l; ++i)
      for (int j = 0; j <= m; ++j)
        for (int k = 0; k <= n; ++k) {
          const std::size_t q = (static_cast<std::size_t>(i) * (m + 1) + j) * (n + 1) + k;
          const Vec3 rest = frame->to_world(Vec3(double(i) / l, double(j) / m, double(k) / n));
          const Vec3 disp = points[q] - rest;
          if (disp == Vec3::Zero()) continue;
          mi.push_back(i), mj.push_back(j), mk.push_back(k);
          dx.push_back(T(disp[0])), dy.push_back(T(disp[1])), dz.push_back(T(disp[2]));
        }
    view_.moved = static_cast<int>(mi.size());
    idx_ = mi;
    idx_.insert(idx_.end(), mj.begin(), mj.end());
    idx_.insert(idx_.end(), mk.begin(), mk.end());
    disp_ = dx;
    disp_.insert(disp_.end(), dy.begin(), dy.end());
    disp_.insert(disp_.end(), dz.begin(), dz.end());
    // One cost model, in multiply-adds per point. Full contraction: 3 per control point, per (i,j) row and per i
    // for the value; about twice the first two and four times the last with first derivatives. Displacement
    // form: the basis product and 3 multiply-adds per moved point for the value; 6 products and 12
    // multiply-adds with derivatives; plus, for the value, about 2 for the moved point's indices and the
    // loads of its bases (the full contraction reads them from registers: on AVX-512 the degree-1 map with all
    // 8 points moved ran at half the speed in the displacement form).
    const double rows = double(l + 1) * (m + 1), planes = double(l + 1);
    const double full_value = 3.0 * (double(np) + rows + planes);
    const double full_first = 3.0 * (2.0 * double(np) + 3.0 * rows + 4.0 * planes);
    const double moved = double(view_.moved);
    view_.sparse_value = 7.0 * moved < full_value;
    view_.sparse_first = 18.0 * moved < full_first;
  }
  point_view();
}

template class LaneNet<float>;
template class LaneNet<double>;

}  // namespace ffd::kernel::bernstein

#endif  // HWY_ONCE
