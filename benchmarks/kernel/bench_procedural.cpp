// Procedural stage benchmarks (rates in points/s via SetItemsProcessed, x_ref against the tricubic reference as in
// bench_kernel.cpp): the forward map of a twist and of a bend, and the inverse of the bend, on 1M points of a bar
// 10 long and 2 × 2 across whose middle 6 are the slab, the rest split between the tails (through the stages'
// generic TBB batch paths, one point at a time). Linear and smooth profiles (the smooth bend's axis curve is
// tabulated, its inverse a bracketed search along it). With FFD_BENCH_SMOKE=1, 10k points.
#include "support/random_lattice.hpp"
#include "tricubic_reference.hpp"

#include "ffd/kernel/axial.hpp"
#include "ffd/kernel/stages/bend/bend.hpp"
#include "ffd/kernel/stages/twist/twist.hpp"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace {

using ffd::kernel::AxialFrame;
using ffd::kernel::InverseStatus;
using ffd::kernel::ProfileKind;
using ffd::kernel::Stage;
using ffd::kernel::TrimProfile;
using ffd::kernel::Vec3;

bool smoke() {
  const char* env = std::getenv("FFD_BENCH_SMOKE");
  return env != nullptr && *env != '\0' && std::strcmp(env, "0") != 0;
}

// A tilted frame, so that no coordinate is special.
AxialFrame bar_frame() { return AxialFrame(Vec3(0.2, -0.3, 0.1), Vec3(0.3, 0.2, 1.0), Vec3(1.0, 0.0, -0.1)); }

struct Points {
  std::vector<double> in, out, back;
  std::vector<InverseStatus> status;
};

// n points of the bar d, e in [-1, 1], z in [-2, 8] (slab [0, 6]), written before timing.
Points& points() {
  static Points p = [] {
    Points q;
    const std::size_t n = smoke() ? 10000 : 1000000;
    const AxialFrame f = bar_frame();
    ffd::test::Rng rng(31);
    q.in.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 x = f.to_world(Vec3(ffd::test::uniform(rng, -1.0, 1.0), ffd::test::uniform(rng, -1.0, 1.0),
                                     ffd::test::uniform(rng, -2.0, 8.0)));
      for (int c = 0; c < 3; ++c) q.in[3 * i + c] = x[c];
    }
    q.out.assign(3 * n, 0.0);
    q.back.assign(3 * n, 0.0);
    q.status.assign(n, InverseStatus::Failed);
    return q;
  }();
  return p;
}

void forward(benchmark::State& state, const Stage& stage) {
  Points& p = points();
  const std::size_t n = p.in.size() / 3;
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    stage.map(p.in.data(), p.out.data(), n);
    benchmark::DoNotOptimize(p.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  ffd::bench::report_vs_reference(state, double(n), ref);
}

void inverse(benchmark::State& state, const Stage& stage) {
  Points& p = points();
  const std::size_t n = p.in.size() / 3;
  stage.map(p.in.data(), p.out.data(), n);
  const double ref = ffd::bench::tricubic_reference().rate();
  for (auto _ : state) {
    stage.inverse(p.out.data(), p.back.data(), p.status.data(), n);
    benchmark::DoNotOptimize(p.back.data());
    benchmark::ClobberMemory();
  }
  for (InverseStatus s : p.status)
    if (!ffd::kernel::converged(s)) {
      state.SkipWithError("the bend's inverse missed a point");
      break;
    }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  ffd::bench::report_vs_reference(state, double(n), ref);
}

// 120° over the slab: R = 6 / (2π/3) ≈ 2.9 (smooth: 1.9), beyond the bar's half-width 1.
const ffd::kernel::TwistStage& twist(ProfileKind kind) {
  static const ffd::kernel::TwistStage linear(bar_frame(), TrimProfile(0.0, 6.0, ProfileKind::Linear), 120.0);
  static const ffd::kernel::TwistStage smooth(bar_frame(), TrimProfile(0.0, 6.0, ProfileKind::Smooth), 120.0);
  return kind == ProfileKind::Linear ? linear : smooth;
}
const ffd::kernel::BendStage& bend(ProfileKind kind) {
  static const ffd::kernel::BendStage linear(bar_frame(), TrimProfile(0.0, 6.0, ProfileKind::Linear), 120.0);
  static const ffd::kernel::BendStage smooth(bar_frame(), TrimProfile(0.0, 6.0, ProfileKind::Smooth), 120.0);
  return kind == ProfileKind::Linear ? linear : smooth;
}

void forward_twist_double(benchmark::State& state) { forward(state, twist(ProfileKind::Linear)); }
void forward_twist_smooth_double(benchmark::State& state) { forward(state, twist(ProfileKind::Smooth)); }
void forward_bend_double(benchmark::State& state) { forward(state, bend(ProfileKind::Linear)); }
void forward_bend_smooth_double(benchmark::State& state) { forward(state, bend(ProfileKind::Smooth)); }
void inverse_bend_double(benchmark::State& state) { inverse(state, bend(ProfileKind::Linear)); }
void inverse_bend_smooth_double(benchmark::State& state) { inverse(state, bend(ProfileKind::Smooth)); }

}  // namespace

BENCHMARK(forward_twist_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_twist_smooth_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_bend_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(forward_bend_smooth_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(inverse_bend_double)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(inverse_bend_smooth_double)->Unit(benchmark::kMillisecond)->UseRealTime();
