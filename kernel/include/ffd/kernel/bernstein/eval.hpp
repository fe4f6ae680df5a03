// The one evaluation core of trivariate tensor-product Bernstein maps (Sederberg & Parry 1986, eq. 2):
//
//   F(s,t,u) = sum_i B_i^l(s) ( sum_j B_j^m(t) ( sum_k B_k^n(u) P_ijk ) ),
//
// its first derivatives dF/d(s,t,u), the Bernstein bases and their derivatives, for float and double, at one point
// or across SIMD lanes (one point per lane). The lattice's forward map, LatticeBinding, the Jacobian, the inverse's
// Newton, mesh mass quadrature and, through the stage interface, level-set warp and classification all evaluate
// through this header. The SIMD code is compiled for every x86-64 target (baseline, SSE4, AVX2+FMA, AVX-512; NEON
// on aarch64) and the best one this processor supports is chosen at run time (docs/simd.md; simd.hpp).
//
// Control points are stored k fastest (index (i*(m+1)+j)*(n+1)+k), as everywhere in the kernel (docs/).
#pragma once

#include "ffd/kernel/types.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ffd::kernel::bernstein {

/// Points per block of a bound point set (LatticeBinding): bases are stored lane-major in blocks of this many
/// points whatever the SIMD target in use (one AVX-512 register of floats, two of doubles, four AVX2 ones).
inline constexpr int kBindBlock = 16;

/// Read-only view of a LaneNet for the evaluation kernels: plain pointers and numbers, no ownership.
template <class T>
struct NetView {
  int l = 1, m = 1, n = 1;  // degrees
  // Control points, one array per coordinate, (l+1)(m+1)(n+1) each, k fastest.
  const T* px = nullptr;
  const T* py = nullptr;
  const T* pz = nullptr;
  // Frame of a lattice (world paths only): stu = minv (x - origin); the rest map is origin + axes stu. Row-major.
  bool has_frame = false;
  T origin[3] = {0, 0, 0};
  T minv[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  T axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // Displacement form (lattices only): F = rest map + sum over the moved control points of B_ijk (P_ijk - P0_ijk),
  // by linear precision (sum_ijk B_ijk P0_ijk is the rest map). Indices and displacements of the moved points.
  int moved = 0;
  const std::int32_t* mi = nullptr;
  const std::int32_t* mj = nullptr;
  const std::int32_t* mk = nullptr;
  const T* dx = nullptr;
  const T* dy = nullptr;
  const T* dz = nullptr;
  // Whether the displacement form costs fewer operations than the full contraction, for the value alone and for
  // the value with first derivatives (one cost model, LaneNet::LaneNet).
  bool sparse_value = false;
  bool sparse_first = false;
};

/// The lane-major control net of a vector Bernstein map: one contiguous array per coordinate (structure of arrays,
/// so that a control point's coordinate is one broadcast into every lane), plus the lattice frame and the
/// displacement form. Built once per lattice edit and then only read: safe to share between threads.
template <class T>
class LaneNet {
 public:
  LaneNet() : LaneNet(Degree{1, 1, 1}, std::vector<Vec3>(8, Vec3::Zero())) {}
  /// Net of a map of local coordinates only (no frame; always the full contraction). `points` has
  /// (l+1)(m+1)(n+1) entries, k fastest; throws InvalidArgument otherwise or on a degree outside 1..kMaxDegree.
  LaneNet(const Degree& degree, const std::vector<Vec3>& points);
  /// Net of a lattice on `frame`: also the frame's transforms and the displacement form against the frame's rest
  /// net P0_ijk = X0 + (i/l) S + (j/m) T + (k/n) U.
  LaneNet(const Frame& frame, const Degree& degree, const std::vector<Vec3>& points);
  LaneNet(const LaneNet& other);
  LaneNet& operator=(const LaneNet& other);
  LaneNet(LaneNet&&) noexcept = default;
  LaneNet& operator=(LaneNet&&) noexcept = default;

  const NetView<T>& view() const { return view_; }
  const Degree& degree() const { return degree_; }

 private:
  void init(const Frame* frame, const Degree& degree, const std::vector<Vec3>& points);
  void point_view();

  Degree degree_{1, 1, 1};
  std::vector<T> p_;              // x, y, z arrays back to back
  std::vector<std::int32_t> idx_; // moved i, j, k arrays back to back
  std::vector<T> disp_;           // moved displacements x, y, z arrays back to back
  NetView<T> view_;
};

/// Largest degree of the single-point bases below: they serve every polynomial of the kernel, not only lattices
/// (det J and quadrature products reach degrees far above kMaxDegree; binomials are representable to 120).
inline constexpr int kMaxBasisDegree = 127;

/// Bernstein basis of degree n at t: out[0..n] = B_i^n(t) (de Casteljau-like recurrence, stable on [0,1]).
/// Throws InvalidArgument for n outside 0..kMaxBasisDegree.
template <class T>
void basis(int n, T t, T* out);
/// Basis and derivative: b[i] = B_i^n(t), db[i] = n (B_{i-1}^{n-1}(t) - B_i^{n-1}(t)).
template <class T>
void basis_and_derivative(int n, T t, T* b, T* db);

/// F at one local point stu (any stu: the polynomial extends beyond the cube) and, when `d` is not null,
/// d[3c + a] = dF_c / dstu_a (world units per stu unit). Not vectorised: one lane of the same code.
void evaluate_point(const NetView<double>& net, const double stu[3], double f[3], double* d);

/// Forward map of n world points, row-major n×3 (in and out may alias): eq. (2) inside the closed box, the
/// identity outside. Needs a net with a frame. Vectorised; single-threaded (callers split ranges over threads;
/// safe to call concurrently on one net).
template <class T>
void map_world(const NetView<T>& net, const T* in, T* out, std::size_t n);

/// Binding precompute for n world points (row-major n×3): per block of kBindBlock points, rows of kBindBlock
/// values, lane-major: the l+1 bases in s, m+1 in t, n+1 in u, then 1 inside the closed box and 0 outside.
/// `bases` holds ceil(n / kBindBlock) * (l+m+n+4) * kBindBlock values; padding lanes are 0 (outside).
template <class T>
void bind_bases(const NetView<T>& net, const T* in, std::size_t n, T* bases);

/// Re-applies a net to `blocks` bound blocks: `bases` and `rest` (the bound points, row-major, kBindBlock points
/// per block) start at the first block; out receives blocks * kBindBlock points (row-major).
template <class T>
void apply_bound(const NetView<T>& net, const T* bases, const T* rest, std::size_t blocks, T* out);

/// F and its derivatives at n local points given as three arrays: f[c * stride + p] = F_c and, when `d` is not
/// null, d[(3c + a) * stride + p] = dF_c / dstu_a. Dense contraction (nets without a frame), vectorised.
void evaluate_local(const NetView<double>& net, const double* s, const double* t, const double* u, std::size_t n,
                    double* f, double* d, std::size_t stride);

/// Quadrature points on a surface piece in local coordinates, as arrays of n values: stu, the weights w and the
/// piece's scaled normal (ns, nt, nu) in stu (for a flat piece, the cross product of its stu edge vectors).
struct SurfacePoints {
  const double *s, *t, *u, *w, *ns, *nt, *nu;
};
/// Number of sums surface_moments accumulates.
constexpr int kSurfaceMoments = 11;
/// The divergence-theorem sums of the image F(piece) (mesh mass quadrature, docs/design.md §5), with c the image's
/// scaled normal cof(dF/dstu) N and wq = w (F · c) per point: adds to acc the sums over the points of
/// [wq, wq F_x, wq F_y, wq F_z, wq F_x², wq F_y², wq F_z², wq F_x F_y, wq F_x F_z, wq F_y F_z, |wq|]. Dense
/// contraction (nets without a frame), vectorised, F and its derivatives never leave the registers.
void surface_moments(const NetView<double>& net, const SurfacePoints& points, std::size_t n,
                     double acc[kSurfaceMoments]);

/// Outcome of the vectorised Newton iteration for one point.
enum class NewtonLane : std::uint8_t {
  Converged,  ///< residual within tolerance with stu in the box (plus slack): x written
  Identity,   ///< outside a local lattice's box: x = y written
  NonFinite,  ///< y not finite: x = NaN written
  Fallback    ///< not converged in the lanes: the caller takes the robust scalar path
};

/// Settings of newton_world. Start: stu0 = clamp(start_a (y - start_b), 0, 1), start_a row-major.
struct NewtonSettings {
  double start_a[9];
  double start_b[3];
  double tolerance = 0.0;   ///< |F(stu) - y| <= tolerance, world units
  double box_slack = 0.0;   ///< a converged stu within [−slack, 1+slack]^3 counts as inside the box
  int iterations = 10;      ///< Newton steps before handing a point to the caller's scalar path
  bool local = true;        ///< the lattice is the identity outside its box
};

/// Inverse of n world points (row-major n×3) by undamped Newton on stu, one point per lane, solving each step by
/// Cramer's rule and clamping the iterate to [-0.25, 1.25]^3. Writes x (row-major) and flag per point.
void newton_world(const NetView<double>& net, const NewtonSettings& settings, const double* y, std::size_t n,
                  double* x, NewtonLane* flag);

}  // namespace ffd::kernel::bernstein
