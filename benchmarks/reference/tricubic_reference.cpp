// The tricubic reference of tricubic_reference.hpp, compiled once per SIMD target by Highway's foreach_target;
// HWY_DYNAMIC_DISPATCH runs the one the evaluation core uses. Written independently of the core: closed-form cubic
// bases, the degree fixed at 3, no displacement form, no tails (the point count is a multiple of every lane count).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "tricubic_reference.cpp"
#include <hwy/foreach_target.h>  // re-includes this file once per target

#include <hwy/highway.h>

#include <cstddef>

HWY_BEFORE_NAMESPACE();
namespace ffd::bench {
namespace HWY_NAMESPACE {

namespace hn = hwy::HWY_NAMESPACE;

// F(x) for n points, row-major n×3 (n a multiple of the lane count): stu = M^-1 (x - X0); inside the closed unit
// cube the tricubic F = sum_ijk B_i(s) B_j(t) B_k(u) P_ijk with the cubic bases in closed form, contracted k, then
// j, then i, every loop unrolled for degree 3; outside F(x) = x. A plain loop across points, one point per lane:
// GCC's omp simd vectorises the same loop for AVX2 and AVX-512 but not for the 128-bit targets, so it is written
// with Highway operations, the same for every target.
void ReferenceTricubic(const double* HWY_RESTRICT net, const double* HWY_RESTRICT origin,
                       const double* HWY_RESTRICT minv, const double* HWY_RESTRICT in, double* HWY_RESTRICT out,
                       std::size_t n) {
  using D = hn::ScalableTag<double>;
  using V = hn::Vec<D>;
  const D d;
  const std::size_t N = hn::Lanes(d);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), three = hn::Set(d, 3.0);
  for (std::size_t q = 0; q + N <= n; q += N) {
    V x, y, z;
    hn::LoadInterleaved3(d, in + 3 * q, x, y, z);
    const V ex = hn::Sub(x, hn::Set(d, origin[0])), ey = hn::Sub(y, hn::Set(d, origin[1])),
            ez = hn::Sub(z, hn::Set(d, origin[2]));
    V stu[3];
    for (int r = 0; r < 3; ++r)
      stu[r] = hn::MulAdd(hn::Set(d, minv[3 * r]), ex,
                          hn::MulAdd(hn::Set(d, minv[3 * r + 1]), ey, hn::Mul(hn::Set(d, minv[3 * r + 2]), ez)));
    auto inside = hn::And(stu[0] >= zero, stu[0] <= one);
    for (int r = 1; r < 3; ++r) inside = hn::And(inside, hn::And(stu[r] >= zero, stu[r] <= one));
    V b[3][4];
    for (int r = 0; r < 3; ++r) {
      const V v = stu[r], w = hn::Sub(one, v);
      b[r][0] = hn::Mul(hn::Mul(w, w), w);
      b[r][1] = hn::Mul(hn::Mul(three, v), hn::Mul(w, w));
      b[r][2] = hn::Mul(hn::Mul(three, hn::Mul(v, v)), w);
      b[r][3] = hn::Mul(hn::Mul(v, v), v);
    }
    V f[3] = {zero, zero, zero};
    for (int i = 0; i < 4; ++i) {
      V a[3] = {zero, zero, zero};
      for (int j = 0; j < 4; ++j) {
        for (int c = 0; c < 3; ++c) {
          V acc = zero;
          for (int k = 0; k < 4; ++k) acc = hn::MulAdd(b[2][k], hn::Set(d, net[64 * c + (i * 4 + j) * 4 + k]), acc);
          a[c] = hn::MulAdd(b[1][j], acc, a[c]);
        }
      }
      for (int c = 0; c < 3; ++c) f[c] = hn::MulAdd(b[0][i], a[c], f[c]);
    }
    hn::StoreInterleaved3(hn::IfThenElse(inside, f[0], x), hn::IfThenElse(inside, f[1], y),
                          hn::IfThenElse(inside, f[2], z), d, out + 3 * q);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace ffd::bench
HWY_AFTER_NAMESPACE();

#if HWY_ONCE

#include "tricubic_reference.hpp"

#include "ffd/kernel/bernstein/simd.hpp"
#include "support/random_lattice.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace ffd::bench {

HWY_EXPORT(ReferenceTricubic);

namespace {

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

// Interior and boundary displacements as a fraction of a cell, as in the kernel benchmarks.
constexpr double kDisplacementFraction = 0.08;
// Ranges are whole units of 16 points (a multiple of every lane count), at least 256 units (4096 points, as the
// kernel's forward map) per TBB task.
constexpr std::size_t kUnit = 16;
constexpr std::size_t kUnitsPerTask = 256;

}  // namespace

TricubicReference::TricubicReference() {
  // The evaluation core applies FFD_SIMD on first use; do it before the first dispatch here.
  kernel::bernstein::simd_target();
  test::Rng rng(20240601u + 3u);
  test::RandomFrameOptions options;
  options.min_edge = 1.0;
  options.max_edge = 3.0;
  options.max_shear = 0.4;
  const kernel::Frame frame = test::random_frame(rng, options);
  lattice_ = std::make_unique<kernel::BernsteinLattice>(
      test::random_global_lattice(rng, frame, {3, 3, 3}, kDisplacementFraction));
  for (int q = 0; q < 64; ++q)
    for (int c = 0; c < 3; ++c) net_[64 * c + q] = lattice_->control_points()[q][c];
  for (int r = 0; r < 3; ++r) {
    origin_[r] = frame.origin()[r];
    for (int c = 0; c < 3; ++c) minv_[3 * r + c] = frame.inverse_axes()(r, c);
  }
}

void TricubicReference::make_points() {
  if (!in_.empty()) return;
  const std::size_t n = smoke() ? 10000 : 1000000;  // multiples of kUnit
  test::Rng prng(7u + 3u);
  in_.resize(3 * n);
  for (std::size_t q = 0; q < n; ++q) {
    const kernel::Vec3 x = test::random_point_in_box(prng, lattice_->frame());
    for (int c = 0; c < 3; ++c) in_[3 * q + c] = x[c];
  }
  out_.assign(3 * n, 0.0);
}

void TricubicReference::pass() {
  const std::size_t n = in_.size() / 3;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / kUnit, kUnitsPerTask),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      HWY_DYNAMIC_DISPATCH(ReferenceTricubic)(net_, origin_, minv_, in_.data() + 3 * kUnit * r.begin(),
                                                              out_.data() + 3 * kUnit * r.begin(), kUnit * r.size());
                    });
}

void TricubicReference::run() {
  make_points();
  keep_points_ = true;
  pass();
}

double TricubicReference::rate(int repetitions) {
  make_points();
  pass();  // warm
  std::vector<double> rates;
  for (int k = 0; k < repetitions; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    pass();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(double(in_.size() / 3) / s);
  }
  std::nth_element(rates.begin(), rates.begin() + rates.size() / 2, rates.end());
  if (!keep_points_) {
    std::vector<double>().swap(in_);
    std::vector<double>().swap(out_);
  }
  return rates[rates.size() / 2];
}

TricubicReference& tricubic_reference() {
  static TricubicReference ref;
  return ref;
}

void report_vs_reference(benchmark::State& state, double items_per_iteration, double reference_rate) {
  // kIsIterationInvariantRate multiplies by the iterations and divides by the (real) time: items/s over the rate.
  state.counters["x_ref"] =
      benchmark::Counter(items_per_iteration / reference_rate, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ref_Mps"] = reference_rate * 1e-6;
}

}  // namespace ffd::bench

#endif  // HWY_ONCE
