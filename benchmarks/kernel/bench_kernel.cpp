// Kernel benchmarks (rates in points/s via SetItemsProcessed): forward map of degree 1, 3 and 5 lattices in
// double and float, the naive triple-sum reference parallelised the same way (TBB over points) for a fair
// comparison, the precompute/apply binding, the inverse map, and the validity certificate of a lattice
// decided without subdivision.
//
// Every rate is also reported as x_ref: its ratio to the hand-vectorised tricubic reference
// (benchmarks/reference), measured just before each benchmark on the same SIMD target (FFD_SIMD forces a
// lower one for both). reference_tricubic_double is that reference's own row, checked against the kernel.
//
// Workload: 1M uniformly random points in the box of a lattice with a general frame (rotated, sheared,
// unequal edges) whose interior control points are displaced by up to 8% of a cell (det J > 0); with
// FFD_BENCH_SMOKE=1, 10k points. All buffers are allocated and written once, before timing, and reused
// by every iteration (first-touch page faults would otherwise dominate). Multi-threaded benchmarks report
// wall-clock time (UseRealTime).
#include "support/random_lattice.hpp"
#include "support/reference_ffd.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/bernstein/simd.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using ffd::kernel::BernsteinLattice;
using ffd::kernel::BernsteinStage;
using ffd::kernel::Degree;
using ffd::kernel::InverseStatus;
using ffd::kernel::Vec3;

// The SIMD target in the benchmark's context lines; FFD_SIMD that could not be applied is said on stderr.
const bool kContext = [] {
  const std::string note = ffd::kernel::bernstein::simd_environment_note();
  if (!note.empty()) std::cerr << "bench_kernel: " << note << "\n";
  benchmark::AddCustomContext("simd_target", ffd::kernel::bernstein::simd_target());
  return true;
}();

// Points/s of the tricubic reference, measured now (just before the benchmark that compares with it).
double reference_rate() { return ffd::bench::tricubic_reference().rate(); }

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

std::size_t point_count() { return smoke() ? 10000 : 1000000; }

// Interior displacements as a fraction of a cell: small enough that det J stays well above 0.
constexpr double kDisplacementFraction = 0.08;

struct Workload {
  std::unique_ptr<BernsteinLattice> lattice;
  std::unique_ptr<BernsteinStage> stage;
  std::size_t n = 0;
  std::vector<double> in, out, images;
  std::vector<float> in_f, out_f;
  std::vector<InverseStatus> status;
  std::unique_ptr<ffd::kernel::LatticeBinding<double>> binding;
};

// `all_moved`: displace every control point (a global lattice), so no path can exploit untouched points.
BernsteinLattice bench_lattice(int degree, bool all_moved) {
  ffd::test::Rng rng(20240601u + static_cast<unsigned>(degree));
  ffd::test::RandomFrameOptions options;
  options.min_edge = 1.0;
  options.max_edge = 3.0;
  options.max_shear = 0.4;
  const ffd::kernel::Frame frame = ffd::test::random_frame(rng, options);
  const Degree d{degree, degree, degree};
  // Degree 1 has no interior control points: displace all of them (a global lattice) so the map is not
  // the identity; higher degrees keep one rest layer on every face.
  if (degree == 1 || all_moved) return ffd::test::random_global_lattice(rng, frame, d, kDisplacementFraction);
  return ffd::test::displaced_lattice(rng, frame, d, kDisplacementFraction, ffd::test::uniform_layers(1));
}

// One workload per (degree, all_moved), built on first use and kept for the whole run.
Workload& workload(int degree, bool all_moved = false) {
  static std::map<std::pair<int, bool>, Workload> cache;
  const std::pair<int, bool> key(degree, all_moved);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Workload& w = cache[key];
  w.lattice = std::make_unique<BernsteinLattice>(bench_lattice(degree, all_moved));
  w.stage = std::make_unique<BernsteinStage>(*w.lattice);
  w.n = point_count();
  ffd::test::Rng rng(7u + static_cast<unsigned>(degree));
  w.in.resize(3 * w.n);
  w.in_f.resize(3 * w.n);
  for (std::size_t q = 0; q < w.n; ++q) {
    const Vec3 x = ffd::test::random_point_in_box(rng, w.lattice->frame());
    for (int c = 0; c < 3; ++c) {
      w.in[3 * q + c] = x[c];
      w.in_f[3 * q + c] = static_cast<float>(x[c]);
    }
  }
  // Output buffers are written once here so that their pages are resident before timing.
  w.out.assign(3 * w.n, 0.0);
  w.out_f.assign(3 * w.n, 0.0f);
  w.images.assign(3 * w.n, 0.0);
  w.status.assign(w.n, InverseStatus::Failed);
  w.lattice->map(w.in.data(), w.images.data(), w.n);
  return w;
}

void forward_double(benchmark::State& state, int degree, bool all_moved = false) {
  Workload& w = workload(degree, all_moved);
  const double ref = reference_rate();
  for (auto _ : state) {
    w.lattice->map(w.in.data(), w.out.data(), w.n);
    benchmark::DoNotOptimize(w.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.n));
  ffd::bench::report_vs_reference(state, double(w.n), ref);
}

void forward_naive_deg3_double(benchmark::State& state) {
  Workload& w = workload(3);
  const ffd::test::ReferenceLattice ref(*w.lattice);
  const double rate_ref = reference_rate();
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, w.n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t q = r.begin(); q < r.end(); ++q) {
        const Vec3 y = ref.map(Vec3(w.in[3 * q], w.in[3 * q + 1], w.in[3 * q + 2]));
        w.out[3 * q] = y[0];
        w.out[3 * q + 1] = y[1];
        w.out[3 * q + 2] = y[2];
      }
    });
    benchmark::DoNotOptimize(w.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.n));
  ffd::bench::report_vs_reference(state, double(w.n), rate_ref);
}

// The reference's own row (x_ref near 1 by construction), after checking it computes the kernel's map.
void reference_tricubic_double(benchmark::State& state) {
  ffd::bench::TricubicReference& r = ffd::bench::tricubic_reference();
  r.run();
  const std::size_t n = r.input().size() / 3;
  std::vector<double> expected(3 * n);
  r.lattice().map(r.input().data(), expected.data(), n);
  // Both are convex combinations of the same control points: they agree to rounding (~1e-15 of the scale).
  constexpr double kAgreeRel = 1e-12;
  double worst = 0.0;
  for (std::size_t q = 0; q < 3 * n; ++q) worst = std::max(worst, std::abs(expected[q] - r.output()[q]));
  if (!(worst <= kAgreeRel * (1.0 + r.lattice().diameter() + r.lattice().frame().origin().norm())))
    state.SkipWithError("the tricubic reference disagrees with the kernel's forward map");
  const double ref = reference_rate();
  for (auto _ : state) {
    r.run();
    benchmark::DoNotOptimize(r.output().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  ffd::bench::report_vs_reference(state, double(n), ref);
}

void forward_deg1_double(benchmark::State& state) { forward_double(state, 1); }
void forward_deg3_double(benchmark::State& state) { forward_double(state, 3); }
void forward_deg5_double(benchmark::State& state) { forward_double(state, 5); }
// Not one of the names: the same map with every control point displaced, for comparison with
// forward_deg3_double (whose lattice moves only its 8 interior points).
void forward_deg3_double_all_moved(benchmark::State& state) { forward_double(state, 3, true); }

void forward_deg3_float(benchmark::State& state) {
  Workload& w = workload(3);
  const double ref = reference_rate();
  for (auto _ : state) {
    w.lattice->map(w.in_f.data(), w.out_f.data(), w.n);
    benchmark::DoNotOptimize(w.out_f.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.n));
  ffd::bench::report_vs_reference(state, double(w.n), ref);
}

void bind_apply_deg3_double(benchmark::State& state) {
  Workload& w = workload(3);
  // Binding (local coordinates and bases) is the one-time precompute; only apply is timed.
  if (!w.binding) w.binding = std::make_unique<ffd::kernel::LatticeBinding<double>>(*w.lattice, w.in.data(), w.n);
  const double ref = reference_rate();
  for (auto _ : state) {
    w.binding->apply(*w.lattice, w.out.data());
    benchmark::DoNotOptimize(w.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.n));
  ffd::bench::report_vs_reference(state, double(w.n), ref);
}

void inverse_deg3_double(benchmark::State& state) {
  Workload& w = workload(3);
  const double ref = reference_rate();
  for (auto _ : state) {
    w.stage->inverse(w.images.data(), w.out.data(), w.status.data(), w.n);
    benchmark::DoNotOptimize(w.out.data());
    benchmark::ClobberMemory();
  }
  std::size_t converged = 0;
  for (InverseStatus s : w.status) converged += s == InverseStatus::Converged ? 1 : 0;
  if (converged != w.n) state.SkipWithError("inverse did not converge for every point");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(w.n));
  ffd::bench::report_vs_reference(state, double(w.n), ref);
}

void certify_deg3(benchmark::State& state) {
  Workload& w = workload(3);
  ffd::kernel::ValidityReport report;
  for (auto _ : state) {
    report = w.stage->certify();
    benchmark::DoNotOptimize(report.min_det_lower_bound);
  }
  if (report.verdict != ffd::kernel::Verdict::Valid || report.boxes_examined != 1) {
    state.SkipWithError("the benchmark lattice was expected to certify valid without subdivision");
  }
  state.counters["boxes"] = static_cast<double>(report.boxes_examined);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

}  // namespace

BENCHMARK(reference_tricubic_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_naive_deg3_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_deg1_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_deg3_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_deg3_float)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_deg5_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_deg3_double_all_moved)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(bind_apply_deg3_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(inverse_deg3_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(certify_deg3)->Unit(benchmark::kMicrosecond)->UseRealTime();
